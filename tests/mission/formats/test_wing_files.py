"""Mission files of fixed wings and VTOLs: ArduPlane and QuadPlane .waypoints (read back by pymavlink's
``MAVWPLoader``, the loader Mission Planner's and MAVProxy's formats share) and QGroundControl's vehicle types."""

from __future__ import annotations

import json

import pytest
from conftest import SCENARIOS
from pymavlink import mavutil, mavwp

from mission.cli.main import main

MIXED = SCENARIOS / "mixed-fleet.yaml"


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    out = tmp_path_factory.mktemp("mixed") / "out"
    assert main(["plan", str(MIXED), "--no-pictures", "--no-recording", "--out", str(out)]) == 0
    return out


def _commands(path) -> list[int]:
    loader = mavwp.MAVWPLoader()
    loader.load(str(path))
    return [loader.wp(k).command for k in range(1, loader.count())]


def test_the_fixed_wing_file_takes_off_with_a_pitch_and_lands_through_do_land_start(folder):
    """Wing.waypoints: NAV_TAKEOFF (22) with param1 the climb pitch, airspeed DO_CHANGE_SPEED (type 0), and a
    landing sequence DO_LAND_START (189) -> waypoints -> NAV_LAND (21), as ArduPlane flies them."""
    loader = mavwp.MAVWPLoader()
    loader.load(str(folder / "Wing.waypoints"))
    items = [loader.wp(k) for k in range(1, loader.count())]
    assert items[0].command == mavutil.mavlink.MAV_CMD_NAV_TAKEOFF and items[0].param1 > 0
    speeds = [i for i in items if i.command == mavutil.mavlink.MAV_CMD_DO_CHANGE_SPEED]
    assert speeds and all(i.param1 == 0 for i in speeds)
    commands = [i.command for i in items]
    land = commands.index(mavutil.mavlink.MAV_CMD_DO_LAND_START)
    assert commands[land + 1:] == [16, 16, mavutil.mavlink.MAV_CMD_NAV_LAND]
    assert mavutil.mavlink.MAV_CMD_NAV_RETURN_TO_LAUNCH not in commands


def test_the_vtol_file_takes_off_and_lands_vertically(folder):
    """VTOL.waypoints: NAV_VTOL_TAKEOFF (84) first, NAV_VTOL_LAND (85) last, after DO_LAND_START."""
    commands = _commands(folder / "VTOL.waypoints")
    assert commands[0] == mavutil.mavlink.MAV_CMD_NAV_VTOL_TAKEOFF
    assert commands[-1] == mavutil.mavlink.MAV_CMD_NAV_VTOL_LAND
    assert mavutil.mavlink.MAV_CMD_DO_LAND_START in commands


def test_qgroundcontrol_plans_name_each_airframe(folder):
    """vehicleType 1 for the fixed wing, 20 for the VTOL, 2 for the quadrotors (MAV_TYPE)."""
    types = {name: json.loads((folder / f"{name}.plan").read_text())["mission"]["vehicleType"]
             for name in ("Wing", "VTOL", "Quad-A", "Quad-B")}
    assert types == {"Wing": 1, "VTOL": 20, "Quad-A": 2, "Quad-B": 2}


def test_dji_never_writes_a_kmz_for_a_fixed_wing(tmp_path):
    """--dji writes the DJI multirotor's KMZ and none for the fixed wing beside it (DJI waylines fly
    multirotors only)."""
    scenario = {"name": "dji-and-wing", "base": [0, 0], "origin": {"lat": 46.8, "lon": 6.9, "alt": 450},
                "uavs": [{"id": "Wing", "airframe": "fixed_wing", "max_speed": 22, "min_speed": 13, "altitude": 100,
                          "scan_width": 80},
                         {"id": "Mavic", "max_speed": 12, "camera": "mavic3e", "survey": {"gsd": 3}}],
                "regions": [{"id": "a", "polygon": [[300, 0], [900, 0], [900, 500], [300, 500]],
                             "scan_speed": {"Wing": 18, "Mavic": 8}},
                            {"id": "b", "polygon": [[-300, 0], [-100, 0], [-100, 200], [-300, 200]],
                             "scan_speed": {"Mavic": 8}}]}
    path = tmp_path / "s.yaml"
    path.write_text(json.dumps(scenario))
    out = tmp_path / "out"
    assert main(["plan", str(path), "--no-pictures", "--no-recording", "--dji", "--out", str(out)]) == 0
    assert (out / "Mavic.kmz").is_file() and (out / "Wing.waypoints").is_file()
    assert not (out / "Wing.kmz").exists()

