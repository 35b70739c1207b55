"""The wind in the pictures and the recording: the overview's corner arrow (the way the air moves, labelled
``8 m/s from 270°``) and the recording's static ``Arrows3D`` at the base; without a wind neither is there and
nothing else changes."""

from __future__ import annotations

import dataclasses
from collections import defaultdict

import numpy as np
import pytest
from conftest import SCENARIOS
from matplotlib.path import Path as MplPath
from rerun.chunk import RrdReader
from rrd import assert_verifies

from mission.cli.main import main
from mission.formats.plan_file import PlanFile
from mission.inputs.scenario_file import load_scenario
from mission.model.wind import Wind
from mission.stages.missions import build_missions
from planner import solve
from sim.run import simulate_missions
from viz.pictures import overview_figure
from viz.recording import write_recording
from viz.wind import METRES_PER_MS, WIND_ENTITY, arrow_direction, flown_layers, layer_label

SCENARIO = """
name: breezy
base: [0.0, 0.0]
{wind}
uavs:
  - {{id: Q, max_speed: 12.0, altitude: 40.0, scan_width: 20.0}}
  - {{id: H, max_speed: 12.0, altitude: 80.0, scan_width: 30.0}}
regions:
  - {{id: F, polygon: [[50, 0], [150, 0], [150, 60], [50, 60]], scan_speed: {{Q: 6.0, H: 6.0}}}}
  - {{id: G, polygon: [[-150, 50], [-60, 50], [-60, 120], [-150, 120]], scan_speed: {{Q: 6.0, H: 6.0}}}}
"""


def planned(tmp_path, wind: str = ""):
    path = tmp_path / "breezy.yaml"
    path.write_text(SCENARIO.format(wind=wind), encoding="utf-8")
    scenario = load_scenario(path)
    plan = solve(scenario.problem(), "appa", seed=0)
    missions = build_missions(scenario, plan)
    return scenario, PlanFile.of_plan(scenario, plan), missions, simulate_missions(scenario, missions)


def entities(path) -> dict[str, set[str]]:
    """Every entity of a recording with its components."""
    found = defaultdict(set)
    for chunk in RrdReader(path).stream():
        found[chunk.entity_path.lstrip("/")] |= set(chunk.to_record_batch().schema.names)
    return found


def wind_artists(fig, gid: str) -> list:
    return fig.findobj(lambda artist: artist.get_gid() == gid)


def test_the_overview_draws_the_wind_arrow_the_way_the_air_moves(tmp_path):
    """With ``wind: {speed: 8, from: 270}`` the overview has its wind box in a corner: an arrow pointing east
    (the air moves east, away from where it blows from) labelled ``8 m/s from 270°``."""
    scenario, plan, missions, sim = planned(tmp_path, "wind: {speed: 8, from: 270}")
    fig = overview_figure(scenario, plan, missions, sim)
    fig.canvas.draw()
    assert len(wind_artists(fig, "wind")) == 1
    labels = [t.get_text() for t in fig.findobj(lambda a: hasattr(a, "get_text") and a.get_gid() == "wind-label")]
    assert labels == ["8 m/s from 270°"]
    (arrow,) = wind_artists(fig, "wind-arrow")
    path = arrow.get_path()
    xy = path.vertices[path.codes != MplPath.CLOSEPOLY] if path.codes is not None else path.vertices
    # the shaft runs east-west and the head (most of the path's points) is at its east end
    assert np.ptp(xy[:, 0]) > 4 * np.ptp(xy[:, 1])
    assert np.median(xy[:, 0]) > (xy[:, 0].min() + xy[:, 0].max()) / 2
    assert arrow_direction(scenario.wind.layers[0]) == pytest.approx((1.0, 0.0))


def test_the_overview_without_wind_draws_no_wind(tmp_path):
    """Without a wind the overview has no wind box, arrow or label; the same plan drawn in a wind has exactly the
    artists of the calm one and those of its wind box."""
    scenario, plan, missions, sim = planned(tmp_path, "wind: {speed: 8, from: 270}")
    fig = overview_figure(dataclasses.replace(scenario, wind=None), plan, missions, sim)
    assert not wind_artists(fig, "wind") and not wind_artists(fig, "wind-arrow")
    windy = overview_figure(scenario, plan, missions, sim)
    (box,) = wind_artists(windy, "wind")
    assert len(windy.findobj()) == len(fig.findobj()) + len(box.findobj())


