"""Pictures of a plan for people without a viewer: ``overview.png`` / ``overview.svg`` (who flies what) and
``timeline.png`` (when), drawn with matplotlib's Agg and SVG backends, the same bytes for the same plan.

The figures are built as :class:`matplotlib.figure.Figure` objects without pyplot (no global state, no
display), so :func:`overview_figure` and :func:`timeline_figure` can be inspected before
:func:`write_pictures` saves them. Units: local east/north metres on the map, minutes on the timeline.
"""

from __future__ import annotations

import dataclasses
import io
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import matplotlib
import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import FancyArrowPatch, Patch, PathPatch
from matplotlib.path import Path as MplPath
from matplotlib.patheffects import withStroke

from mission.formats.output import write_checked
from mission.formats.plan_file import PlanFile, UAVPlan, as_plan_file
from mission.model.scenario import Scenario
from viz.scene import MAKESPAN_ENDS, planned_legs, simulated_makespan, uav_colors
from viz.terrain import straight_runs
from viz.wind import draw_wind_arrow, flown_layers, layer_label

OVERVIEW_PNG, OVERVIEW_SVG, TIMELINE_PNG = "overview.png", "overview.svg", "timeline.png"
PICTURE_NAMES = (OVERVIEW_PNG, OVERVIEW_SVG, TIMELINE_PNG)
#: 150 dpi: an 11 x 8.5 in overview prints sharp on a page (drawing at 100 dpi saved no measurable time)
DPI = 150
#: US Letter / A4 landscape-ish, so the overview prints on one page
OVERVIEW_SIZE_IN = (11.0, 8.5)
TIMELINE_WIDTH_IN = 11.0
#: timeline height: a fixed part for title, axis and legend, plus this much per UAV, at most TIMELINE_MAX_IN
TIMELINE_BASE_IN, TIMELINE_PER_UAV_IN, TIMELINE_MAX_IN = 2.4, 0.85, 40.0
#: the fixed settings that make the files the same bytes for the same plan (no date, fixed SVG ids)
STYLE = {"figure.autolayout": False, "figure.constrained_layout.use": False, "svg.hashsalt": "uav-survey",
         "svg.fonttype": "path", "font.size": 10, "axes.titlesize": 12, "legend.fontsize": 9,
         "font.family": "DejaVu Sans"}
PNG_METADATA = {"Software": None}
#: zlib level of the PNGs: 1 writes them several times faster than the default 6, files ~1.3x larger
PNG_COMPRESSION = 1
SVG_METADATA = {"Date": None, "Creator": None}
#: phase colours, distinct in grey when printed; a scan takes the colour of its UAV
PHASE_COLORS = {"takeoff": "#424242", "transit": "#BDBDBD", "return": "#8D6E63", "swap": "#FFFFFF"}
PHASE_NAMES = {"takeoff": "take-off", "transit": "transit", "scan": "scan (UAV colour)", "return": "return, landing",
               "swap": "battery swap (at the base)", "sortie": "model sortie: take-off to landing (pale)"}
#: how much of the UAV's colour a phase shows in the timeline: a scan full, a whole modelled sortie (transits,
#: scans and landing together, which the plan does not split) pale, so it never reads as one long scan
PHASE_SHADE = {"scan": 1.0, "sortie": 0.3}


#: the colour no-fly zones and the fence are drawn in
ZONE_COLOR = "#c0392b"


def phase_face(phase: Phase, uav_color: str, *, model: bool) -> tuple[float, float, float, float]:
    """The RGBA fill of ``phase`` in the timeline: the UAV's colour for a scan, a pale one for a modelled sortie,
    the phase's own colour otherwise; a model row's fills are lighter (``model``)."""
    from matplotlib.colors import to_rgba

    alpha = 0.55 if model else 1.0
    if phase.kind in PHASE_SHADE:
        return to_rgba(uav_color, alpha * PHASE_SHADE[phase.kind])
    return to_rgba(PHASE_COLORS[phase.kind], alpha)
UNASSIGNED = "#969696"


@dataclass(frozen=True)
class Phase:
    """One stretch of a UAV's mission: ``kind`` (``takeoff``, ``transit``, ``scan``, ``return``; ``swap`` on the
    ground between sorties, ``sortie`` a whole planned sortie), from
    ``start_s`` to ``end_s`` (s since the take-off command), over ``region`` when scanning."""

    kind: str
    start_s: float
    end_s: float
    region: str = ""


