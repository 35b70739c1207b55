"""The pictures of a plan: overview (map) and timeline (Gantt), their artists, files and determinism."""

from __future__ import annotations

import hashlib
import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from conftest import FARM
from matplotlib.collections import LineCollection
from matplotlib.patches import FancyArrowPatch, PathPatch
from PIL import Image

from mission.cli.main import main
from mission.inputs.scenario_file import load_scenario
from mission.pipeline import plan_mission
from viz import pictures
from viz.pictures import (
    PICTURE_NAMES,
    overview_figure,
    predicted_phases,
    simulated_phases,
    timeline_figure,
    write_pictures,
)

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"


def _planned(path: Path):
    """The scenario at ``path`` and its APPA plan on the paper's costs."""
    scenario = load_scenario(path)
    return scenario, plan_mission(scenario, planner="appa", costs="paper")


@pytest.fixture(scope="module")
def orchards():
    return _planned(SCENARIOS / "orchards.yaml")


@pytest.fixture(scope="module")
def farm():
    return _planned(FARM)


def legend_texts(fig) -> list[str]:
    (legend,) = fig.legends
    return [t.get_text() for t in legend.get_texts()]


def test_overview_legend_lists_every_uav_with_its_finish_times(orchards):
    """The overview's legend has one entry per UAV naming its field count and its model and simulated finish
    (minutes, as in plan.json and the simulation)."""
    scenario, result = orchards
    texts = legend_texts(overview_figure(scenario, result.document, result.missions, result.simulation))
    flights = {f.uav: f for f in result.simulation.flights}
    for entry in result.document["uavs"]:
        (text,) = [t for t in texts if t.startswith(f"{entry['id']}:")]
        assert f"finish {entry['finish_s'] / 60:.1f} min (model)" in text
        assert f"{flights[entry['id']].finish_s / 60:.1f} min (sim)" in text
        assert f"{len(entry['order'])} fields" in text
    assert {"sweeps", "transit, return", "base"} <= set(texts)


def test_overview_draws_fields_sweeps_routes_scale_and_north(orchards):
    """Each field is an outline in its UAV's colour, every UAV's sweeps are a line collection, transits carry
    arrows, and the scale bar and north arrow are there."""
    scenario, result = orchards
    fig = overview_figure(scenario, result.document, result.missions, result.simulation)
    (ax,) = fig.axes
    outlines = [p for p in ax.patches if isinstance(p, PathPatch) and p.get_facecolor()[3] == 0]
    assert len(outlines) == len(scenario.regions)
    assert len([c for c in ax.collections if isinstance(c, LineCollection)]) == sum(
        1 for m in result.missions if m.items)
    assert len([p for p in ax.patches if isinstance(p, FancyArrowPatch)]) >= len(scenario.regions)
    texts = [t.get_text() for t in ax.texts]
    assert "N" in texts and "base" in texts and all(r.id in texts for r in scenario.regions)
    scale = [a for a in ax.artists if type(a).__name__ == "AnchoredSizeBar"]
    assert len(scale) == 1 and scale[0].txt_label.get_text().endswith(" m")


def test_timeline_has_a_model_and_a_simulated_row_per_uav_and_both_makespans(orchards):
    """The Gantt chart labels two rows per UAV, marks the model and simulated makespans, and every field's
    scan appears once in each row, at the simulated times on the simulated row."""
    scenario, result = orchards
    predicted = predicted_phases(result.problem, result.plan.routes)
    fig = timeline_figure(scenario, result.document, result.simulation, predicted)
    (ax,) = fig.axes
    labels = [t.get_text() for t in ax.get_yticklabels()]
    assert labels == [f"{u.id} {row}" for u in scenario.uavs for row in ("model", "simulated")]
    texts = [t.get_text() for t in ax.texts]
    assert f"makespan (model, last sweep) {result.document['makespan_s'] / 60:.1f} min" in texts
    assert f"makespan (simulated, last sweep) {result.simulation.makespan_s / 60:.1f} min" in texts
    for region in scenario.regions:
        assert texts.count(region.id) == 2
    for flight in result.simulation.flights:
        scans = [p for p in simulated_phases(flight) if p.kind == "scan"]
        assert [(p.region, p.start_s, p.end_s) for p in scans] == [(v.region, v.enter_s, v.leave_s)
                                                                  for v in flight.regions]


