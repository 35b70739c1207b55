"""``fly`` serving terrain (:mod:`mission.fly.terrain`): the ``TERRAIN_DATA`` encoding against a hand computation
and against an in-memory ArduPilot terrain database, the refusals, and a terrain-frame mission flown on ArduCopter
SITL (through ``MISSION_SITL`` only) over a synthetic hilly elevation model.

The layout is ArduPilot's (``libraries/AP_Terrain``): ``AP_Terrain.h`` (blocks of 7 x 8 sub-grids of 4 x 4 points,
``TERRAIN_GRID_BLOCK_SPACING_X/Y`` 24 and 28 points between blocks, one row of overlap), ``TerrainGCS.cpp``
(``handle_terrain_data``: ``idx_x = gridbit / 8 * 4``, ``idx_y = gridbit % 8 * 4``, ``height[idx_x + x][idx_y + y] =
data[x * 4 + y]``; ``get_statistics``: the ``pending`` and ``loaded`` of ``TERRAIN_REPORT``; ``send_request``: the
block under the vehicle, its neighbours 0.7 of a block away, then those ``TERRAIN_CHECK`` named), ``TerrainUtil.cpp``
(``calculate_grid_info``: blocks counted from the whole degree south-west of a point, a point's indices from its
``get_distance_NE`` from there); MAVProxy's ``mavproxy_terrain.py`` (``send_terrain_data_bit``: the sub-grid's
corner ``bit % 8`` x 4 spacings east and ``bit // 8`` x 4 north of the request's corner, point ``i`` at ``i // 4``
north and ``i % 4`` east) and QGroundControl's ``TerrainProtocolHandler.cc`` (``_sendNextTerrainData``: row
``gridBit / 8``, column ``gridBit % 8``) place the points the same way.

What SITL does with it (ArduCopter 4.7.0-dev, measured here): ``TERRAIN_ENABLE`` is 1 by default and
``TERRAIN_SPACING`` 100 m (set to 30 here, so the hills are sampled finely); ``SIM_TERRAIN`` (default 1) makes the
simulated ground follow the vehicle's own terrain database (``SIM_Aircraft.cpp``, ``ground_height_difference``: the
database's height under the vehicle minus that under home, once both are loaded, flat before), so the ground SITL
flies over is the ground ``fly`` sent (seen here through SITL's own rangefinder, ``RNGFND1_TYPE`` 100, which
measures that simulated ground: 25-29 m under a copter flying 25 m above the model while its altitude AMSL spans 30
m), and its home (``--home``) must stand at the model's height there (``base_amsl``). ArduCopter follows the terrain
between waypoints from the database unless a rangefinder is used for it (``WPNAV_RFND_USE`` 0 here). It asks for
``TERRAIN_REQUEST`` and ``TERRAIN_REPORT`` only as streamed messages (``fly`` stops the default streams, so it asks
for both by ``SET_MESSAGE_INTERVAL``), and refuses to arm a terrain mission while anything is pending ("PreArm:
waiting for terrain data"), having loaded the ground at each waypoint and at four points 10 spacings round it. The
blocks it asks for reach about 1.5 km round its position at 30 m spacing (5 km at 100 m, 0.5 km at 10 m): the
elevation model must cover them, or nothing completes.
"""

from __future__ import annotations

import dataclasses
import io
import math
import time
from collections import deque
from types import SimpleNamespace

import numpy as np
import pytest
import sitl
from pymavlink import mavutil
from pymavlink.dialects.v20 import ardupilotmega as mavlink2

from mission.fly import link as ml
from mission.fly import terrain as mt
from mission.fly.executor import Options, fly
from mission.fly.link import Endpoint
from mission.fly.params import read_params
from mission.fly.vehicle import LinkState, Vehicle
from mission.formats.wpl import FRAME_GLOBAL_TERRAIN_ALT
from mission.inputs.scenario_file import load_scenario
from mission.model.terrain import Grid, Terrain
from sim.items import Command