def _shifted(phases: Sequence[Phase], delay: float) -> list[Phase]:
    """``phases`` later by ``delay`` s (a UAV held on the ground for separation)."""
    return [dataclasses.replace(p, start_s=p.start_s + delay, end_s=p.end_s + delay) for p in phases] if delay \
        else list(phases)


def timeline_height_in(uavs: int) -> float:
    """The timeline's height for a fleet of ``uavs``, inches: 0.85 in per UAV, squeezed for large fleets so
    the picture stays at most :data:`TIMELINE_MAX_IN` high."""
    return TIMELINE_BASE_IN + min(TIMELINE_PER_UAV_IN, (TIMELINE_MAX_IN - TIMELINE_BASE_IN) / max(uavs, 1)) * uavs


def predicted_phases(problem, routes: Sequence[Sequence[int]]) -> dict[str, list[Phase]]:
    """Per UAV id, the planner's model of its mission: transits ``TF_i`` (the first from the take-off command,
    climb included), scans ``TS_ij`` and the return ``TF_i,last,0``, s; from a :class:`planner.Problem` and the
    plan's routes (0-based region indices)."""
    phases: dict[str, list[Phase]] = {}
    for i, route in enumerate(routes):
        uid, now, prev, out = problem.uav_ids[i], 0.0, 0, []
        for k in route:
            transit = float(problem.flight_time[i, prev, k + 1])
            scan = float(problem.scan_time[i, k])
            out += [Phase("transit", now, now + transit), Phase("scan", now + transit, now + transit + scan,
                                                                 problem.region_ids[k])]
            now, prev = now + transit + scan, k + 1
        if route:
            out.append(Phase("return", now, now + float(problem.flight_time[i, prev, 0])))
        phases[uid] = out
    return phases


def simulated_phases(flight) -> list[Phase]:
    """A simulated :class:`sim.flight.Flight` as phases: take-off to altitude, transit to each region and its
    pass (entry waypoint to last sweep point), then the return and landing to the disarm."""
    if not flight.regions:
        return []
    phases, now = [Phase("takeoff", 0.0, float(flight.takeoff_s))], float(flight.takeoff_s)
    for visit in flight.regions:
        phases += [Phase("transit", now, float(visit.enter_s)),
                   Phase("scan", float(visit.enter_s), float(visit.leave_s), visit.region)]
        now = float(visit.leave_s)
    if np.isfinite(flight.landed_s):
        phases.append(Phase("return", now, float(flight.landed_s)))
    for before, after in zip(flight.sorties[:-1], flight.sorties[1:]):
        phases = _with_swap(phases, float(before.landed_s), float(after.takeoff_s))
    return phases


def _with_swap(phases: list[Phase], landed_s: float, takeoff_s: float) -> list[Phase]:
    """``phases`` with the battery swap ``[landed_s, takeoff_s]`` cut out of the phase that holds it: a transit
    becomes the way home, the swap and the next take-off's transit; a field's pass (a field split between
    sorties) is cut around the swap."""
    out = []
    for phase in phases:
        if phase.start_s <= landed_s and takeoff_s <= phase.end_s:
            before = "return" if phase.kind == "transit" else phase.kind
            out += [Phase(before, phase.start_s, landed_s, phase.region), Phase("swap", landed_s, takeoff_s),
                    Phase(phase.kind, takeoff_s, phase.end_s, phase.region)]
        else:
            out.append(phase)
    return out


def simulated_finish(flight, objective: str) -> float:
    """A simulated flight's finish as the plan counts it: its last sweep, or with ``landed`` its landing, s."""
    return float(flight.landed_s if objective == "landed" else flight.finish_s)


def sortie_phases(entry: UAVPlan) -> list[Phase]:
    """The plan's sorties of one UAV (its ``plan.json`` entry) as phases: each sortie from its take-off command
    to its landing, labelled with its parts, and the battery swaps between them, s."""
    phases, sorties = [], entry.sorties or ()
    for k, sortie in enumerate(sorties):
        phases.append(Phase("sortie", float(sortie.takeoff_s), float(sortie.landed_s),
                            f"{k + 1}: {', '.join(sortie.regions)}"))
        if k + 1 < len(sorties):
            phases.append(Phase("swap", float(sortie.landed_s), float(sorties[k + 1].takeoff_s)))
    return phases


