"""The Rerun recording, read back with rerun's own reader (``rerun.chunk.RrdReader``)."""

from __future__ import annotations

import json
import subprocess
import uuid
from collections import defaultdict
from pathlib import Path

import numpy as np
import pyarrow as pa
import pytest
import shapely
from conftest import FARM
from rerun.chunk import RrdReader
from rrd import assert_verifies

from mission.cli.main import main
from mission.formats.plan_file import plan_document
from mission.inputs.scenario_file import load_scenario, parse_scenario
from mission.stages.missions import build_missions
from planner import solve
from sim.run import simulate_missions
from viz.recording import write_recording
from viz.scene import triangulate, uav_colors
from viz.timeline import MIN_CONTRAST, THEME_BACKGROUNDS, TIMELINE, contrast_ratio, ground_labels, on_ground

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
RATE_HZ = 2.0


class Recording:
    """Every chunk of a ``.rrd`` file's recording, grouped by entity path (leading ``/`` dropped)."""

    def __init__(self, path: Path):
        self.path = path
        reader = RrdReader(path)
        assert len(reader.recordings()) == 1
        self.blueprints = reader.blueprints()
        self.batches: dict[str, list[pa.RecordBatch]] = defaultdict(list)
        for chunk in reader.stream():
            self.batches[chunk.entity_path.lstrip("/")].append(chunk.to_record_batch())
        #: the default blueprint's components by entity path: ``{path: {component: value of its last row}}``
        self.layout: dict[str, dict] = defaultdict(dict)
        for store in self.blueprints:
            for chunk in reader.stream(store=store):
                batch = chunk.to_record_batch()
                for name in batch.schema.names:
                    if ":" in name:
                        self.layout[chunk.entity_path.lstrip("/")][name] = batch.column(name).to_pylist()[-1]

    def view_property(self, archetype: str, component: str) -> dict[str, list]:
        """One property of the views (``VisibleTimeRanges``, ``ranges``), by the view's display name."""
        names = {path: parts["ViewBlueprint:display_name"][0] for path, parts in self.layout.items()
                 if "ViewBlueprint:display_name" in parts}
        return {names[path.removesuffix(f"/{archetype}")]: parts[f"{archetype}:{component}"]
                for path, parts in self.layout.items() if path.endswith(f"/{archetype}")}

    def column(self, entity: str, component: str) -> list:
        """The rows of one component of one entity, in logging order (one list per row)."""
        return [row for batch in self.batches[entity] if component in batch.schema.names
                for row in batch.column(component).to_pylist()]

    def times(self, entity: str) -> np.ndarray:
        """All ``sim_time`` values of an entity, s."""
        return np.concatenate([batch.column(TIMELINE).cast(pa.int64()).to_numpy() / 1e9
                               for batch in self.batches[entity] if TIMELINE in batch.schema.names] or [[]])


def pipeline(scenario, planner="appa"):
    plan = solve(scenario.problem(), planner, seed=0)
    missions = build_missions(scenario, plan)
    return plan_document(scenario, plan), missions, simulate_missions(scenario, missions)


@pytest.fixture(scope="module")
def orchards(tmp_path_factory):
    scenario = load_scenario(SCENARIOS / "orchards.yaml")
    document, missions, sim = pipeline(scenario)
    path = write_recording(tmp_path_factory.mktemp("rec") / "recording.rrd", scenario, document, missions, sim,
                           rate_hz=RATE_HZ)
    return scenario, document, missions, sim, Recording(path)


def test_every_uav_and_region_has_its_entities(orchards):
    """Each region has its filled mesh, outline and label; each UAV its point, trail, state lane and plans."""
    scenario, document, _, _, rec = orchards
    for region in scenario.regions:
        for part, component in (("fill", "Mesh3D:vertex_positions"), ("outline", "LineStrips3D:strips"),
                                ("label", "Points3D:labels")):
            assert rec.column(f"world/regions/{region.id}/{part}", component), (region.id, part)
        assert rec.column(f"world/regions/{region.id}/label", "Points3D:labels") == [[
            f"{region.id} ({next(u['id'] for u in document['uavs'] if region.id in u['order'])})"]]
    for entry in document["uavs"]:
        uid = entry["id"]
        assert rec.column(f"world/uavs/{uid}", "Points3D:positions"), uid
        assert rec.column(f"world/uavs/{uid}/trail", "LineStrips3D:strips"), uid
        assert rec.column(f"states/{uid}", "StateChange:state"), uid
        if entry["order"]:
            assert rec.column(f"world/plan/{uid}/sweeps", "LineStrips3D:strips"), uid
    assert rec.column("world/base", "Points3D:positions") == [[[0.0, 0.0, 0.0]]]
    assert rec.blueprints, "the default layout travels in the file"