def test_predicted_phases_add_up_to_the_planners_finish_times(orchards):
    """The model row's transits and scans of each UAV end at the plan's finish time (Eq. 7)."""
    _, result = orchards
    predicted = predicted_phases(result.problem, result.plan.routes)
    for entry, finish in zip(result.document["uavs"], result.plan.finish_times):
        phases = predicted[entry["id"]]
        last_scan = [p for p in phases if p.kind == "scan"][-1]
        assert last_scan.end_s == pytest.approx(finish)
        assert all(a.end_s == pytest.approx(b.start_s) for a, b in zip(phases, phases[1:]))


def test_pictures_drawn_in_two_processes_are_those_drawn_in_turn(farm, tmp_path, monkeypatch):
    """``plan``'s picture mapper draws the overview and the timeline in forked workers (no picture is drawn in this
    process where there are two cores), and the files are byte for byte those drawn one after the other."""
    from mission.plan_folder import picture_mapper
    from mission.stages.workers import cores

    scenario, result = farm
    args = (scenario, result.document, result.missions, result.simulation,
            predicted_phases(result.problem, result.plan.routes))
    (tmp_path / "turn").mkdir()
    (tmp_path / "forked").mkdir()
    in_turn = write_pictures(tmp_path / "turn", *args)
    drawn, overview = [], pictures.overview_figure

    def counting(*a, **kw):
        drawn.append(1)
        return overview(*a, **kw)

    monkeypatch.setattr(pictures, "overview_figure", counting)
    forked = write_pictures(tmp_path / "forked", *args, mapper=picture_mapper)
    assert [p.name for p in forked] == [p.name for p in in_turn] == list(PICTURE_NAMES)
    assert all(a.read_bytes() == b.read_bytes() for a, b in zip(in_turn, forked))
    assert (drawn == []) == (cores() >= 2)


def test_pictures_decode_at_their_size_and_repeat_byte_for_byte(farm, tmp_path):
    """The PNGs decode at figure size x pictures.DPI (the timeline grows with the fleet), the SVG is an SVG without a
    date, and writing again gives the same bytes."""
    scenario, result = farm
    args = (scenario, result.document, result.missions, result.simulation,
            predicted_phases(result.problem, result.plan.routes))
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    first, second = write_pictures(tmp_path / "a", *args), write_pictures(tmp_path / "b", *args)
    assert [p.name for p in first] == list(PICTURE_NAMES)
    with Image.open(first[0]) as png:
        width, height = pictures.OVERVIEW_SIZE_IN
        assert png.format == "PNG" and png.size == (round(width * pictures.DPI), round(height * pictures.DPI))
    with Image.open(first[2]) as png:
        height = pictures.TIMELINE_BASE_IN + pictures.TIMELINE_PER_UAV_IN * len(scenario.uavs)
        assert pictures.timeline_height_in(len(scenario.uavs)) == height
        assert pictures.timeline_height_in(200) == pytest.approx(pictures.TIMELINE_MAX_IN), "a large fleet fits"
        assert png.size == (round(pictures.TIMELINE_WIDTH_IN * pictures.DPI), round(height * pictures.DPI))
        assert np.asarray(png.convert("L")).std() > 10, "not a blank picture"
    svg = first[1].read_text()
    assert svg.lstrip().startswith("<?xml") and "<svg" in svg and "<dc:date>" not in svg
    digest = [hashlib.sha256(p.read_bytes()).hexdigest() for p in (*first, *second)]
    assert digest[:3] == digest[3:]


def test_plan_writes_the_pictures_next_to_plan_json_through_the_manifest(planned_example1, planned_example1_bare,
                                                                        tmp_path, capsys):
    """``plan`` writes overview.png/.svg and timeline.png beside plan.json and lists them in the manifest;
    ``--no-pictures`` writes none and a re-plan with it removes the ones the tool wrote before, keeping a
    user's file of the same kind."""
    assert all((planned_example1 / name).is_file() for name in PICTURE_NAMES)
    manifest = json.loads((planned_example1 / ".uav-mission-manifest.json").read_text())["files"]
    assert set(PICTURE_NAMES) <= set(manifest)
    bare = planned_example1_bare
    assert (bare / "plan.json").is_file() and not any((bare / name).exists() for name in PICTURE_NAMES)
    out = tmp_path / "out"
    shutil.copytree(planned_example1, out)
    (out / "photo.png").write_bytes(b"mine")
    assert main(["plan", str(SCENARIOS / "example1.yaml"), "--out", str(out), "--no-pictures",
                 "--no-recording"]) == 0
    assert not any((out / name).exists() for name in PICTURE_NAMES)
    assert (out / "photo.png").read_bytes() == b"mine"


