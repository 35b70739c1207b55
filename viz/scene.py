"""The static part of a recording: base, regions, planned paths and the plan summary.

Everything is in local east/north/up metres (``world`` is right-handed, z up), the frame of the scenario and of
the mission items, so the recording needs no geodesy.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import rerun as rr
import shapely
from shapely.geometry import Polygon

from mission.formats.plan_file import PlanFile, as_plan_file
from mission.model.scenario import Scenario
from sim.items import Command
from viz import terrain as draped
from viz.wind import log_wind

WORLD = "world"
BASE = f"{WORLD}/base"
SUMMARY = "summary"
UNASSIGNED = np.array([150, 150, 150, 255], dtype=np.uint8)
FILL_ALPHA = 90
OUTLINE_LIFT_M = 0.5
#: photo footprints are drawn this far above the ground, under the region outlines
FOOTPRINT_LIFT_M = 0.3
SCAN_KINDS = frozenset({"sweep", "turn"})
TAB10 = ((31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40), (148, 103, 189), (140, 86, 75),
         (227, 119, 194), (127, 127, 127), (188, 189, 34), (23, 190, 207))
"""The Tableau 10 palette (matplotlib's ``tab10``), RGB 0-255."""
TAB20 = ((31, 119, 180), (174, 199, 232), (255, 127, 14), (255, 187, 120), (44, 160, 44), (152, 223, 138),
         (214, 39, 40), (255, 152, 150), (148, 103, 189), (197, 176, 213), (140, 86, 75), (196, 156, 148),
         (227, 119, 194), (247, 182, 210), (127, 127, 127), (199, 199, 199), (188, 189, 34), (219, 219, 141),
         (23, 190, 207), (158, 218, 229))
"""The Tableau 20 palette (matplotlib's ``tab20``): each ``tab10`` colour followed by a light one, RGB 0-255."""


def entity(*parts: str) -> str:
    """An entity path from ids that may hold spaces, slashes or other reserved characters."""
    return "/".join(rr.escape_entity_path_part(str(p)) for p in parts)


def uav_entity(uav_id: str) -> str:
    return f"{WORLD}/uavs/{entity(uav_id)}"


def region_entity(region_id: str) -> str:
    return f"{WORLD}/regions/{entity(region_id)}"


def uav_colors(uav_ids: Sequence[str]) -> dict[str, np.ndarray]:
    """One distinct RGBA colour (uint8 [4]) per UAV, from the ``tab10`` palette (``tab20`` beyond 10 UAVs)."""
    palette = TAB10 if len(uav_ids) <= 10 else TAB20
    return {uid: np.array([*palette[k % len(palette)], 255], dtype=np.uint8) for k, uid in enumerate(uav_ids)}


def assigned_uav(plan: PlanFile | Mapping) -> dict[str, str]:
    """Region id -> id of the UAV whose order holds it, from a ``plan.json`` (typed, or its document)."""
    return as_plan_file(plan).owners()


def triangulate(polygon: Polygon) -> tuple[np.ndarray, np.ndarray]:
    """Triangles covering ``polygon`` (holes respected): vertices ``[3t, 2]`` m and indices ``[t, 3]``."""
    triangles = shapely.get_parts(shapely.constrained_delaunay_triangles(polygon))
    vertices = np.array([np.asarray(tri.exterior.coords)[:3] for tri in triangles]).reshape(-1, 2)
    return vertices, np.arange(len(vertices), dtype=np.uint32).reshape(-1, 3)


def log_regions(rec: rr.RecordingStream, scenario: Scenario, plan: PlanFile | Mapping,
                colors: Mapping[str, np.ndarray], ground=None) -> None:
    """Each region on the ground: a filled semi-transparent mesh and an outline labelled with its id.

    Both take the colour of the UAV that scans the region (grey if none does). Over a terrain (``ground``: the
    :class:`viz.terrain.GroundGrid` the ground mesh was sampled on) they are draped on the ground: outlines
    cut at its sample spacing, fills at it or coarser (:func:`viz.terrain.drape_step`).
    """
    owner = assigned_uav(plan)
    terrain = scenario.terrain if ground is not None else None
    if terrain is not None:
        step = draped.drape_step([region.polygon for region in scenario.regions], ground.step)
    for region in scenario.regions:
        color = colors.get(owner.get(region.id), UNASSIGNED)
        path = region_entity(region.id)
        rings = [region.polygon.exterior, *region.polygon.interiors]
        cx, cy = region.center
        if terrain is None:
            vertices, triangles = triangulate(region.polygon)
            vertices = np.c_[vertices, np.zeros(len(vertices))]
            strips = [np.c_[np.asarray(ring.coords), np.full(len(ring.coords), OUTLINE_LIFT_M)] for ring in rings]
            label_z = OUTLINE_LIFT_M
        else:
            vertices, triangles = draped.drape_polygon(terrain, region.polygon, step)
            strips = [draped.drape_ring(terrain, ring.coords, ground.step) for ring in rings]
            label_z = float(draped.ground_z(terrain, cx, cy)) + draped.OUTLINE_LIFT_M
        fill = np.array([*color[:3], FILL_ALPHA], dtype=np.uint8)
        rec.log(f"{path}/fill", rr.Mesh3D(vertex_positions=vertices,
                                          vertex_normals=np.tile([0.0, 0.0, 1.0], (len(vertices), 1)),
                                          triangle_indices=triangles, albedo_factor=fill), static=True)
        label = f"{region.id} ({owner.get(region.id, 'unassigned')})"
        rec.log(f"{path}/outline", rr.LineStrips3D(strips, colors=color, radii=rr.Radius.ui_points(1.5)),
                static=True)
        rec.log(f"{path}/label", rr.Points3D([[cx, cy, label_z]], colors=color, labels=label,
                                             radii=rr.Radius.ui_points(2.0), show_labels=True), static=True)


#: no-fly zones: translucent red volumes, their outlines opaque
ZONE_FILL = np.array([192, 57, 43, 70], dtype=np.uint8)
ZONE_LINE = np.array([192, 57, 43, 255], dtype=np.uint8)


def zone_volume(polygon: Polygon, low: float, high: float) -> tuple[np.ndarray, np.ndarray]:
    """A prism over ``polygon`` from ``low`` to ``high`` m: vertices ``[v, 3]`` and triangles ``[t, 3]`` of its
    walls (each ring's edges) and of its top and bottom (:func:`triangulate`)."""
    parts, faces, count = [], [], 0
    for ring in [polygon.exterior, *polygon.interiors]:
        xy = np.asarray(ring.coords)[:-1]
        k = len(xy)
        parts.append(np.r_[np.c_[xy, np.full(k, low)], np.c_[xy, np.full(k, high)]])
        i = np.arange(k)
        j = (i + 1) % k
        faces.append(count + np.r_[np.c_[i, j, k + j], np.c_[i, k + j, k + i]])
        count += 2 * k
    flat, triangles = triangulate(polygon)
    for z in (low, high):
        parts.append(np.c_[flat, np.full(len(flat), z)])
        faces.append(count + triangles)
        count += len(flat)
    return np.concatenate(parts), np.concatenate(faces).astype(np.uint32)


def log_airspace(rec: rr.RecordingStream, scenario: Scenario) -> None:
    """Each no-fly zone as a translucent red volume from its floor to its ceiling (the airspace's
    ``max_altitude`` without one), outlined at both and labelled; the fence as a red outline on the ground and at
    ``max_altitude``."""
    airspace = getattr(scenario, "airspace", None)
    if airspace is None:
        return
    top = float(airspace.max_altitude)
    for zone in airspace.zones:
        low = 0.0 if zone.floor is None else float(zone.floor)
        high = top if zone.ceiling is None else float(zone.ceiling)
        vertices, triangles = zone_volume(zone.polygon, low, high)
        path = f"{WORLD}/airspace/{entity(zone.id)}"
        rec.log(f"{path}/volume", rr.Mesh3D(vertex_positions=vertices, triangle_indices=triangles,
                                            albedo_factor=ZONE_FILL), static=True)
        ring = np.asarray(zone.polygon.exterior.coords)
        rec.log(f"{path}/outline", rr.LineStrips3D([np.c_[ring, np.full(len(ring), z)] for z in (low, high)],
                                                   colors=ZONE_LINE, radii=rr.Radius.ui_points(1.0)), static=True)
        c = zone.polygon.representative_point()
        rec.log(f"{path}/label", rr.Points3D([[c.x, c.y, high]], colors=ZONE_LINE, labels=f"no-fly: {zone.id}",
                                             radii=rr.Radius.ui_points(2.0), show_labels=True), static=True)
    if airspace.fence is not None:
        ring = np.asarray(airspace.fence.exterior.coords)
        rec.log(f"{WORLD}/airspace/fence", rr.LineStrips3D([np.c_[ring, np.full(len(ring), z)] for z in (0.0, top)],
                                                          colors=ZONE_LINE, radii=rr.Radius.ui_points(1.5)),
                static=True)


def log_base(rec: rr.RecordingStream, scenario: Scenario, *, labelled: bool = True) -> None:
    """The base as a white point; labelled ``base`` unless ``labelled`` is False (the timeline then labels it
    over time with the UAVs on the ground, which a static label would hide)."""
    x, y = scenario.base
    rec.log(BASE, rr.Points3D([[x, y, 0.0]], labels="base" if labelled else None, colors=[255, 255, 255],
                              radii=rr.Radius.ui_points(7.0), show_labels=True), static=True)


def planned_legs(mission) -> dict[str, list[np.ndarray]]:
    """A UAV mission's planned path as polylines ``[k, 3]`` (local m, z above home), split by leg kind.

    Returns ``{"transit": [...], "sweeps": [...]}``: take-off, transits and the return to launch, and the
    sweep lines with the turns between them. The path starts on the ground at home; the return to launch
    flies back at the altitude of the previous item and lands.
    """
    home = np.array([*mission.home, 0.0])
    point, legs, current, current_kind = home, {"transit": [], "sweeps": []}, [home], "transit"
    for item in mission.items:
        if not item.is_nav:
            continue
        if item.command == Command.NAV_RETURN_TO_LAUNCH:  # return waypoints before it fly to their own points
            targets = [np.array([*mission.home, point[2]]), home]
        else:
            targets = [np.array([item.x, item.y, item.z], dtype=float)]
        kind = "sweeps" if item.kind in SCAN_KINDS else "transit"
        if kind != current_kind:
            if len(current) > 1:
                legs[current_kind].append(np.array(current))
            current, current_kind = [point], kind
        current.extend(targets)
        point = targets[-1]
    if len(current) > 1:
        legs[current_kind].append(np.array(current))
    return legs


def log_planned_paths(rec: rr.RecordingStream, missions: Sequence, colors: Mapping[str, np.ndarray]) -> None:
    """Each UAV's planned transits (thin) and sweeps (thicker) at its altitude, from its mission items."""
    for mission in missions:
        if not mission.items:
            continue
        color = colors[mission.uav.id]
        legs = planned_legs(mission)
        base = f"{WORLD}/plan/{entity(mission.uav.id)}"
        if legs["transit"]:
            rec.log(f"{base}/transit", rr.LineStrips3D(legs["transit"], colors=np.r_[color[:3], 160],
                                                       radii=rr.Radius.ui_points(0.75)), static=True)
        if legs["sweeps"]:
            rec.log(f"{base}/sweeps", rr.LineStrips3D(legs["sweeps"], colors=color,
                                                      radii=rr.Radius.ui_points(1.25)), static=True)


#: where each objective's makespan ends, as the summary and the events log label it
MAKESPAN_ENDS = {"scanned": "the end of the last sweep", "landed": "the last landing"}
#: each objective's per-UAV finish, as the summary's table heads it
FINISH_WORDS = {"scanned": "last sweep", "landed": "landing"}
COST_WORDS = {"paper": "the paper's corrected Eq. 7 (straight legs at constant speed)",
              "flight": "the flight-time costs (the mission items timed as they are flown)"}


def objective_of(plan: PlanFile) -> str:
    """The plan's objective, ``scanned`` for a plan written before it had one."""
    return plan.objective or "scanned"


def simulated_makespan(plan: PlanFile, sim_result) -> float | None:
    """The simulated makespan as ``plan.json``'s ``sim.makespan_s`` counts it (:meth:`PlanFile.with_sim`): to the
    last sweep, or with ``landed`` to the last landing, on the fleet's clock, s; None if it never ends."""
    return plan.with_sim(sim_result).sim.makespan_s


def summary_markdown(scenario: Scenario, plan: PlanFile | Mapping, sim_result=None) -> str:
    """The plan summary as markdown: planner, makespans (model and simulated, labelled with where the plan's
    objective ends them: the last sweep or the last landing, the figures of ``plan.json``) and per-UAV orders."""
    plan = as_plan_file(plan)
    objective = objective_of(plan)
    sim_flights = {f.uav: f for f in sim_result.flights} if sim_result is not None else {}
    model = float(plan.makespan_s)
    lines = [f"# {scenario.name}", "",
             f"**planner** `{plan.planner}` (seed {plan.seed}, status {plan.status}, "
             f"{plan.runtime_s if plan.runtime_s is not None else 0:.2f} s)", "",
             f"**makespan** to {MAKESPAN_ENDS[objective]}: model {model:.1f} s ({model / 60:.1f} min)"]
    sim = simulated_makespan(plan, sim_result) if sim_result is not None else None
    if sim is not None:
        ratio = f", {sim / model:.3f} x model" if model > 0 else ""
        lines[-1] += f", simulated {sim:.1f} s ({sim / 60:.1f} min{ratio})"
    total_area = sum(r.area for r in scenario.regions)
    lines += ["", f"{len(scenario.regions)} regions, {total_area / 1e4:.1f} ha; {len(scenario.uavs)} UAVs", ""]
    planned = all(entry.flight_distance_m is not None for entry in plan.uavs)
    header = f"| UAV | order | model {FINISH_WORDS[objective]} s |" + (" planned km |" if planned else "")
    rule = "|---|---|---:|" + ("---:|" if planned else "")
    if sim_result is not None:
        header += " sim last sweep s | sim landed s | flown km |"
        rule += "---:|---:|---:|"
    lines += [header, rule]
    for entry in plan.uavs:
        row = f"| {entry.id} | {' → '.join(entry.order) or '—'} | {entry.finish_s:.1f} |"
        if planned:
            row += f" {entry.flight_distance_m / 1000:.2f} |"
        flight = sim_flights.get(entry.id)
        if flight is not None:
            row += f" {flight.finish_s:.1f} | {flight.landed_s:.1f} | {flight.distance_m / 1000:.2f} |"
        elif sim_result is not None:
            row += " — | — | — |"
        lines.append(row)
    lines += _sortie_lines(plan)
    if sim_result is not None and sim_result.coverage:
        cover = np.array(list(sim_result.coverage.values()), dtype=float)
        worst = min(sim_result.coverage, key=sim_result.coverage.get)
        lines += ["", f"**coverage** (simulated camera footprint / region area): mean {cover.mean():.1%}, "
                      f"lowest {cover.min():.1%} ({worst})"]
    costs = COST_WORDS.get(plan.costs or "paper", f"the {plan.costs} costs")
    lines += ["", f"Model times: {costs}, from take-off to {MAKESPAN_ENDS[objective]}"
                  f"{' (no return)' if objective == 'scanned' else ''}. Simulated times: the mission items flown "
                  "with acceleration, corner blending, climb, return to launch and landing."]
    return "\n".join(lines)


def _sortie_lines(plan: PlanFile) -> list[str]:
    """Per UAV flown in sorties, each sortie's fields (``id#k`` for a part) and times, with the simulated
    reserve left at its landing when the plan was simulated."""
    flown = {u.id: u.sorties or () for u in plan.sim.uavs} if plan.sim is not None else {}
    out = []
    for entry in plan.uavs:
        if not entry.sorties:
            continue
        cells = []
        for k, sortie in enumerate(entry.sorties):
            sim = flown.get(entry.id, ())
            left = sim[k].reserve_s if k < len(sim) else None
            cells.append(f"{k + 1}) {', '.join(sortie.regions)}: {sortie.takeoff_s / 60:.1f}-"
                         f"{sortie.landed_s / 60:.1f} min" + (f", {left / 60:.1f} min left" if left is not None
                                                              else ""))
        out.append(f"- **{entry.id}** sorties: " + "; ".join(cells))
    return ["", "**sorties** (battery swaps at the base between them):", *out] if out else []


def log_summary(rec: rr.RecordingStream, scenario: Scenario, plan: PlanFile | Mapping, sim_result=None) -> None:
    rec.log(SUMMARY, rr.TextDocument(summary_markdown(scenario, plan, sim_result),
                                     media_type=rr.MediaType.MARKDOWN), static=True)


def log_footprints(rec: rr.RecordingStream, missions: Sequence, colors: Mapping[str, np.ndarray],
                   terrain=None) -> None:
    """The ground footprints of the photos of every UAV with a camera survey (outlines just above the ground,
    so the overlap between neighbouring photos and lines shows; over a ``terrain``, each corner on it)."""
    from mission.stages.photos import pass_footprints

    for mission in missions:
        rectangles = [c for corners in pass_footprints(mission).values() for c in corners]
        if not rectangles:
            continue
        if terrain is None:
            strips = [np.c_[np.vstack([c, c[:1]]), np.full(5, FOOTPRINT_LIFT_M)] for c in rectangles]
        else:
            rings = np.array([np.vstack([c, c[:1]]) for c in rectangles], dtype=float)
            z = draped.ground_z(terrain, rings[..., 0], rings[..., 1]) + draped.FOOTPRINT_LIFT_M
            strips = list(np.concatenate([rings, z[..., None]], axis=-1))
        rec.log(f"{WORLD}/plan/{entity(mission.uav.id)}/footprints",
                rr.LineStrips3D(strips, colors=np.r_[colors[mission.uav.id][:3], 90], radii=rr.Radius.ui_points(0.5)),
                static=True)


def log_scene(rec: rr.RecordingStream, scenario: Scenario, plan: PlanFile | Mapping, missions: Sequence,
              sim_result=None) -> dict[str, np.ndarray]:
    """Log the whole static scene of ``plan`` (a :class:`PlanFile`, or its ``plan.json`` document); returns the
    UAV colours used, for the timeline. Over a terrain the ground is a shaded mesh (:mod:`viz.terrain`) under
    the fields, base, planned paths and simulated tracks, and the fields lie on it; in a wind, an arrow at the
    base shows it (:func:`viz.wind.log_wind`)."""
    plan = as_plan_file(plan)
    colors = uav_colors([u.id for u in scenario.uavs])
    terrain = getattr(scenario, "terrain", None)
    rec.log(WORLD, rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    ground = None
    if terrain is not None:
        tracks = [f.track for f in sim_result.flights] if sim_result is not None else []
        ground = draped.log_ground(rec, terrain, draped.extent(draped.scene_points(scenario, missions, tracks)))
    log_base(rec, scenario, labelled=sim_result is None)
    log_regions(rec, scenario, plan, colors, ground)
    log_airspace(rec, scenario)
    log_wind(rec, scenario)
    log_planned_paths(rec, missions, colors)
    log_footprints(rec, missions, colors, terrain)
    log_summary(rec, scenario, plan, sim_result)
    return colors