def test_sim_time_spans_the_simulated_mission(orchards):
    """Each UAV's samples run from its take-off command to its landing; the plots span the whole mission."""
    *_, sim, rec = orchards
    for flight in sim.flights:
        t = rec.times(f"world/uavs/{flight.uav}")
        assert t.min() == pytest.approx(float(flight.track.t[0]), abs=1e-6)
        assert t.max() == pytest.approx(float(flight.landed_s), abs=1e-3)
    t = rec.times("plots/speed")
    assert t.max() == pytest.approx(max(f.landed_s for f in sim.flights), abs=1e-3)
    assert t.max() >= sim.makespan_s


def test_tracks_are_downsampled_to_the_rate(orchards):
    """Positions are logged at about RATE_HZ (not at the simulator's step), each sample on the track."""
    *_, sim, rec = orchards
    for flight in sim.flights:
        t = rec.times(f"world/uavs/{flight.uav}")
        positions = np.array([row[0] for row in rec.column(f"world/uavs/{flight.uav}", "Points3D:positions")])
        span = flight.landed_s - flight.track.t[0]
        assert len(positions) <= span * RATE_HZ + 2
        assert np.diff(t[: len(positions)]).max() <= 1 / RATE_HZ + 1e-6
        track = flight.track
        assert len(track.t) > len(positions), "the simulator samples finer than the recording"
        at = np.searchsorted(track.t, t[len(t) // 2])
        near = np.hypot(track.x[at - 1:at + 1] - positions[len(t) // 2][0],
                        track.y[at - 1:at + 1] - positions[len(t) // 2][1]).min()
        assert near <= max(flight.track.speed) / RATE_HZ


def test_positions_stay_within_the_scenario_bounds(orchards):
    """Every recorded UAV position is over the surveyed area (bounds of base and regions, plus a swath) and
    between the ground and the highest flight altitude."""
    scenario, _, _, sim, rec = orchards
    x0, y0, x1, y1 = shapely.union_all([r.polygon for r in scenario.regions]
                                       + [shapely.Point(scenario.base)]).bounds
    margin = max(u.scan_width for u in scenario.uavs)
    top = max(max(u.altitude for u in scenario.uavs), 15.0)
    for uav in scenario.uavs:
        xyz = np.array([row[0] for row in rec.column(f"world/uavs/{uav.id}", "Points3D:positions")])
        assert (xyz[:, 0] >= x0 - margin).all() and (xyz[:, 0] <= x1 + margin).all()
        assert (xyz[:, 1] >= y0 - margin).all() and (xyz[:, 1] <= y1 + margin).all()
        assert (xyz[:, 2] >= -1e-6).all() and (xyz[:, 2] <= top + 1e-3).all()
        assert xyz[:, 2].max() == pytest.approx(uav.altitude, abs=0.5), "it flies at its altitude"


def test_summary_names_planner_makespan_and_orders(orchards):
    """The markdown summary names the planner, the model and simulated makespans and every UAV's order."""
    _, document, _, sim, rec = orchards
    (text,), = rec.column("summary", "TextDocument:text")
    assert rec.column("summary", "TextDocument:media_type") == [["text/markdown"]]
    assert f"`{document['planner']}`" in text
    assert f"model {document['makespan_s']:.1f} s" in text
    assert f"simulated {sim.makespan_s:.1f} s" in text
    for entry in document["uavs"]:
        assert f"| {entry['id']} | {' → '.join(entry['order'])} |" in text


def test_regions_take_the_colour_of_their_uav(orchards):
    """A region's fill and outline have the RGB of the UAV the plan assigned it to; fills are translucent."""
    scenario, document, _, _, rec = orchards
    uav_rgb = {u.id: rec.column(f"world/uavs/{u.id}", "Points3D:colors")[0][0] >> 8 for u in scenario.uavs}
    assert len(set(uav_rgb.values())) == len(uav_rgb), "UAVs are told apart by colour"
    for entry in document["uavs"]:
        for region in entry["order"]:
            (fill,), = rec.column(f"world/regions/{region}/fill", "Mesh3D:albedo_factor")
            (outline,), = rec.column(f"world/regions/{region}/outline", "LineStrips3D:colors")
            assert fill >> 8 == uav_rgb[entry["id"]] == outline >> 8
            assert 0 < fill & 0xFF < 255


@pytest.mark.parametrize("count, name", [(4, "tab10"), (12, "tab20")])
def test_uav_colours_are_matplotlibs_tableau_palette(count, name):
    """The recording's UAV colours are matplotlib's tab10 (tab20 beyond 10 UAVs), opaque, without importing it."""
    import matplotlib

    cmap = matplotlib.colormaps[name]
    colors = uav_colors([f"U{k}" for k in range(count)])
    expected = [np.round(np.array(cmap(k % cmap.N)) * 255).astype(np.uint8) for k in range(count)]
    assert [c.tolist() for c in colors.values()] == [e.tolist() for e in expected]
    assert len({tuple(c) for c in colors.values()}) == count


def test_region_mesh_covers_exactly_the_polygon():
    """The triangulation of a concave polygon with a hole has the polygon's area and stays inside it."""
    polygon = shapely.Polygon([(0, 0), (40, 0), (40, 30), (20, 30), (20, 10), (0, 10)],
                              holes=[[(30, 5), (35, 5), (35, 20), (30, 20)]])
    vertices, triangles = triangulate(polygon)
    corners = vertices[triangles]
    u, v = corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]
    areas = 0.5 * np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0])
    assert areas.sum() == pytest.approx(polygon.area)
    centroids = shapely.points(corners.mean(axis=1))
    assert shapely.contains(polygon, centroids).all()


def test_planned_sweeps_fly_at_the_uav_altitude_over_its_regions(orchards):
    """Each UAV's planned sweep strips are at its altitude and inside (or on) the regions it scans."""
    scenario, document, _, _, rec = orchards
    regions = {r.id: r.polygon for r in scenario.regions}
    for uav, entry in zip(scenario.uavs, document["uavs"]):
        (strips,) = rec.column(f"world/plan/{uav.id}/sweeps", "LineStrips3D:strips")
        points = np.concatenate([np.array(s) for s in strips])
        assert np.allclose(points[:, 2], uav.altitude)
        covered = shapely.union_all([regions[r] for r in entry["order"]]).buffer(uav.scan_width)
        assert shapely.contains(covered, shapely.points(points[:, :2])).all()


def test_states_show_each_region_being_scanned_and_the_landing(orchards):
    """Each UAV's state lane passes through scanning every region of its order, in order, and ends landed."""
    _, document, _, _, rec = orchards
    for entry in document["uavs"]:
        states = [row[0] for row in rec.column(f"states/{entry['id']}", "StateChange:state")]
        scans = [s.removeprefix("scanning ") for s in states if s.startswith("scanning ")]
        assert list(dict.fromkeys(scans)) == entry["order"]
        assert states[-1] == "landed"


def test_covered_area_ends_at_the_simulated_coverage(orchards):
    """The fleet curve of the area plot rises to the simulator's covered share of the survey area."""
    scenario, _, _, sim, rec = orchards
    rows = rec.column("plots/coverage", "Scalars:scalars")
    fleet = np.array([row[-1] for row in rows])
    area = {r.id: r.area for r in scenario.regions}
    expected = 100 * sum(area[k] * sim.coverage[k] for k in area) / sum(area.values())
    assert fleet[-1] == pytest.approx(expected, rel=1e-6)
    assert fleet[0] == 0 and (np.diff(fleet) >= -1e-9).all()
    assert np.array(rows[-1][:-1]).sum() == pytest.approx(fleet[-1])


def test_a_uav_with_nothing_to_fly_is_recorded_on_the_ground(tmp_path):
    """A UAV the plan leaves idle still gets its entities; the recording is written without errors."""
    scenario = parse_scenario({
        "name": "idle", "uavs": [{"id": "fast", "max_speed": 15, "altitude": 50, "scan_width": 30},
                                 {"id": "idle", "max_speed": 2, "altitude": 40, "scan_width": 5}],
        "regions": [{"id": "R1", "polygon": [[100, 0], [200, 0], [200, 100], [100, 100]],
                     "scan_speed": {"fast": 10, "idle": 1}}]})
    document, missions, sim = pipeline(scenario)
    assert document["uavs"][1]["order"] == []
    rec = Recording(write_recording(tmp_path / "r.rrd", scenario, document, missions, sim))
    assert rec.column("world/regions/R1/fill", "Mesh3D:albedo_factor")
    assert "world/plan/idle/sweeps" not in rec.batches
    assert "| idle | — |" in rec.column("summary", "TextDocument:text")[0][0]


def test_plan_command_writes_the_recording_unless_told_not_to(planned_example1, planned_example1_bare):
    """``plan`` writes DIR/recording.rrd next to plan.json; ``--no-recording`` leaves it out."""
    rec = Recording(planned_example1 / "recording.rrd")
    planner = json.loads((planned_example1 / "plan.json").read_text())["planner"]
    assert f"`{planner}`" in rec.column("summary", "TextDocument:text")[0][0]
    bare = planned_example1_bare
    assert (bare / "plan.json").is_file() and not (bare / "recording.rrd").exists()


def test_view_without_a_recording_is_a_one_line_error(tmp_path, capsys):
    """``view DIR`` on a folder without a recording exits 2 with one line naming the file, opening nothing."""
    assert main(["view", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and str(tmp_path / "recording.rrd") in err


def test_swath_is_painted_only_over_the_regions_each_uav_scans(orchards):
    """The ground swath of each UAV is its scan width wide and lies over the regions of its order."""
    scenario, document, _, _, rec = orchards
    regions = {r.id: r.polygon for r in scenario.regions}
    for uav, entry in zip(scenario.uavs, document["uavs"]):
        # radii are float32: a camera's line spacing (45.8752 m) does not round-trip exactly
        assert rec.column(f"world/uavs/{uav.id}/swath", "LineStrips3D:radii") == [[pytest.approx(uav.scan_width / 2,
                                                                                               rel=1e-6)]]
        strips = [row[0] for row in rec.column(f"world/uavs/{uav.id}/swath", "LineStrips3D:strips")]
        points = np.concatenate([np.array(s) for s in strips])
        assert len(strips) > 0 and np.all(points[:, 2] < 1)
        covered = shapely.union_all([regions[r] for r in entry["order"]]).buffer(uav.scan_width)
        assert shapely.contains(covered, shapely.points(points[:, :2])).all()


def test_spawn_without_a_recording_is_refused_before_any_work(tmp_path, capsys):
    """``--spawn --no-recording`` is a contradiction: exit 2, one line, nothing written."""
    out = tmp_path / "never"
    assert main(["plan", "--no-pictures", str(SCENARIOS / "example1.yaml"), "--out", str(out), "--no-recording",
                 "--spawn"]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
    assert not out.exists()


@pytest.fixture
def viewer_calls(monkeypatch):
    """Record the viewer commands instead of starting a viewer (which keeps running), on a display."""
    import viz.viewer

    calls = []

    class FakePopen:
        def __init__(self, command, **kwargs):
            calls.append([str(c) for c in command])

        def wait(self, timeout=None):
            raise subprocess.TimeoutExpired("rerun", timeout)

    monkeypatch.setenv("DISPLAY", ":0")
    monkeypatch.setattr(viz.viewer.subprocess, "Popen", FakePopen)
    return calls


def test_spawn_and_view_open_the_final_recording_in_rerun(tmp_path, viewer_calls, capsys):
    """``plan --spawn`` and ``view DIR`` start the Rerun viewer on DIR/recording.rrd, a file that exists."""
    out = tmp_path / "spawned"
    assert main(["plan", "--no-pictures", str(SCENARIOS / "example1.yaml"), "--out", str(out), "--spawn"]) == 0
    assert main(["view", str(out)]) == 0
    assert main(["view", str(out / "recording.rrd")]) == 0
    assert len(viewer_calls) == 3
    for command in viewer_calls:
        assert command[-1] == str(out / "recording.rrd") and Path(command[-1]).is_file()
        assert command[1:3] == ["-m", "rerun"]


def test_events_log_each_region_pass_at_its_simulated_time(orchards):
    """The events log has, for every region, a start and an end line at the simulator's enter/leave times."""
    *_, sim, rec = orchards
    texts = [row[0] for row in rec.column("events", "TextLog:text")]
    times = dict(zip(texts, rec.times("events")))
    for flight in sim.flights:
        for visit in flight.regions:
            assert times[f"{flight.uav} starts scanning {visit.region}"] == pytest.approx(visit.enter_s, abs=1e-6)
            assert times[f"{flight.uav} done with {visit.region}"] == pytest.approx(visit.leave_s, abs=1e-6)
        assert times[f"{flight.uav} landed and disarmed"] == pytest.approx(flight.landed_s, abs=1e-6)
    assert times["makespan: the last region is scanned"] == pytest.approx(sim.makespan_s, abs=1e-6)


def test_without_a_simulation_the_static_scene_is_still_recorded(tmp_path):
    """With no SimResult the recording holds the regions, the planned paths and the model-only summary."""
    scenario = load_scenario(SCENARIOS / "orchards.yaml")
    plan = solve(scenario.problem(), "appa", seed=0)
    missions = build_missions(scenario, plan)
    rec = Recording(write_recording(tmp_path / "static.rrd", scenario, plan_document(scenario, plan), missions,
                                    None))
    assert all(rec.column(f"world/regions/{r.id}/fill", "Mesh3D:vertex_positions") for r in scenario.regions)
    assert all(rec.column(f"world/plan/{u.id}/sweeps", "LineStrips3D:strips") for u in scenario.uavs)
    assert not any(path.startswith(("world/uavs", "plots", "states", "events")) for path in rec.batches)
    text = rec.column("summary", "TextDocument:text")[0][0]
    assert f"model {plan.makespan:.1f} s" in text and "simulated" not in text.split("Model times")[0]


def test_simulate_rewrites_the_recording_with_the_new_flight(tmp_path):
    """`simulate DIR` after changing the scenario's sim parameters (and `export DIR`, which rewrites the mission
    files they change) rewrites recording.rrd, so the summary shows the new simulated makespan, the same one
    plan.json now holds; ``rerun rrd verify`` accepts the rewritten recording."""
    scenario = tmp_path / "small-farm.yaml"
    scenario.write_text(FARM.read_text())
    out = tmp_path / "out"
    assert main(["plan", "--no-pictures", str(scenario), "--planner", "appa", "--out", str(out)]) == 0
    before = json.loads((out / "plan.json").read_text())["sim"]["makespan_s"]
    scenario.write_text(scenario.read_text().replace("base: [0.0, 0.0]", "base: [0.0, 0.0]\nsim: {accel: 0.8}"))
    assert main(["export", str(out)]) == 0
    assert main(["simulate", str(out)]) == 0
    after = json.loads((out / "plan.json").read_text())["sim"]["makespan_s"]
    assert after > before
    (text,), = Recording(out / "recording.rrd").column("summary", "TextDocument:text")
    assert f"simulated {after:.1f} s" in text and f"simulated {before:.1f} s" not in text
    assert_verifies(out / "recording.rrd")
    assert sorted(p.name for p in out.iterdir() if p.name.startswith(".")) == [".uav-mission-manifest.json"]


def test_the_viewer_opens_on_the_whole_mission_from_take_off(orchards):
    """The time panel is on sim_time, expanded, looping over a selection from the take-off command
    (0 s) to the last landing, at a speed that plays it in about two minutes; the plots and the state lanes
    show the whole mission (all data, and an x axis from 0 to the last landing), not a window around the
    cursor."""
    *_, sim, rec = orchards
    panel = rec.layout["time_panel"]
    end = max(f.landed_s for f in sim.flights)
    assert panel["TimePanelBlueprint:timeline"] == ["sim_time"]
    assert "TimePanelBlueprint:play_state" not in panel  # not in 0.47's schema: `rrd verify` refused it
    assert panel["TimePanelBlueprint:loop_mode"] == [3], "LoopMode.All"
    assert panel["TimePanelBlueprint:state"] == [3], "PanelState.Expanded"
    (selection,) = panel["TimePanelBlueprint:time_selection"]
    assert selection["min"] == 0 and selection["max"] / 1e9 == pytest.approx(end, abs=1e-3)
    assert end / panel["TimePanelBlueprint:playback_speed"][0] == pytest.approx(120, rel=0.1)
    ranges = rec.view_property("VisibleTimeRanges", "ranges")
    axes = rec.view_property("TimeAxis", "view_range")
    for view in ("speed (m/s)", "area covered (% of survey)", "state"):
        assert ranges[view] == [{"timeline": "sim_time", "range": {"start": None, "end": None}}], view
        (axis,) = axes[view]
        assert axis["start"] == 0 and axis["end"] / 1e9 == pytest.approx(end, abs=1e-3), view


def test_the_layout_gives_every_uav_a_state_lane_and_the_summary_the_full_width(orchards):
    """The summary and the events share a full-width row below the 3D view and the plots (so the table's
    columns fit at 1280 px), and the state lanes get a row share that grows with the fleet."""
    scenario, *_, rec = orchards
    containers = {path: parts for path, parts in rec.layout.items() if path.startswith("container/")}
    (root,) = rec.layout["viewport"]["ViewportBlueprint:root_container"]
    top = containers[f"container/{uuid.UUID(bytes=bytes(root))}"]
    assert top["ContainerBlueprint:container_kind"] == [3], "ContainerKind.Vertical"
    upper, lower = (containers[path] for path in top["ContainerBlueprint:contents"])
    assert upper["ContainerBlueprint:container_kind"] == [2], "ContainerKind.Horizontal: 3D view and plots"
    assert lower["ContainerBlueprint:container_kind"] == [1], "ContainerKind.Tabs: summary and events"
    assert top["ContainerBlueprint:row_shares"][1] / sum(top["ContainerBlueprint:row_shares"]) >= 0.25
    shares = [parts["ContainerBlueprint:row_shares"] for parts in containers.values()
              if len(parts.get("ContainerBlueprint:row_shares") or []) == 3]
    assert shares and shares[0][2] >= 0.9 * len(scenario.uavs)


def test_labels_on_the_ground_are_shown_once_at_the_base(orchards):
    """A UAV's own label is hidden while it takes off, lands or has landed, and shown in the air; the base's
    label names the UAVs on the ground once each: all of them taking off at first and landed at the end."""
    scenario, _, _, sim, rec = orchards
    ids = [u.id for u in scenario.uavs]
    for uid in ids:
        labels = [row[0] for row in rec.column(f"world/uavs/{uid}", "Points3D:labels")]
        shown = [row[0] for row in rec.column(f"world/uavs/{uid}", "Points3D:show_labels")]
        assert len(labels) == len(shown) > 2
        states = [label.removeprefix(f"{uid}: ") for label in labels]
        assert shown == [not on_ground(state) for state in states]
        assert states[0] == "takeoff" and states[-1] == "landed" and any(shown)
    texts = [row[0] for row in rec.column("world/base", "Points3D:labels")]
    times = rec.times("world/base")
    assert len(texts) == len(times) > 2
    assert texts[0] == f"base · takeoff: {', '.join(ids)}"
    assert texts[-1] == f"base · landed: {', '.join(ids)}"
    assert times[-1] == pytest.approx(max(f.landed_s for f in sim.flights), abs=1e-3)
    assert "base" in texts, "while every UAV is in the air the base is just the base"
    for text in texts:
        named = [name for part in text.split(" · ")[1:] for name in part.split(": ", 1)[1].split(", ")]
        assert len(named) == len(set(named)), text
    assert ground_labels(sim.flights)[1] == texts


def test_the_bases_label_at_every_sample_names_the_uavs_then_on_the_ground():
    """On a survey flown in sorties (UAVs landing to swap batteries mid-survey), the base's label in force at every
    sample time of every track is the one built from each UAV's own state at that moment (its label, or
    ``landed`` after its last landing), and no label repeats the one before it."""
    from mission.pipeline import plan_mission
    from viz.timeline import state_label

    scenario = load_scenario(SCENARIOS / "wetland-sorties.yaml")
    flights = plan_mission(scenario).simulation.flights
    times, texts = ground_labels(flights)
    assert all(a != b for a, b in zip(texts, texts[1:])) and np.all(np.diff(times) > 0)

    def text_at(now: float) -> str:
        grounded: dict[str, list[str]] = {}
        for flight in flights:
            t = np.asarray(flight.track.t, dtype=float)
            i = int(np.searchsorted(t, now, side="right")) - 1
            if np.isfinite(flight.landed_s) and now >= max(flight.landed_s, t[-1]):
                label = "landed"
            elif i >= 0:
                label = state_label(str(flight.track.state[i]), str(flight.track.region[i]))
            else:
                continue
            if on_ground(label):
                grounded.setdefault(label, []).append(flight.uav)
        return " · ".join(["base", *(f"{state}: {', '.join(uavs)}" for state, uavs in grounded.items())])

    samples = np.unique(np.concatenate([np.asarray(f.track.t, dtype=float) for f in flights]))
    in_force = np.searchsorted(times, samples, side="right") - 1
    assert in_force.min() == 0
    assert any("battery swap" in text or "on the ground" in text for text in texts), texts
    assert [texts[k] for k in in_force] == [text_at(now) for now in samples]


def test_every_plotted_series_contrasts_with_both_themes(orchards):
    """Every speed and coverage series colour (the fleet's included) has a WCAG contrast ratio of at least
    MIN_CONTRAST against the viewer's light and dark plot backgrounds."""
    *_, rec = orchards
    for entity, count in (("plots/speed", 3), ("plots/coverage", 4)):
        (colors,) = rec.column(entity, "SeriesLines:colors")
        assert len(colors) == count
        for packed in colors:
            rgb = [(packed >> shift) & 0xFF for shift in (24, 16, 8)]
            for theme, background in THEME_BACKGROUNDS.items():
                assert contrast_ratio(rgb, background) >= MIN_CONTRAST, (entity, rgb, theme)


def test_the_makespan_is_an_ordinary_event(orchards):
    """The makespan line of the events log is logged at INFO, like the flights' milestones."""
    *_, rec = orchards
    levels = dict(zip([row[0] for row in rec.column("events", "TextLog:text")],
                      [row[0] for row in rec.column("events", "TextLog:level")]))
    assert levels["makespan: the last region is scanned"] == "INFO"


def test_plan_recordings_verify_with_the_installed_rerun(orchards, planned_example1):
    """``rerun rrd verify`` accepts what ``plan`` writes (the orchards' recording and example 1's from the
    command line): no component outside the installed Rerun's schema (0.47 refused the time panel's hand-made
    play state)."""
    assert_verifies(orchards[-1].path)
    assert_verifies(planned_example1 / "recording.rrd")


def test_no_fly_zones_are_recorded_as_volumes_from_floor_to_ceiling(tmp_path):
    """The airspace scenario's recording holds each zone's volume, outline and label under ``world/airspace``
    (it verifies); the hangar's volume reaches its 35 m ceiling, the school's the airspace's 120 m
    ``max_altitude``, and each volume's top and bottom cover its zone's area."""
    from mission.cli.main import main
    from viz.scene import zone_volume

    out = tmp_path / "out"
    assert main(["plan", str(SCENARIOS / "airspace.yaml"), "--out", str(out), "--no-pictures"]) == 0
    path = out / "recording.rrd"
    assert_verifies(path)
    recording = Recording(path)
    for zone in ("school", "pylon", "hangar"):
        for part in ("volume", "outline", "label"):
            assert f"world/airspace/{zone}/{part}" in recording.batches, (zone, part)
    scenario = load_scenario(SCENARIOS / "airspace.yaml")
    for zone, top in (("hangar", 35.0), ("school", 120.0)):
        z = next(z for z in scenario.airspace.zones if z.id == zone)
        vertices, triangles = zone_volume(z.polygon, 0.0, top)
        assert vertices[:, 2].max() == top and vertices[:, 2].min() == 0.0
        corners = vertices[triangles]
        flat = corners[np.all(corners[:, :, 2] == top, axis=1)]
        u, v = flat[:, 1] - flat[:, 0], flat[:, 2] - flat[:, 0]
        assert (0.5 * np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0])).sum() == pytest.approx(z.polygon.area)