def test_simulate_redraws_the_pictures_unless_told_not_to(planned_example1, tmp_path, capsys):
    """``simulate DIR`` rewrites the pictures with the new flight; ``--no-pictures`` leaves them as they were."""
    out = tmp_path / "out"
    shutil.copytree(planned_example1, out)
    old = {name: (out / name).read_bytes() for name in PICTURE_NAMES}
    before = {name: (out / name).stat().st_mtime_ns for name in PICTURE_NAMES}
    assert main(["simulate", str(out), "--no-pictures"]) == 0
    assert all((out / name).read_bytes() == old[name] for name in PICTURE_NAMES)
    assert all((out / name).stat().st_mtime_ns == before[name] for name in PICTURE_NAMES)
    assert main(["simulate", str(out)]) == 0
    assert any((out / name).stat().st_mtime_ns != before[name] for name in PICTURE_NAMES)
    with Image.open(out / "timeline.png") as png:
        assert png.format == "PNG"
    assert "timeline.png" in capsys.readouterr().out


def test_the_timeline_shows_battery_swaps_and_planned_sorties():
    """A flight in sorties: the simulated phases show each battery swap between the landing and the next
    take-off, cut out of the transit or out of a field split between sorties; the model row of a UAV in sorties
    is its plan.json sorties (labelled with their parts) with the swaps between them."""
    from types import SimpleNamespace

    from mission.formats.plan_file import UAVPlan
    from viz.pictures import simulated_phases, sortie_phases

    visits = [SimpleNamespace(region="A", enter_s=100.0, leave_s=400.0),
              SimpleNamespace(region="B", enter_s=900.0, leave_s=2000.0)]
    sorties = [SimpleNamespace(takeoff_s=0.0, landed_s=500.0), SimpleNamespace(takeoff_s=620.0, landed_s=1300.0),
               SimpleNamespace(takeoff_s=1420.0, landed_s=2100.0)]
    flight = SimpleNamespace(regions=visits, takeoff_s=20.0, landed_s=2100.0, sorties=sorties)
    phases = simulated_phases(flight)
    swaps = [(p.start_s, p.end_s) for p in phases if p.kind == "swap"]
    assert swaps == [(500.0, 620.0), (1300.0, 1420.0)]
    assert [(p.kind, p.region) for p in phases if p.kind == "scan"] == [("scan", "A"), ("scan", "B"), ("scan", "B")]
    assert all(a.end_s == b.start_s for a, b in zip(phases, phases[1:])), "no gap, no overlap"
    entry = UAVPlan.from_document({"id": "Q", "order": ["A", "B"],
                                   "sorties": [{"regions": ["A", "B#1"], "takeoff_s": 0.0, "landed_s": 1300.0},
                                               {"regions": ["B#2"], "takeoff_s": 1420.0, "landed_s": 2100.0}]})
    model = sortie_phases(entry)
    assert [(p.kind, p.start_s, p.end_s, p.region) for p in model] == [
        ("sortie", 0.0, 1300.0, "1: A, B#1"), ("swap", 1300.0, 1420.0, ""), ("sortie", 1420.0, 2100.0, "2: B#2")]


def test_the_simulated_makespan_is_counted_as_the_plan_counts_it():
    """With the landed objective the pictures' simulated makespan and finishes are the landings (what the plan
    promises), with scanned the last sweeps."""
    from types import SimpleNamespace

    from sim.run import SimResult
    from viz.pictures import simulated_finish

    flights = (SimpleNamespace(regions=[1], finish_s=100.0, landed_s=180.0),
               SimpleNamespace(regions=[1], finish_s=150.0, landed_s=170.0),
               SimpleNamespace(regions=[], finish_s=0.0, landed_s=0.0))
    result = SimResult(flights=flights, coverage={}, makespan_s=150.0)
    assert result.makespan_for("landed") == 180.0
    assert result.makespan_for("scanned") == 150.0
    assert [simulated_finish(f, "landed") for f in flights[:2]] == [180.0, 170.0]
    assert [simulated_finish(f, "scanned") for f in flights[:2]] == [100.0, 150.0]