def _hex(color: np.ndarray) -> str:
    return "#{:02X}{:02X}{:02X}".format(*(int(c) for c in color[:3]))


def picture_colors(scenario: Scenario) -> dict[str, str]:
    """The recording's UAV colours (``tab10``) as matplotlib hex strings, per UAV id."""
    return {uid: _hex(c) for uid, c in uav_colors([u.id for u in scenario.uavs]).items()}


def _polygon_path(polygon) -> MplPath:
    rings = [polygon.exterior, *polygon.interiors]
    return MplPath.make_compound_path(*[MplPath(np.asarray(ring.coords)[:, :2], closed=True) for ring in rings])


def _nice_length(span_m: float) -> float:
    """A round scale-bar length (1, 2 or 5 x 10^k m) near a fifth of ``span_m``."""
    target = max(span_m / 5, 1.0)
    power = 10 ** np.floor(np.log10(target))
    return float(max(m * power for m in (1, 2, 5) if m * power <= target))


def _minutes(seconds: float) -> str:
    return f"{seconds / 60:.1f} min"


def _uav_label(entry: UAVPlan, sim_finish: Mapping[str, float]) -> str:
    fields = len(entry.order)
    if not fields:
        return f"{entry.id}: idle"
    label = f"{entry.id}: {fields} field{'s' if fields > 1 else ''}, finish {_minutes(entry.finish_s)} (model)"
    if entry.id in sim_finish:
        label += f", {_minutes(sim_finish[entry.id])} (sim)"
    return label


