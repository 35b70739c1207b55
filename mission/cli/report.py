"""Human-readable tables printed by the command line, built from the typed ``plan.json``
(:class:`mission.formats.plan_file.PlanFile`)."""

from __future__ import annotations

from collections.abc import Mapping

from mission.formats.plan_file import PlanFile, PlanSim, as_plan_file
from mission.formats.plan_wind import layer_words, wind_words


def plan_table(plan: PlanFile | Mapping) -> str:
    """Per-UAV table: regions in order, finish time (minutes), the mission's size and distances when the
    plan has them; the makespan line; then per region its UAV, sweep angle and turns if known.

    ``plan`` is a :class:`PlanFile`, or its document (read through :meth:`PlanFile.from_document`)."""
    plan = as_plan_file(plan)
    columns = [("UAV", "<", lambda u: u.id),
               ("regions in order", "<", lambda u: " -> ".join(u.order) or "(stays at base)"),
               ("finish [min]", ">", lambda u: f"{u.finish_s / 60:.1f}")]
    if any(u.airframe is not None for u in plan.uavs):
        columns.insert(1, ("airframe", "<", lambda u: (u.airframe or "multirotor").replace("_", " ")))
    if all(u.waypoints is not None for u in plan.uavs):
        columns += [("items", ">", lambda u: str(u.waypoints)),
                    ("flight [km]", ">", lambda u: f"{u.flight_distance_m / 1000:.2f}"),
                    ("scan [km]", ">", lambda u: f"{u.scan_distance_m / 1000:.2f}")]
    out = [f"scenario {plan.scenario}: planner {plan.planner} (seed {plan.seed}, "
           f"{plan.runtime_s:.2f} s, {plan.status})",
           *_table(columns, plan.uavs),
           f"makespan {plan.makespan_s / 60:.1f} min ({plan.makespan_s:.1f} s predicted, {_cost_words(plan)})"]
    rounds = plan.cost_rounds
    if rounds and any(u.sorties for u in plan.uavs):
        planned = rounds.flown_s[rounds.chosen_round - 1]
        out.append(f"  (the planner's sortie model, cutting fields anywhere: {planned:.1f} s; the sorties cut at "
                   f"whole sweep lines, as flown: {plan.makespan_s:.1f} s, the time predicted above)")
    flown = [r for r in plan.regions or () if r.sweep_angle_deg is not None]
    if flown:
        out += ["", *_table([("region", "<", lambda r: r.id), ("UAV", "<", lambda r: r.uav),
                             ("sweep angle [deg]", ">", lambda r: f"{r.sweep_angle_deg:.1f}"),
                             ("turns", ">", lambda r: str(r.turns)),
                             ("sweeps [km]", ">", lambda r: f"{r.sweep_length_m / 1000:.2f}")], flown)]
    return "\n".join(out)


def _cost_words(plan: PlanFile) -> str:
    costs = "paper" if plan.costs is None else plan.costs
    costs = {"flight": "flight-time costs", "paper": "the paper's model"}.get(costs, str(costs))
    objective = "scanned" if plan.objective is None else plan.objective
    ends = {"landed": "every UAV landed", "scanned": "last sweep"}.get(objective, "")
    return f"{costs}, until {ends}" if ends else costs


