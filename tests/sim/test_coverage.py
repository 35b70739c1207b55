"""Coverage check: footprints along the simulated tracks against region polygons."""

from __future__ import annotations

import numpy as np
import pytest
from shapely.geometry import Polygon, box

from mission.inputs.scenario_file import parse_scenario
from mission.stages.missions import build_missions
from planner import solve
from sim import COVERAGE_MIN
from sim.airframe import Airframe
from sim.coverage import coverage_of, footprints
from sim.flight import fly
from sim.items import Command, MissionItem
from sim.run import simulate_missions

L_SHAPE = [[0, 0], [100, 0], [100, 40], [40, 40], [40, 100], [0, 100]]


def lawnmower(rows, z: float = 30.0, scan: float = 5.0, transit: float = 10.0, region: str = "R"):
    """Items flying the sweep lines ``rows`` = [(y, x_from, x_to), ...] in order, like the mission layer does."""
    def at(x, y, kind):
        return MissionItem(Command.NAV_WAYPOINT, x, y, z, kind=kind, region=region)

    def speed(v):
        return MissionItem(Command.DO_CHANGE_SPEED, params=(1.0, v, -1.0, 0.0), region=region)

    items = [MissionItem(Command.NAV_TAKEOFF, 0.0, 0.0, z, kind="takeoff"), speed(transit)]
    y, x0, x1 = rows[0]
    items += [at(x0, y, "transit"), speed(scan)]
    for k, (y, x0, x1) in enumerate(rows):
        if k:
            items.append(at(x0, y, "turn"))
        items.append(at(x1, y, "sweep"))
    items += [speed(transit), MissionItem(Command.NAV_RETURN_TO_LAUNCH, kind="return")]
    return items


def serpentine(ys, x0, x1):
    return [(y, x0, x1) if k % 2 == 0 else (y, x1, x0) for k, y in enumerate(ys)]


def test_footprint_of_one_line_is_length_times_width():
    """A single straight sweep seen by a W-wide camera covers L x W (flat ends), here 100 m x 12 m."""
    flight = fly(lawnmower([(50.0, 0.0, 100.0)]), Airframe(corner_blend=0.0), max_speed=10.0)
    swaths = footprints(flight.track, 12.0)
    assert len(swaths) == 1 and swaths[0].area == pytest.approx(1200.0, rel=1e-6)


def test_rectangle_fully_covered():
    """A 100 m x 60 m field swept by 6 lines 10 m apart with a 10 m swath is covered (>= 99 %)."""
    flight = fly(lawnmower(serpentine(np.arange(5.0, 60.0, 10.0), 0.0, 100.0)), Airframe(), max_speed=10.0)
    assert coverage_of([(flight.track, 10.0)], {"R": box(0, 0, 100, 60)})["R"] >= COVERAGE_MIN


def test_l_shape_fully_covered():
    """An L-shaped field swept row by row (long rows in the foot, short rows in the stem) is covered."""
    rows = serpentine(np.arange(5.0, 40.0, 10.0), 0.0, 100.0) + serpentine(np.arange(45.0, 100.0, 10.0), 40.0, 0.0)
    flight = fly(lawnmower(rows), Airframe(), max_speed=10.0)
    assert coverage_of([(flight.track, 10.0)], {"R": Polygon(L_SHAPE)})["R"] >= COVERAGE_MIN


def test_track_doubling_back_keeps_its_far_end():
    """A track that runs 0 -> 20 m along a line and doubles back to 15 m sees the ground out to 20 m: the
    sample at the turning point lies on the line through its neighbours but not between them, so it is kept
    (it used to be dropped as 'straight', and the footprint ended at 15 m)."""
    from sim.flight import Track

    x = np.array([0.0, 10.0, 20.0, 15.0])
    track = Track(t=np.arange(4.0), x=x, y=np.zeros(4), z=np.full(4, 30.0), speed=np.ones(4),
                  state=np.full(4, "scanning"), region=np.full(4, "R"))
    (swath,) = footprints(track, 4.0)
    assert box(0.0, -2.0, 20.0, 2.0).difference(swath).area == pytest.approx(0.0, abs=1e-6)


def test_too_wide_spacing_is_under_coverage():
    """Lines 20 m apart with a 10 m swath leave strips unseen: coverage about half, reported below 99 %."""
    flight = fly(lawnmower(serpentine(np.arange(5.0, 60.0, 20.0), 0.0, 100.0)), Airframe(), max_speed=10.0)
    value = coverage_of([(flight.track, 10.0)], {"R": box(0, 0, 100, 60)})["R"]
    assert 0.4 < value < 0.7


def test_region_nobody_scans_has_zero_coverage():
    """A region no track scans is 0 % covered, even if a UAV flies over it in transit."""
    flight = fly(lawnmower([(50.0, 0.0, 100.0)]), Airframe(), max_speed=10.0)
    assert coverage_of([(flight.track, 10.0)], {"far": box(500, 500, 600, 600), "under-transit": box(-5, 0, 5, 40)}) \
        == {"far": 0.0, "under-transit": 0.0}