def test_a_layered_wind_draws_the_layers_the_fleet_flies_in(tmp_path):
    """With a layer up to 60 m and another above, both UAVs (40 m and 80 m) fly in one each: two arrows, each
    label naming its band."""
    scenario, plan, missions, sim = planned(
        tmp_path, "wind: {speed: 8, from: 270, layers: [{up_to: 60, speed: 4, from: 180}]}")
    assert [(layer.speed, z) for layer, z in flown_layers(scenario.wind, scenario.uavs)] == [(4.0, 40.0), (8.0, 80.0)]
    fig = overview_figure(scenario, plan, missions, sim)
    labels = [t.get_text() for t in fig.findobj(lambda a: hasattr(a, "get_text") and a.get_gid() == "wind-label")]
    assert labels == ["4 m/s from 180° (up to 60 m)", "8 m/s from 270° (above 60 m)"]
    assert len(wind_artists(fig, "wind-arrow")) == 2
    assert arrow_direction(scenario.wind.layers[0]) == pytest.approx((0.0, 1.0))  # from the south: north


def test_the_recording_has_the_wind_arrow_at_the_base_and_no_new_entity_without(tmp_path):
    """The recording of a plan in ``wind: {speed: 8, from: 270}`` logs one static arrow at the base, at the UAVs'
    altitude, pointing east and :data:`METRES_PER_MS` m long per m/s, labelled; without the wind the recording has
    exactly the entities it has with it, but for the wind's."""
    scenario, plan, missions, sim = planned(tmp_path, "wind: {speed: 8, from: 270}")
    windy = entities(write_recording(tmp_path / "windy.rrd", scenario, plan, missions, sim))
    calm = entities(write_recording(tmp_path / "calm.rrd", dataclasses.replace(scenario, wind=None), plan, missions,
                                    sim))
    assert set(windy) - set(calm) == {WIND_ENTITY}
    assert all(windy[name] == calm[name] for name in calm)
    rows = {}
    for chunk in RrdReader(tmp_path / "windy.rrd").stream():
        if chunk.entity_path.lstrip("/") == WIND_ENTITY:
            batch = chunk.to_record_batch()
            rows = {name: batch.column(name).to_pylist()[0] for name in batch.schema.names if ":" in name}
    assert "rerun.controls.RowId" not in rows and "sim_time" not in rows  # static
    assert rows["Arrows3D:origins"] == [pytest.approx([0.0, 0.0, 40.0])]
    assert rows["Arrows3D:vectors"] == [pytest.approx([8 * METRES_PER_MS, 0.0, 0.0], abs=1e-9)]
    assert rows["Arrows3D:labels"] == ["wind 8 m/s from 270°"]
    assert layer_label(scenario.wind.layers[0], scenario.wind) == "8 m/s from 270°"


def test_calm_air_given_as_a_wind_draws_no_arrow_in_the_recording(tmp_path):
    """A wind of 0 m/s (``simulate --wind 0,0`` over a windy plan) logs no arrow: there is no way the air moves."""
    scenario, plan, missions, sim = planned(tmp_path)
    path = write_recording(tmp_path / "still.rrd", dataclasses.replace(scenario, wind=Wind.steady(0, 0)), plan,
                           missions, sim)
    assert WIND_ENTITY not in entities(path)


def test_a_windy_fleets_recordings_verify_as_planned_and_as_simulate_rewrites_them(tmp_path):
    """``rerun rrd verify`` accepts the recording of ``scenarios/windy-fleet.yaml`` (a fixed wing, a VTOL and two
    quadcopters in a layered wind: its arrows at the base) as ``plan`` writes it, and as ``simulate DIR --wind 0,0``
    rewrites it in calm air (no arrow)."""
    out = tmp_path / "out"
    assert main(["plan", str(SCENARIOS / "windy-fleet.yaml"), "--planner", "appa", "--no-pictures",
                 "--out", str(out)]) == 0
    assert_verifies(out / "recording.rrd")
    assert WIND_ENTITY in entities(out / "recording.rrd")
    assert main(["simulate", str(out), "--no-pictures", "--wind", "0,0"]) == 0
    assert_verifies(out / "recording.rrd")
    assert WIND_ENTITY not in entities(out / "recording.rrd")


def test_the_wind_box_goes_where_it_covers_no_field():
    """On a map whose upper left holds a field, the wind's box goes to the next place in order (lower right);
    with the lower right taken too, the first free one (center left: the centre ones clip the fields); on an empty
    map it stays upper left."""
    from matplotlib.figure import Figure
    from shapely.geometry import box

    from viz.wind import wind_place

    ax = Figure().add_subplot()
    ax.set_xlim(0, 1000)
    ax.set_ylim(0, 1000)
    assert wind_place(ax, 1) == "upper left"
    assert wind_place(ax, 1, [box(0, 700, 400, 1000)]) == "lower right"
    assert wind_place(ax, 2, [box(0, 700, 400, 1000), box(600, 0, 1000, 300)]) == "center left"