def test_a_modelled_sortie_is_not_painted_as_a_scan():
    """In the timeline a whole modelled sortie (take-off to landing: transits, scans and the landing, which
    plan.json does not split) is a pale tint of the UAV's colour, a scan the colour itself: the sorties timeline
    once painted the transits and the landing of every sortie as scanning."""
    from viz.pictures import PHASE_NAMES, Phase, phase_face

    colour = "#1f77b4"
    sortie = phase_face(Phase("sortie", 0.0, 600.0, "1: F"), colour, model=True)
    scan = phase_face(Phase("scan", 0.0, 300.0, "F"), colour, model=True)
    flown = phase_face(Phase("scan", 0.0, 300.0, "F"), colour, model=False)
    assert sortie[:3] == scan[:3] == flown[:3]
    assert sortie[3] < 0.5 * scan[3] and scan[3] < flown[3] == 1.0
    assert "take-off to landing" in PHASE_NAMES["sortie"]


def test_the_timeline_of_a_plan_in_a_wind_names_the_wind_and_calm_air_names_none(orchards):
    """In a wind the timeline's title says the wind the fleet flies in (speed and where it blows from, as the
    overview's arrow does); a plan for calm air says nothing of wind."""
    import dataclasses

    from mission.model.wind import Wind

    scenario, result = orchards
    calm = timeline_figure(scenario, result.document, result.simulation)
    assert "wind" not in calm._suptitle.get_text()
    windy = dataclasses.replace(scenario, wind=Wind.steady(8.0, 250.0))
    title = timeline_figure(windy, result.document, result.simulation)._suptitle.get_text()
    assert title.endswith("; wind 8 m/s from 250°)")


def test_the_pictures_simulated_makespan_counts_a_uav_held_back_for_separation(orchards):
    """The UAV that finishes last held back 60 s for separation (``start_delay_s`` in plan.json): the overview's
    title and the timeline's simulated makespan give plan.json's ``sim.makespan_s``, which counts the delay on the
    fleet's clock (they gave the undelayed flights' makespan)."""
    import copy

    from mission.formats.plan_file import as_plan_file

    scenario, result = orchards
    last = max(result.simulation.flights, key=lambda f: f.finish_s).uav
    document = copy.deepcopy(result.document)
    next(u for u in document["uavs"] if u["id"] == last)["start_delay_s"] = 60.0
    delayed = as_plan_file(document).with_sim(result.simulation).sim.makespan_s
    assert delayed == pytest.approx(result.simulation.makespan_s + 60.0, abs=0.01)
    title = overview_figure(scenario, document, result.missions, result.simulation)._suptitle.get_text()
    assert f"{delayed / 60:.1f} min (simulated)" in title, title
    (ax,) = timeline_figure(scenario, document, result.simulation).axes
    assert f"makespan (simulated, last sweep) {delayed / 60:.1f} min" in [t.get_text() for t in ax.texts]


def test_a_sorties_plans_pictures_say_their_makespan_runs_to_the_last_landing(tmp_path):
    """A plan in sorties (objective ``landed``): the overview's title says its makespan runs to the last landing
    and gives plan.json's model and simulated figures; the timeline labels both makespans ``last landing``."""
    import yaml
    from conftest import ROOT

    from mission.inputs.scenario_file import load_scenario
    from mission.pipeline import plan_mission

    document = yaml.safe_load((ROOT / "tests" / "data" / "sorties" / "two-uavs.yaml").read_text())
    document["uavs"][0].update(endurance=700, reserve=100, swap_time=60)
    path = tmp_path / "two-uavs.yaml"
    path.write_text(yaml.safe_dump(document, sort_keys=False))
    scenario = load_scenario(path)
    result = plan_mission(scenario, planner="appa")
    model, simulated = result.document["makespan_s"], result.document["sim"]["makespan_s"]
    title = overview_figure(scenario, result.document, result.missions, result.simulation)._suptitle.get_text()
    assert f"makespan to the last landing {model / 60:.1f} min (model), {simulated / 60:.1f} min (simulated)" in title
    (ax,) = timeline_figure(scenario, result.document, result.simulation).axes
    texts = [t.get_text() for t in ax.texts]
    assert f"makespan (model, last landing) {model / 60:.1f} min" in texts
    assert f"makespan (simulated, last landing) {simulated / 60:.1f} min" in texts, texts