SCENARIO = "tests/data/fly_small.yaml"
BASE = (46.4925, 6.7340, 520.0)  # the scenario's origin and base: where tests/sitl.py's vehicles stand
SPACING = 30
#: m per 1e-7 degree of latitude, ArduPilot's LOCATION_SCALING_FACTOR (AP_Common/Location.cpp)
LSF = 0.011131884502145034


def _ground(north, east):
    """The synthetic hills, m AMSL, at ``north, east`` m from the base: a 6 % slope up to the east, 3 % down to
    the north, and bumps of 6 m every 500 m; 520 m at the base."""
    return (BASE[2] + 0.06 * east - 0.03 * north
            + 6.0 * np.sin(2 * np.pi * east / 500.0) * np.cos(2 * np.pi * north / 450.0))


def _hills(origin, half_m: float = 3000.0, step_m: float = 20.0, *, base_amsl: float = BASE[2]) -> Terrain:
    """The hills of :func:`_ground` as a geographic (EPSG:4326) elevation model ``half_m`` each way round the base,
    samples about ``step_m`` apart."""
    dlat = step_m / 111_320.0
    dlon = step_m / (111_320.0 * math.cos(math.radians(BASE[0])))
    n = int(2 * half_m / step_m) + 1
    lats = BASE[0] + half_m / 111_320.0 - dlat * np.arange(n)  # north-up: row 0 north
    lons = BASE[1] - half_m / (111_320.0 * math.cos(math.radians(BASE[0]))) + dlon * np.arange(n)
    north = (lats[:, None] - BASE[0]) * 111_320.0
    east = (lons[None, :] - BASE[1]) * 111_320.0 * math.cos(math.radians(BASE[0]))
    grid = Grid(heights=_ground(north, east), crs="EPSG:4326", x0=float(lons[0]), y0=float(lats[0]),
                dx=dlon, dy=-dlat)
    return Terrain(grid=grid, origin=origin, base_amsl=base_amsl)


def _plane(origin) -> Terrain:
    """A tilted plane in latitude and longitude (exact under bilinear interpolation): 400 m + 20000 m per degree
    north + 10000 m per degree east of (46, 6)."""
    lats, lons = np.linspace(46.6, 46.4, 21), np.linspace(6.6, 6.9, 31)
    heights = 400.0 + 20000.0 * (lats[:, None] - 46.0) + 10000.0 * (lons[None, :] - 6.0)
    return Terrain(grid=Grid(heights, "EPSG:4326", 6.6, 46.6, 0.01, -0.01), origin=origin, base_amsl=520.0)


def test_terrain_data_holds_the_subgrids_points_as_ardupilot_places_them():
    """A TERRAIN_DATA answering a request for block (74, 67) of the degree (46, 6) at 30 m spacing (its corner
    74 x 24 x 30 m north and 67 x 28 x 30 m east of the degree by ArduPilot's ``Location::offset``,
    TerrainUtil.cpp calculate_grid_info), bit 13 (row 13 // 8 = 1, column 13 % 8 = 5 of the 7 x 8 sub-grids),
    carries the request's corner, spacing and bit, and its point data[4 x + y] = data[11] (x = 2 north, y = 3 east;
    TerrainGCS.cpp handle_terrain_data) is the model's height, to the metre, at index (74 x 24 + 4 + 2, 67 x 28 + 20 +
    3) of the degree: 1782 x 30 m north and 1899 x 30 m east of it as ``Location::get_distance_NE`` measures (1e-7
    degree = 0.011131884502145034 m, east scaled by the cosine of the mean latitude), computed by hand here; the
    message read back by pymavlink says the same."""
    origin = load_scenario(SCENARIO).origin
    terrain = _plane(origin)
    dlat = int(74 * 24 * 30 / LSF)
    lat_e7 = 460_000_000 + dlat
    lon_e7 = 60_000_000 + int(67 * 28 * 30 / LSF / math.cos(math.radians((460_000_000 + dlat / 2) * 1e-7)))
    bit = 13
    lat = 46.0 + 1782 * 30 / LSF * 1e-7
    lon = 6.0 + 1899 * 30 / (LSF * math.cos(math.radians((46.0 + lat) / 2))) * 1e-7
    by_hand = 400.0 + 20000.0 * (lat - 46.0) + 10000.0 * (lon - 6.0)
    lats, lons = mt.subgrid_points(lat_e7, lon_e7, SPACING, bit)
    assert (lats[11], lons[11]) == pytest.approx((lat, lon), abs=2e-7)
    assert lats[3] == lats[0] and lats[4] > lats[0] and lons[1] > lons[0]

    sent = io.BytesIO()
    conn = SimpleNamespace(mav=mavlink2.MAVLink(sent, srcSystem=245), target_system=0)
    mt.TerrainServer(terrain).answer(conn, SimpleNamespace(lat=lat_e7, lon=lon_e7, grid_spacing=SPACING,
                                                           mask=1 << bit))
    msg = mavlink2.MAVLink(None).parse_char(sent.getvalue())
    assert msg.get_type() == "TERRAIN_DATA"
    assert (msg.lat, msg.lon, msg.grid_spacing, msg.gridbit) == (lat_e7, lon_e7, SPACING, bit)
    assert msg.data[11] == round(by_hand)
    assert list(msg.data) == [round(h) for h in terrain.height_at(lats, lons)]