def overview_figure(scenario: Scenario, plan: PlanFile | Mapping, missions: Sequence, sim_result=None) -> Figure:
    """The map: every field filled in the colour of the UAV that scans it, with its planned sweeps; each
    route's transits with arrows; the base; a scale bar and a north arrow (local grid north, +y); in a wind, the
    wind arrow (the way the air moves, labelled ``8 m/s from 250°``, :func:`viz.wind.draw_wind_arrow`); and a
    legend naming each UAV with its fields and finish times (model and, if simulated, simulated). Over a
    terrain the ground is drawn under it all, lightly (height bands, labelled contours and a colour bar in
    m AMSL). ``plan`` is a :class:`PlanFile` or its ``plan.json`` document."""
    from mpl_toolkits.axes_grid1.anchored_artists import AnchoredSizeBar

    plan = as_plan_file(plan)
    colors, owner = picture_colors(scenario), plan.owners()
    objective = plan.objective or "scanned"
    sim_finish = ({f.uav: simulated_finish(f, objective) for f in sim_result.flights if f.regions}
                  if sim_result else {})
    with matplotlib.rc_context(STYLE):
        fig = Figure(figsize=OVERVIEW_SIZE_IN, dpi=DPI, layout="constrained")
        ax = fig.add_subplot()
        ax.set_aspect("equal")
        for region in scenario.regions:
            color = colors.get(owner.get(region.id), UNASSIGNED)
            ax.add_patch(PathPatch(_polygon_path(region.polygon), facecolor=color, alpha=0.22, edgecolor="none",
                                   zorder=1))
            ax.add_patch(PathPatch(_polygon_path(region.polygon), facecolor="none", edgecolor=color, linewidth=1.6,
                                   zorder=3))
        airspace = getattr(scenario, "airspace", None)
        for zone in airspace.zones if airspace is not None else ():
            margin = airspace.grown(zone)
            ax.add_patch(PathPatch(_polygon_path(margin), facecolor="none", edgecolor=ZONE_COLOR, linewidth=0.8,
                                   linestyle=(0, (2, 2)), zorder=2))
            ax.add_patch(PathPatch(_polygon_path(zone.polygon), facecolor=ZONE_COLOR, alpha=0.3, hatch="//",
                                   edgecolor=ZONE_COLOR, linewidth=1.2, zorder=2))
            point = zone.polygon.representative_point()
            ax.annotate(zone.id, (point.x, point.y), ha="center", va="center", fontsize=7, color=ZONE_COLOR,
                        zorder=6)
        if airspace is not None and airspace.fence is not None:
            ax.add_patch(PathPatch(_polygon_path(airspace.fence), facecolor="none", edgecolor=ZONE_COLOR,
                                   linewidth=1.4, zorder=2))
        for mission in missions:
            if not mission.items:
                continue
            color, legs = colors[mission.uav.id], planned_legs(mission)
            sweeps = [leg[:, :2] for leg in legs["sweeps"]]
            ax.add_collection(LineCollection(sweeps, colors=color, linewidths=0.6, zorder=2))
            for leg in legs["transit"]:
                xy = leg[:, :2]
                ax.plot(xy[:, 0], xy[:, 1], color=color, linewidth=1.3, linestyle=(0, (5, 2)), zorder=4)
                if getattr(scenario, "terrain", None) is not None:  # one arrow per straight run, not per waypoint
                    xy = straight_runs(xy)
                for a, b in zip(xy[:-1], xy[1:]):
                    if np.hypot(*(b - a)) > 1.0:  # the take-off and landing are vertical: no arrow
                        # no shrinking: it would clip the short arrow's path by bisection at every draw
                        ax.add_patch(FancyArrowPatch(a + 0.45 * (b - a), a + 0.55 * (b - a), arrowstyle="-|>",
                                                     mutation_scale=16, color=color, linewidth=1.3, zorder=5,
                                                     shrinkA=0, shrinkB=0))
        halo = [withStroke(linewidth=3, foreground="white")]
        for region in scenario.regions:
            point = region.polygon.representative_point()
            ax.annotate(region.id, (point.x, point.y), ha="center", va="center", fontsize=8, zorder=6,
                        path_effects=halo)
        bx, by = scenario.base
        ax.plot([bx], [by], marker="^", markersize=12, color="black", markeredgecolor="white", zorder=7,
                linestyle="none")
        ax.annotate("base", (bx, by), xytext=(8, -14), textcoords="offset points", fontweight="bold", zorder=7,
                    path_effects=halo)
        ax.autoscale_view()
        ax.margins(0.06)
        x0, x1 = ax.get_xlim()
        if getattr(scenario, "terrain", None) is not None:
            _draw_ground(fig, ax, scenario.terrain)
        length = _nice_length(x1 - x0)
        ax.add_artist(AnchoredSizeBar(ax.transData, length, f"{length:g} m", loc="lower left", pad=0.6,
                                      sep=4, frameon=True, size_vertical=(x1 - x0) / 300))
        ax.annotate("N", xy=(0.96, 0.97), xytext=(0.96, 0.87), xycoords="axes fraction", ha="center", va="top",
                    fontweight="bold", fontsize=12,
                    arrowprops={"arrowstyle": "-|>", "color": "black", "linewidth": 1.5})
        draw_wind_arrow(ax, getattr(scenario, "wind", None), scenario.uavs, [r.polygon for r in scenario.regions])
        ax.set_xlabel("east (m)")
        ax.set_ylabel("north (m)")
        makespan = f"makespan to {MAKESPAN_ENDS[objective]} {_minutes(float(plan.makespan_s))} (model)"
        simulated = simulated_makespan(plan, sim_result) if sim_result is not None else None
        if simulated is not None:
            makespan += f", {_minutes(simulated)} (simulated)"
        fig.suptitle(f"{scenario.name}: {len(scenario.regions)} fields, {len(scenario.uavs)} UAVs, planner "
                     f"{plan.planner}, {makespan}")
        handles = [Patch(facecolor=colors[entry.id], edgecolor=colors[entry.id], alpha=0.6,
                         label=_uav_label(entry, sim_finish)) for entry in plan.uavs]
        handles += [Line2D([], [], color="black", linewidth=0.6, label="sweeps"),
                    Line2D([], [], color="black", linewidth=1.3, linestyle=(0, (5, 2)), label="transit, return"),
                    Line2D([], [], marker="^", color="black", linestyle="none", markersize=9, label="base")]
        if airspace is not None and airspace.zones:
            handles.append(Patch(facecolor=ZONE_COLOR, alpha=0.3, hatch="//", edgecolor=ZONE_COLOR,
                                 label="no-fly zone (dashed: its margin)"))
        fig.legend(handles=handles, loc="outside lower center", title="UAVs (finish times)", frameon=False, ncol=2,
                   alignment="left")
    return fig