def sim_table(plan: PlanFile | Mapping) -> str:
    """Predicted time next to simulated time per UAV (and the makespan), the difference in per cent, landing
    time and distance flown; then the coverage line, naming every region below the coverage threshold. With
    the ``landed`` objective a UAV's simulated time is its landing.

    ``plan`` is a :class:`PlanFile` with its ``sim`` block, or its document (read through
    :meth:`PlanFile.from_document`)."""
    plan = as_plan_file(plan)
    sim = plan.sim
    model = {u.id: u.finish_s for u in plan.uavs}
    landed = plan.objective == "landed"
    rows = [{"id": u.id, "model": model.get(u.id), "sim": u.landed_s if landed else u.finish_s,
             "landed": u.landed_s, "km": u.distance_m / 1000} for u in sim.uavs]
    rows.append({"id": "makespan", "model": plan.makespan_s, "sim": sim.makespan_s, "landed": None, "km": None})

    def minutes(value):
        return "-" if value is None else f"{value / 60:.1f}"

    def difference(row):
        if row["model"] is None or row["sim"] is None or row["model"] <= 0:
            return "-"
        return f"{(row['sim'] - row['model']) / row['model'] * 100:+.1f}%"

    columns = [("UAV", "<", lambda r: r["id"]), ("predicted [min]", ">", lambda r: minutes(r["model"])),
               ("simulated [min]", ">", lambda r: minutes(r["sim"])), ("difference", ">", difference),
               ("landed [min]", ">", lambda r: minutes(r["landed"])),
               ("flown [km]", ">", lambda r: "-" if r["km"] is None else f"{r['km']:.2f}")]
    coverage, low = sim.coverage, sim.under_covered
    summary = (f"coverage: every region >= {sim.coverage_min * 100:.0f}% (lowest "
               f"{min(coverage.values(), default=1.0) * 100:.2f}%)" if not low else
               "coverage FAILED: " + ", ".join(f"{rid} {coverage[rid] * 100:.1f}%" for rid in low)
               + f" (below {sim.coverage_min * 100:.0f}%)")
    return "\n".join(["simulated flight (kinematic model, times from the take-off command):",
                      *_table(columns, rows), summary, *_sortie_lines(sim)])


def airspace_table(plan: PlanFile | Mapping) -> str:
    """What the no-fly zones cut from the regions (region, zone, m^2) and each UAV's closest approach to them in
    the simulated flights (m outside the zone itself, and when); empty without an ``airspace`` block."""
    airspace = as_plan_file(plan).airspace
    if airspace is None:
        return ""
    lines = [f"no-fly zones: {', '.join(airspace.zones) or 'none'}"]
    if airspace.cuts:
        lines += _table((("region", "<", lambda c: c.region), ("cut by", "<", lambda c: c.zone),
                         ("area [m^2]", ">", lambda c: f"{c.area_m2:.0f}")), airspace.cuts)
    elif airspace.zones:
        lines.append("no region is cut by them")
    for c in airspace.clearance or ():
        lines.append(f"{c.uav}: closest to {c.zone}: {c.distance_m:.1f} m outside it, at {c.t_s:.0f} s")
    for u in as_plan_file(plan).uavs:
        if u.start_delay_s:
            lines.append(f"{u.id} takes off {u.start_delay_s:.0f} s after the first, to keep its separation "
                         "(start_delay_s)")
    if airspace.closest_approach is not None:
        c = airspace.closest_approach
        lines.append(f"closest approach: {' and '.join(c.uavs)} at {c.t_s:.0f} s, {c.horizontal_m:.0f} m apart across, "
                     f"{c.vertical_m:.0f} m in height")
    return "\n".join(lines)


def terrain_table(plan: PlanFile | Mapping) -> str:
    """Over a terrain, per UAV its heights above the ground, m: along its sweeps (lowest and highest), its lowest
    transit, and the lowest of its simulated flight outside take-off and landing (when, where); empty without a
    ``terrain`` block."""
    terrain = as_plan_file(plan).terrain
    if terrain is None:
        return ""

    def metres(value):
        return "-" if value is None else f"{value:.1f}"

    def flown(h):
        if h.flown_min_m is None:
            return "-"
        return f"{h.flown_min_m:.1f} at {h.flown_t_s:.0f} s ({h.flown_at[0]:.0f}, {h.flown_at[1]:.0f})"

    how = "sweeps follow the ground" if terrain.follow else "altitudes above the base"
    frame = "above the ground (frame 10)" if terrain.terrain_frame else "AMSL (frame 0)"
    lines = [f"terrain {terrain.dem}: {how} (tolerance {terrain.tolerance_m:g} m), transits at least "
             f"{terrain.clearance_m:g} m above it; mission altitudes {frame}"]
    lines += _table((("UAV", "<", lambda h: h.uav),
                     ("sweeps above ground [m]", ">", lambda h: f"{metres(h.scan_min_m)}-{metres(h.scan_max_m)}"),
                     ("lowest transit [m]", ">", lambda h: metres(h.transit_min_m)),
                     ("lowest simulated [m]", "<", flown)), terrain.heights)
    return "\n".join(lines)