def scenario(polygon, width: float = 12.0):
    return parse_scenario({"name": "cov", "base": [-30.0, -30.0],
                           "uavs": [{"id": "Q", "max_speed": 10.0, "altitude": 40.0, "scan_width": width}],
                           "regions": [{"id": "L", "polygon": polygon, "scan_speed": {"Q": 5.0}},
                                       {"id": "B", "polygon": [[150, 0], [230, 0], [230, 50], [150, 50]],
                                        "scan_speed": {"Q": 6.0}}]})


def test_mission_layer_sweeps_simulate_to_full_coverage():
    """The mission layer's sweeps of an L-shape and a rectangle, flown by the simulator, cover both regions,
    and every event is ordered: take-off, then each region entered before it is left, then landing."""
    sc = scenario(L_SHAPE)
    missions = build_missions(sc, solve(sc.problem(), "appa", seed=0))
    result = simulate_missions(sc, missions)
    assert result.under_covered == () and min(result.coverage.values()) >= COVERAGE_MIN
    flight = result.flights[0]
    times = [flight.takeoff_s] + [t for v in flight.regions for t in (v.enter_s, v.leave_s)] + [flight.landed_s]
    assert times == sorted(times) and flight.finish_s == flight.regions[-1].leave_s
    assert result.makespan_s == flight.finish_s


def test_simulation_is_deterministic():
    """Simulating the same missions twice gives the same result."""
    sc = scenario(L_SHAPE)
    missions = build_missions(sc, solve(sc.problem(), "appa", seed=0))
    a, b = simulate_missions(sc, missions), simulate_missions(sc, missions)
    assert a.coverage == b.coverage and a.makespan_s == b.makespan_s
    assert np.array_equal(a.flights[0].track.x, b.flights[0].track.x)


def test_flights_without_coverage_are_the_flights_with_it():
    """``coverage=False`` (how the same missions are timed again in calm air) flies the very same flights and
    checks no coverage: the times a wind report compares are those a full simulation gives."""
    sc = scenario(L_SHAPE)
    missions = build_missions(sc, solve(sc.problem(), "appa", seed=0))
    full, flights_only = simulate_missions(sc, missions), simulate_missions(sc, missions, coverage=False)
    assert full.coverage and flights_only.coverage == {}
    assert flights_only.makespan_s == full.makespan_s
    for a, b in zip(full.flights, flights_only.flights):
        assert (a.finish_s, a.landed_s, a.regions) == (b.finish_s, b.landed_s, b.regions)
        assert np.array_equal(a.track.x, b.track.x) and np.array_equal(a.track.t, b.track.t)


def test_exported_waypoints_fly_like_the_plan(tmp_path):
    """A mission written to a .waypoints file and read back (lat/lon round trip) flies to the same times."""
    from mission.formats.wpl import read_wpl, write_wpl
    from mission.model.geodesy import Origin
    from sim.flight import fly

    sc = scenario(L_SHAPE)
    mission = build_missions(sc, solve(sc.problem(), "appa", seed=0))[0]
    origin = Origin(lat=46.5, lon=6.7, alt=400.0)
    write_wpl(tmp_path / "Q.waypoints", origin, mission.items, home=mission.home)
    read = read_wpl(tmp_path / "Q.waypoints")
    direct = fly(mission.items, Airframe(), max_speed=mission.uav.max_speed, home=mission.home)
    replayed = fly(read.items, Airframe(), max_speed=mission.uav.max_speed)
    assert np.allclose(replayed.item_times, direct.item_times, atol=1e-3)


def test_scenario_sim_parameters_reach_the_airframe():
    """The scenario's sim: applies to every UAV, a UAV's own sim: overrides it, defaults fill the rest; a slower
    acceleration makes the simulated flight longer."""
    from sim.run import airframe_for

    document = {"sim": {"accel": 1.0, "wind": [2.0, 0.0]},
                "uavs": [{"id": "A", "max_speed": 10.0, "altitude": 30.0, "scan_width": 10.0},
                         {"id": "B", "max_speed": 10.0, "altitude": 30.0, "scan_width": 10.0, "sim": {"accel": 3.0}}],
                "regions": [{"id": "R", "polygon": [[0, 0], [60, 0], [60, 40], [0, 40]],
                             "scan_speed": {"A": 5, "B": 5}}]}
    sc = parse_scenario(document)
    a, b = (airframe_for(sc, uav) for uav in sc.uavs)
    assert (a.accel, a.wind, b.accel, b.wind, b.jerk) == (1.0, (2.0, 0.0), 3.0, (2.0, 0.0), Airframe().jerk)
    items = lawnmower([(20.0, 0.0, 60.0)])
    assert fly(items, a, max_speed=10.0).finish_s > fly(items, b, max_speed=10.0).finish_s