def _draw_ground(fig: Figure, ax, terrain) -> None:
    """The terrain's height bands and contours (:mod:`viz.relief`) over the map's current limits, which stay."""
    from viz.relief import draw_relief, relief_colorbar

    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    bands = draw_relief(ax, terrain, (x0, y0, x1, y1))
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    if bands is not None:
        relief_colorbar(fig, ax, bands)


def timeline_figure(scenario: Scenario, plan: PlanFile | Mapping, sim_result=None,
                    predicted: Mapping[str, Sequence[Phase]] | None = None) -> Figure:
    """A Gantt chart, two rows per UAV: the planner's model (``predicted``, hatched; without it only the model
    finish is marked) and the simulated flight (solid): take-off, transits, each field's scan (labelled) and
    the return; the model and simulated makespans as vertical lines; in a wind, the title names the layers the
    fleet flies in. Minutes on the x axis. ``plan`` is a :class:`PlanFile` or its ``plan.json`` document."""
    plan = as_plan_file(plan)
    colors = picture_colors(scenario)
    flights = {f.uav: f for f in sim_result.flights} if sim_result is not None else {}
    entries = plan.uavs
    objective = plan.objective or "scanned"
    with matplotlib.rc_context(STYLE):
        fig = Figure(figsize=(TIMELINE_WIDTH_IN, timeline_height_in(len(entries))), dpi=DPI, layout="constrained")
        ax = fig.add_subplot()
        ticks, labels, end = [], [], 0.0
        for row, entry in enumerate(entries):
            uid, y = entry.id, 2.0 * (len(entries) - 1 - row)
            in_sorties = len(entry.sorties or ()) > 1
            model_phases = sortie_phases(entry) if in_sorties else (predicted or {}).get(uid, [])
            delay = float(entry.start_delay_s or 0.0)  # held on the ground for separation: its row starts later
            rows = [(y + 0.55, "model", _shifted(model_phases, delay), True),
                    (y - 0.25, "simulated", _shifted(simulated_phases(flights[uid]), delay) if uid in flights
                     else [], False)]
            for center, name, phases, hatched in rows:
                ticks.append(center)
                labels.append(f"{uid} {name}")
                height = 0.55 if hatched else 0.7
                if phases:
                    # one collection per row, not one bar artist per phase
                    ax.broken_barh([(p.start_s / 60, (p.end_s - p.start_s) / 60) for p in phases],
                                   (center - height / 2, height),
                                   facecolors=[phase_face(p, colors[uid], model=hatched) for p in phases],
                                   edgecolors=["#9E9E9E" if p.kind == "swap" else "white" for p in phases],
                                   hatch="///" if hatched else None, linewidth=0.6)
                for phase in phases:
                    width = (phase.end_s - phase.start_s) / 60
                    if phase.kind in ("scan", "sortie") and width > 0:
                        ax.annotate(phase.region, (phase.start_s / 60 + width / 2, center), ha="center",
                                    va="center", fontsize=7, clip_on=True, annotation_clip=True,
                                    path_effects=[withStroke(linewidth=2.5, foreground="white")])
                    end = max(end, phase.end_s)
            if entry.order:
                ax.plot([(delay + entry.finish_s) / 60], [y + 0.55], marker="|", markersize=16, color="black",
                        markeredgewidth=2)
            end = max(end, delay + float(entry.finish_s))
        model = float(plan.makespan_s)
        ax.axvline(model / 60, color="black", linestyle="--", linewidth=1.4)
        ends = "last landing" if objective == "landed" else "last sweep"
        sim = simulated_makespan(plan, sim_result) if sim_result is not None else None  # plan.json's, delays in
        span = max(end, model, sim or 0.0)

        def side(t: float, dy: float) -> dict:  # the label inside the axes: left of a line in the right half
            right = t > 0.5 * span
            return {"xytext": (-3 if right else 3, dy), "ha": "right" if right else "left"}

        ax.annotate(f"makespan (model, {ends}) {_minutes(model)}", (model / 60, 1.0),
                    xycoords=("data", "axes fraction"), textcoords="offset points", va="top", fontsize=9,
                    **side(model, -3))
        sorties = any(len(e.sorties or ()) > 1 for e in entries)
        handles = [Patch(facecolor=PHASE_COLORS.get(kind, "white" if kind == "scan" else (0.5, 0.5, 0.5, 0.3)),
                         edgecolor="black", label=name)
                   for kind, name in PHASE_NAMES.items() if kind not in ("swap", "sortie") or sorties]
        handles += [Patch(facecolor="white", edgecolor="black", hatch="///", label="model (planner)"),
                    Line2D([], [], color="black", linestyle="--", label="makespan, model")]
        if sim is not None:
            ax.axvline(sim / 60, color="#C62828", linewidth=1.6)
            ax.annotate(f"makespan (simulated, {ends}) {_minutes(sim)}", (sim / 60, 0.0),
                        xycoords=("data", "axes fraction"), textcoords="offset points", va="bottom", fontsize=9,
                        color="#C62828", **side(sim, 3))
            handles.append(Line2D([], [], color="#C62828", label="makespan, simulated"))
        handles.append(Line2D([], [], color="black", marker="|", linestyle="none", markersize=12,
                              markeredgewidth=2, label="model finish"))
        ax.set_yticks(ticks, labels)
        ax.set_xlim(0, end / 60 * 1.04 if end > 0 else 1)
        ax.set_ylim(-1.0, 2.0 * len(entries) - 0.6)
        ax.set_xlabel("time since the take-off command (min)")
        ax.grid(axis="x", color="#E0E0E0", linewidth=0.8)
        ax.set_axisbelow(True)
        wind = getattr(scenario, "wind", None)
        air = "" if wind is None or wind.calm else \
            "; wind " + ", ".join(layer_label(layer, wind) for layer, _ in flown_layers(wind, scenario.uavs))
        fig.suptitle(f"{scenario.name}: when each UAV flies what ({plan.planner}, "
                     f"{plan.costs or 'paper'} costs, objective {objective}{air})")
        fig.legend(handles=handles, loc="outside lower center", ncol=5, frameon=False)
    return fig