def wind_table(plan: PlanFile | Mapping) -> str:
    """The wind line (``wind 8 m/s from 250 deg (at every height)``, and where it came from when not the
    scenario's ``wind:``), then per UAV the wind at its altitude, its simulated finish in calm air and in the
    wind, and the time the wind costs (+) or saves (-) against calm air, and the makespan's; empty without a
    ``wind`` block."""
    plan = as_plan_file(plan)
    wind = plan.wind
    if wind is None:
        return ""
    given = {"--wind": " (simulate --wind, not the scenario's)", "sim.wind": " (the scenario's sim.wind)"}
    lines = [f"wind {wind_words(wind.layers)}{given.get(wind.source, '')}"]
    flying = [u for u in wind.uavs if u.calm_finish_s is not None]
    if not flying:
        return "\n".join(lines)

    def cost(entry) -> str:
        if entry.difference_s is None:
            return "-"
        if entry.difference_s == 0:
            return "no change"
        verb = "costs" if entry.difference_s > 0 else "saves"
        pct = f" ({entry.difference_pct:+.1f}%)" if entry.difference_pct is not None else ""
        return f"{verb} {abs(entry.difference_s):.1f} s{pct}"

    def minutes(value) -> str:
        return "-" if value is None else f"{value / 60:.1f}"

    rows = [{"id": u.uav, "wind": layer_words(u), "calm": u.calm_finish_s,
             "windy": None if u.difference_s is None else u.calm_finish_s + u.difference_s, "entry": u}
            for u in flying]
    rows.append({"id": "makespan", "wind": "", "calm": wind.calm_makespan_s,
                 "windy": None if wind.difference_s is None or wind.calm_makespan_s is None
                 else wind.calm_makespan_s + wind.difference_s, "entry": wind})
    columns = [("UAV", "<", lambda r: r["id"]), ("wind at its altitude", "<", lambda r: r["wind"]),
               ("calm air [min]", ">", lambda r: minutes(r["calm"])),
               ("in the wind [min]", ">", lambda r: minutes(r["windy"])),
               ("the wind", "<", lambda r: cost(r["entry"]))]
    return "\n".join([*lines, "simulated, the same missions in calm air and in the wind:", *_table(columns, rows)])


def _sortie_lines(sim: PlanSim) -> list[str]:
    """Per UAV flown in sorties, each sortie's flight time and the endurance left at its landing."""
    out = []
    for u in sim.uavs:
        if u.sorties is None:
            continue
        cells = [f"{s.takeoff_s / 60:.1f}-{s.landed_s / 60:.1f} min ({s.flight_s / 60:.1f} min"
                 + (f", {s.reserve_s / 60:.1f} left)" if s.reserve_s is not None else ")")
                 for s in u.sorties]
        out.append(f"sorties {u.id}: " + "; ".join(cells))
    return out


def _table(columns, records) -> list[str]:
    """Aligned text rows: header, rule, one row per record; ``columns`` are (title, "<" or ">", cell)."""
    rows = [tuple(cell(r) for _, _, cell in columns) for r in records]
    header = tuple(title for title, _, _ in columns)
    widths = [max(len(row[c]) for row in [header, *rows]) for c in range(len(columns))]

    def line(row):
        return "  ".join(f"{v:{columns[c][1]}{widths[c]}}" for c, v in enumerate(row)).rstrip()

    return [line(header), line(tuple("-" * w for w in widths)), *map(line, rows)]