class FakeTerrainVehicle:
    """An in-memory ArduPilot terrain database behind a pymavlink-shaped connection, after ``AP_Terrain``:
    blocks of 28 x 32 points counted from the whole degree south-west of a point (``calculate_grid_info``), filled by
    ``TERRAIN_DATA`` (``handle_terrain_data``), heights bilinear between the points (``height_amsl``); it streams a
    ``TERRAIN_REQUEST`` for the first incomplete block under it, round it or checked, and a ``TERRAIN_REPORT``
    (``get_statistics``), answers ``TERRAIN_CHECK``, ``PARAM_REQUEST_READ`` and ``COMMAND_LONG``. Its clock runs
    ``speedup`` times the wall clock, written into ``link.clock_ms`` as the telemetry hook would."""

    def __init__(self, link: LinkState, *, enable: float = 1.0, spacing: int = SPACING, speedup: float = 100.0):
        self.link, self.params = link, {"TERRAIN_ENABLE": enable, "TERRAIN_SPACING": float(spacing)}
        self.spacing, self.speedup, self.wall0 = spacing, speedup, time.monotonic()
        self.mav, self.message_hooks, self.queue, self.target_system, self.target_component = self, [], deque(), 1, 1
        self.blocks: dict[tuple[int, int, int, int], dict] = {}  # (lat deg, lon deg, grid x, grid y): heights, bitmap
        self.here = (int(BASE[0] * 1e7), int(BASE[1] * 1e7))
        self.wanted = [self._block_of(*self.here)]
        self.last_request_ms = -10_000

    def _say(self, kind, **fields):
        self.queue.append(SimpleNamespace(get_type=lambda: kind, get_srcSystem=lambda: 1,
                                          get_srcComponent=lambda: 1, **fields))

    def _distance(self, ref, lat_e7, lon_e7):
        scale = math.cos(math.radians((ref[0] + lat_e7) / 2 * 1e-7))
        return (lat_e7 - ref[0]) * LSF, (lon_e7 - ref[1]) * LSF * scale

    def _info(self, lat_e7, lon_e7):
        """calculate_grid_info: (block key, idx_x, idx_y, frac_x, frac_y)."""
        ref_deg = (math.floor(lat_e7 * 1e-7), math.floor(lon_e7 * 1e-7))
        ref = (ref_deg[0] * 10_000_000, ref_deg[1] * 10_000_000)
        north, east = self._distance(ref, lat_e7, lon_e7)
        ix, iy = int(north // self.spacing), int(east // self.spacing)
        key = (*ref_deg, ix // 24, iy // 28)
        return key, ix % 24, iy % 28, north / self.spacing - ix, east / self.spacing - iy

    def _block_of(self, lat_e7, lon_e7):
        key = self._info(lat_e7, lon_e7)[0]
        if key not in self.blocks:
            ref = (key[0] * 10_000_000, key[1] * 10_000_000)
            north, east = key[2] * 24 * self.spacing, key[3] * 28 * self.spacing
            dlat = int(north / LSF)  # Location::offset_latlng
            lat, lon = ref[0] + dlat, ref[1] + int(east / (LSF * math.cos(math.radians((ref[0] + dlat / 2) * 1e-7))))
            self.blocks[key] = {"lat": lat, "lon": lon, "height": np.zeros((28, 32)), "bitmap": 0}
        return key

    def height_amsl(self, lat_e7, lon_e7):
        key, ix, iy, fx, fy = self._info(lat_e7, lon_e7)
        block = self.blocks.get(key)
        if block is None or any(not block["bitmap"] >> (((x // 4) * 8) + y // 4) & 1
                                for x in (ix, ix + 1) for y in (iy, iy + 1)):
            return None
        h = block["height"]
        return (h[ix, iy] * (1 - fx) * (1 - fy) + h[ix + 1, iy] * fx * (1 - fy)
                + h[ix, iy + 1] * (1 - fx) * fy + h[ix + 1, iy + 1] * fx * fy)

    def terrain_data_send(self, lat, lon, spacing, gridbit, data):
        for block in self.blocks.values():
            if block["lat"] == lat and block["lon"] == lon and spacing == self.spacing and gridbit < 56:
                x0, y0 = gridbit // 8 * 4, gridbit % 8 * 4
                block["height"][x0:x0 + 4, y0:y0 + 4] = np.reshape(data, (4, 4))
                block["bitmap"] |= 1 << gridbit

    def terrain_check_send(self, lat, lon):
        self._block_of(lat, lon)
        h = self.height_amsl(lat, lon)
        self._report(lat, lon, h)

    def _report(self, lat, lon, h):
        loaded = sum(bin(b["bitmap"]).count("1") for b in self.blocks.values())
        self._say("TERRAIN_REPORT", lat=lat, lon=lon, spacing=self.spacing if h is not None else 0,
                  terrain_height=h or 0.0, pending=56 * len(self.blocks) - loaded, loaded=loaded)

    def param_request_read_send(self, ts, tc, name, index):
        name = name.decode()
        if name in self.params:
            self._say("PARAM_VALUE", param_id=name, param_value=self.params[name])

    def command_long_send(self, ts, tc, command, confirmation, *params):
        self._say("COMMAND_ACK", command=command, result=0)

    def recv_match(self, type=None, blocking=False, timeout=None):
        now_ms = int((time.monotonic() - self.wall0) * 1000 * self.speedup)
        self.link.clock_ms = now_ms
        if self.params["TERRAIN_ENABLE"] and now_ms - self.last_request_ms >= 2000:
            self.last_request_ms = now_ms
            self._report(*self.here, self.height_amsl(*self.here))
            for block in self.blocks.values():
                if block["bitmap"] != mt.FULL_MASK:
                    self._say("TERRAIN_REQUEST", lat=block["lat"], lon=block["lon"], grid_spacing=self.spacing,
                              mask=mt.FULL_MASK & ~block["bitmap"])
                    break
        while self.queue:
            msg = self.queue.popleft()
            for hook in self.message_hooks:
                hook(self, msg)
            if type is None or msg.get_type() in type:
                return msg
        if blocking:
            time.sleep(min(timeout or 0.01, 0.01))
        return None


def _terrain_vehicle(terrain, **fake):
    """A vehicle flying the tiny scenario's first mission above ``terrain`` in its terrain frame, linked to a
    :class:`FakeTerrainVehicle` (its home, the base, known); the executor's run it is checked in."""
    from fake_copter import plan_small

    scenario, document, missions = plan_small()
    m = next(m for m in missions if m.items)
    v = Vehicle(uav=m.uav, url="fake:", mission=m, terrain=terrain, terrain_frame=True)
    v.load_mission(scenario.origin)
    v.link.conn = FakeTerrainVehicle(v.link, **fake)
    run = SimpleNamespace(out=io.StringIO(), options=Options(speedup=100.0), origin=scenario.origin)
    return v, run


def test_terrain_served_to_an_in_memory_ardupilot_database_gives_the_models_heights():
    """A vehicle whose mission's rows are in the terrain frame is served its ground by :func:`ready` through a fake
    ArduPilot terrain database (the block layout, TERRAIN_DATA decoding and bilinear heights of AP_Terrain's
    TerrainUtil.cpp / TerrainGCS.cpp, written here from them): every waypoint checked is reported known, nothing is
    pending, and the heights the database then gives at 500 points over the survey are the model's within 1 m (the
    whole metres of TERRAIN_DATA and the interpolation between 30 m points)."""
    origin = load_scenario(SCENARIO).origin
    terrain = _hills(origin)
    v, run = _terrain_vehicle(terrain)
    assert any(r[2] == FRAME_GLOBAL_TERRAIN_ALT for r in v.rows)
    assert mt.ready(run, v), run.out.getvalue()
    assert "terrain loaded" in run.out.getvalue()
    fake = v.link.conn
    rng = np.random.default_rng(0)
    x, y = rng.uniform(-200, 250, 500), rng.uniform(-200, 150, 500)
    lat, lon, _ = origin.to_geodetic(x, y, 0.0)
    points = [(int(round(a * 1e7)), int(round(b * 1e7))) for a, b in zip(lat, lon)]
    for p in points:
        fake._block_of(*p)
    for _ in range(200):  # serve the blocks the fake now asks for (the survey's, beyond the waypoints')
        if all(b["bitmap"] == mt.FULL_MASK for b in fake.blocks.values()):
            break
        fake.last_request_ms = -10_000
        fake.recv_match()
    got = np.array([fake.height_amsl(*p) for p in points], float)
    assert np.abs(got - terrain.height_at(lat, lon)).max() <= 1.0


def test_a_terrain_mission_on_a_vehicle_without_terrain_is_refused_in_one_line():
    """TERRAIN_ENABLE 0 (ArduPilot would fly terrain-frame altitudes above home): the vehicle is out before arming,
    the one line saying why and what to set."""
    v, run = _terrain_vehicle(_hills(load_scenario(SCENARIO).origin), enable=0.0)
    assert not mt.ready(run, v)
    lines = [line for line in run.out.getvalue().splitlines() if "OUT" in line]
    assert len(lines) == 1 and "TERRAIN_ENABLE is 0" in lines[0] and "set TERRAIN_ENABLE 1" in lines[0], lines
    assert v.status == "out"


def test_ground_the_model_does_not_cover_is_never_invented_and_the_vehicle_is_refused():
    """An elevation model 300 m across round the base, smaller than the blocks the vehicle asks for: the sub-grids
    beyond it are never sent (no invented heights), they stay pending, and after the timeout on the vehicle's clock
    it is refused in one line naming a point the model has no height at."""
    v, run = _terrain_vehicle(_hills(load_scenario(SCENARIO).origin, half_m=150.0))
    assert not mt.ready(run, v)
    fake = v.link.conn
    assert all(b["bitmap"] != mt.FULL_MASK for b in fake.blocks.values())
    line = next(line for line in run.out.getvalue().splitlines() if "OUT" in line)
    assert "terrain incomplete" in line and "has no height at 46." in line, line


def test_the_points_waited_for_are_each_waypoint_and_four_round_it_as_ardupilot_checks_them():
    """What :func:`ready` waits for is what ArduPilot's ``update_mission_data`` (TerrainMission.cpp) loads before it
    arms: every positioned NAV_WAYPOINT and four points 10 TERRAIN_SPACING away at 45, 135, 225 and 315 degrees."""
    v, run = _terrain_vehicle(_hills(load_scenario(SCENARIO).origin))
    waypoints = {(round(r[5] * 1e7), round(r[6] * 1e7)) for r in v.rows[1:] if r[3] == Command.NAV_WAYPOINT}
    points = mt.needed_points(run, v, SPACING)
    assert waypoints <= set(points) and len(points) == 5 * len(waypoints)
    lat, lon = min(waypoints)
    d = 10 * SPACING * math.sqrt(0.5)  # m north and east of it, at 45 degrees
    north_east = (lat + round(d / LSF), lon + round(d / (LSF * math.cos(math.radians(lat * 1e-7)))))
    assert min(abs(p[0] - north_east[0]) + abs(p[1] - north_east[1]) for p in points) <= 2


def test_plan_documents_say_whether_they_fly_in_the_terrain_frame():
    """``terrain.frame`` of plan.json: "terrain" flies above the ground, "amsl" or no block does not."""
    assert mt.in_frame({"terrain": {"frame": "terrain"}})
    assert not mt.in_frame({"terrain": {"frame": "amsl"}}) and not mt.in_frame({})


# -- on ArduCopter SITL ----------------------------------------------------------------------------------------

#: the copter's height above the ground along the legs, m
AGL = 25.0
FLY_SPEEDUP = 50
#: over copter.parm: the terrain's spacing, and SITL's rangefinder (its distance to the simulated ground under it)
#: not used for navigation (WPNAV_RFND_USE 0: the terrain database alone is followed)
PARAMS = {"TERRAIN_SPACING": SPACING, "RNGFND1_TYPE": 100, "RNGFND1_MAX": 60, "RNGFND1_MIN": 0.2,
          "WPNAV_RFND_USE": 0}


def _following(terrain, missions):
    """``missions`` with every waypoint's altitude above home set to fly ``AGL`` above ``terrain`` (what a
    terrain-following plan holds; its terrain-frame rows then say ``AGL`` everywhere)."""
    out = []
    for m in missions:
        items = tuple(dataclasses.replace(i, z=float(terrain.height(i.x, i.y)) - terrain.base_amsl + AGL)
                      if i.command == Command.NAV_WAYPOINT else i for i in m.items)
        out.append(dataclasses.replace(m, items=items))
    return out


def _flown(tlog, rows):
    """From ``tlog``: ``[k, 3]`` lat, lon degrees, alt m AMSL of every GLOBAL_POSITION_INT flying a leg between two
    terrain-frame waypoints of ``rows`` (its MISSION_CURRENT's row and the navigation row before it), and the
    TERRAIN_REPORTs with data (lat, lon, terrain_height)."""
    nav = [r[0] for r in rows if r[3] in (Command.NAV_WAYPOINT, Command.NAV_TAKEOFF, Command.NAV_RETURN_TO_LAUNCH,
                                          Command.NAV_LAND)]
    legs = {b for a, b in zip(nav, nav[1:]) if rows[a][2] == rows[b][2] == FRAME_GLOBAL_TERRAIN_ALT}
    log = mavutil.mavlink_connection(str(tlog))
    seq, flown, reports, ranged = 0, [], [], np.nan
    try:
        types = ["MISSION_CURRENT", "GLOBAL_POSITION_INT", "TERRAIN_REPORT", "DISTANCE_SENSOR"]
        while (msg := log.recv_match(type=types)) is not None:
            kind = msg.get_type()
            if kind == "MISSION_CURRENT":
                seq = msg.seq
            elif kind == "DISTANCE_SENSOR":
                ranged = msg.current_distance / 100.0
            elif kind == "GLOBAL_POSITION_INT" and seq in legs:
                flown.append((msg.lat / 1e7, msg.lon / 1e7, msg.alt / 1000.0, ranged))
            elif kind == "TERRAIN_REPORT" and msg.spacing and (msg.lat or msg.lon):
                reports.append((msg.lat / 1e7, msg.lon / 1e7, msg.terrain_height))
    finally:
        log.close()
    return np.array(flown), np.array(reports)


def test_a_terrain_frame_mission_flies_on_sitl_at_its_height_above_the_served_ground(tmp_path):
    """A SITL copter (TERRAIN_SPACING 30) flies a terrain-frame mission 25 m above synthetic hills (over 20 m of
    relief under its waypoints, the base at 520 m as its home) through :func:`mission.fly.executor.fly`: before
    arming it is served the ground and says every waypoint's terrain is known with nothing pending; it asks for more
    blocks as it flies and is answered; the terrain heights it reports for the points checked are the model's within
    1.5 m; it lands; along every leg between two terrain-frame waypoints its altitude AMSL (GLOBAL_POSITION_INT in
    the tlog) less the model's ground under it is 25 m within 4 m (measured: mean +0.2 m, -0.75 to +1.0 m, 95 % within
    0.8 m); and SITL's own ground is the served one: its rangefinder reads 25 m to 29 m (the lean of its beam) while
    the altitude AMSL spans 30 m."""
    binary = sitl.sitl_binary()
    from mission.pipeline import plan_mission

    flat = load_scenario(SCENARIO)
    flat = dataclasses.replace(flat, uavs=flat.uavs[:1], regions=tuple(r for r in flat.regions if r.id in ("F2", "F5")))
    planned = plan_mission(flat, planner="appa")
    terrain = _hills(flat.origin)
    scenario = dataclasses.replace(planned.scenario, terrain=terrain)
    missions = _following(terrain, planned.missions)
    document = {**planned.document, "terrain": {"frame": "terrain"}}
    relief = [terrain.height(i.x, i.y) for m in missions for i in m.items if i.command == Command.NAV_WAYPOINT]
    assert max(relief) - min(relief) > 20.0
    out, asked = io.StringIO(), []

    served = {}

    def rangefinder(vehicles):  # its DISTANCE_SENSOR streamed into the tlog too (fly asks only for its own)
        conn = vehicles[0].link.conn
        if conn is not None and vehicles[0].status == "flying":
            served.setdefault("armed", conn.terrain_server.sent)
            served["flying"] = conn.terrain_server.sent
            if not asked:
                asked.append(ml.command(conn, ml.CMD_SET_MESSAGE_INTERVAL, 132.0, 200_000.0))

    with sitl.started(binary, [BASE], speedup=FLY_SPEEDUP, params=PARAMS) as (vehicle,):
        assert sitl.standing(vehicle, FLY_SPEEDUP)
        result = fly(scenario, document, missions, {"A": Endpoint(url=vehicle.url, device=vehicle.url)},
                     Options(speedup=FLY_SPEEDUP, yes=True, table=False, recover=False, max_wall_s=600.0),
                     tlog_dir=tmp_path, out=out, on_tick=rangefinder)
        conn = ml.connect(Endpoint(url=vehicle.url, device=vehicle.url))
        try:
            params = read_params(conn, [*PARAMS, "TERRAIN_ENABLE", "SIM_TERRAIN"])
        finally:
            ml.close(conn)
    assert params == pytest.approx({**PARAMS, "TERRAIN_ENABLE": 1, "SIM_TERRAIN": 1}, rel=1e-6), params
    text = out.getvalue()
    v = result.vehicles[0]
    assert v.status == "landed", text[-3000:]
    assert "A: terrain loaded" in text, text[-3000:]
    assert served["flying"] > served["armed"] > 0, served  # it asked for more as it flew, and was answered
    flown, reports = _flown(tmp_path / "A.tlog", v.rows)
    assert len(reports) > 0
    assert np.abs(reports[:, 2] - terrain.height_at(reports[:, 0], reports[:, 1])).max() <= 1.5
    assert len(flown) > 100
    error = flown[:, 2] - terrain.height_at(flown[:, 0], flown[:, 1]) - AGL
    print(f"height above the model's ground - {AGL:g} m along {len(flown)} samples of the legs: mean "
          f"{error.mean():+.2f} m, largest {error.min():+.2f} / {error.max():+.2f} m, "
          f"95th percentile of |error| {np.percentile(np.abs(error), 95):.2f} m")
    ranged = flown[:, 3] - AGL
    print(f"rangefinder - {AGL:g} m: {np.isfinite(ranged).sum()} samples, mean {np.nanmean(ranged):+.2f} m, largest "
          f"{np.nanmin(ranged):+.2f} / {np.nanmax(ranged):+.2f} m; AMSL altitude - 545 m: "
          f"{(flown[:, 2] - 545).min():+.2f} / {(flown[:, 2] - 545).max():+.2f} m")
    assert np.abs(error).max() <= 4.0
    # the simulated ground is the served one: 25 m (+ the lean of the rangefinder's beam) under the copter, where
    # its altitude AMSL spans tens of metres
    assert np.ptp(flown[:, 2]) > 20.0 and np.nanmax(np.abs(ranged)) <= 5.0 and np.isfinite(ranged).sum() > 100