def save(fig: Figure, path: Path) -> Path:
    """Save ``fig`` to ``path`` (PNG or SVG by its suffix) without dates or varying ids.

    The first save lays the figure out (constrained layout); the layout is then kept, so saving the same
    figure again in another format draws it once instead of twice. The picture is drawn in memory and written
    checked (:func:`mission.formats.output.write_checked`): a write that fails or falls short is an
    :class:`~mission.formats.output.OutputError` naming ``path``.
    """
    buffer = io.BytesIO()
    with matplotlib.rc_context(STYLE):
        svg = path.suffix == ".svg"
        fig.savefig(buffer, format="svg" if svg else "png", metadata=SVG_METADATA if svg else PNG_METADATA,
                    **({} if svg else {"pil_kwargs": {"compress_level": PNG_COMPRESSION}}))
        fig.set_layout_engine(None)  # STYLE turns the rc layouts off, so no engine, no second layout pass
    return write_checked(path, buffer.getvalue())


def write_pictures(folder: str | Path, scenario: Scenario, plan: PlanFile | Mapping, missions: Sequence,
                   sim_result=None, predicted: Mapping[str, Sequence[Phase]] | None = None, *,
                   mapper: Callable[[Callable, Sequence], list] | None = None) -> list[Path]:
    """Write ``overview.png``, ``overview.svg`` and ``timeline.png`` of ``plan`` (a :class:`PlanFile`, or its
    ``plan.json`` document) into ``folder``; returns their paths.

    ``predicted`` (per UAV, :func:`predicted_phases`) draws the planner's model on the timeline. ``mapper(function,
    items)`` (default: a loop) gives ``[function(x) for x in items]``: the overview and the timeline are drawn by
    it (e.g. in two processes: at a thousand fields each takes several seconds).
    """
    folder, plan = Path(folder), as_plan_file(plan)

    def draw(picture: str) -> list[Path]:
        if picture == "overview":
            overview = overview_figure(scenario, plan, missions, sim_result)
            return [save(overview, folder / OVERVIEW_PNG), save(overview, folder / OVERVIEW_SVG)]
        return [save(timeline_figure(scenario, plan, sim_result, predicted), folder / TIMELINE_PNG)]

    pictures = ("overview", "timeline")
    drawn = mapper(draw, pictures) if mapper is not None else [draw(p) for p in pictures]
    return [path for paths in drawn for path in paths]
