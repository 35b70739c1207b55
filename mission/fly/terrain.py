"""Terrain served to a vehicle that flies above the ground (ArduPilot's terrain frame, frame 10
``MAV_FRAME_GLOBAL_TERRAIN_ALT``): its ``TERRAIN_REQUEST`` answered with ``TERRAIN_DATA`` from the scenario's
elevation model, and no arming before its ``TERRAIN_REPORT`` says every waypoint's ground is loaded.

The protocol (mavlink.io "Terrain Protocol"; ArduPilot's ``libraries/AP_Terrain``: ``AP_Terrain.h``,
``TerrainGCS.cpp``, ``TerrainUtil.cpp``): the vehicle keeps the ground in grid blocks of 28 x 32 points
(``TERRAIN_GRID_BLOCK_SIZE_X`` north by ``_Y`` east) ``TERRAIN_SPACING`` m apart, each block 7 x 8 sub-grids of 4 x 4
points. A ``TERRAIN_REQUEST`` names a block by its south-west corner (``lat``, ``lon``, 1e-7 degrees), its
``grid_spacing`` and a ``mask`` of the sub-grids it lacks; bit ``b`` is the sub-grid in row ``b // 8`` (north) and
column ``b % 8`` (east) (``AP_Terrain::grid_bitnum``: ``subgrid_y + TERRAIN_GRID_BLOCK_MUL_Y * subgrid_x``). Each
sub-grid goes back as one ``TERRAIN_DATA`` with the request's ``lat``, ``lon``, ``grid_spacing``, its ``gridbit``
and ``data[16]`` heights (int16 m AMSL), ``data[4 * x + y]`` the point ``x`` spacings north and ``y`` east of the
sub-grid's corner (``handle_terrain_data``: ``height[idx_x + x][idx_y + y] = data[x * 4 + y]``). A point's position
is ``(4 * (b // 8) + x) * spacing`` m north and ``(4 * (b % 8) + y) * spacing`` m east of the block's corner, as
MAVProxy's terrain module (``send_terrain_data_bit``), QGroundControl's ``TerrainProtocolHandler`` and ArduPilot's
own ``tools/create_terrain.py`` place them, measured as ArduPilot measures when it looks a height up
(:func:`subgrid_points`).

The vehicle asks again (every 2 s of its clock) for what it still lacks, for the block under it and its neighbours
(0.7 of a block away each way) and for those a ``TERRAIN_CHECK`` named (one block at a time: a block it can never
complete holds back the others), and once a mission is loaded for the ground at each NAV_WAYPOINT and four points 10
spacings round it (``TerrainMission.cpp``, ``update_mission_data``), which :func:`ready` has it load first;
``TERRAIN_REPORT`` says how many sub-grids are ``pending`` and ``loaded`` and, answering a ``TERRAIN_CHECK``,
whether the ground at a point is known (``spacing`` not 0). A sub-grid where the elevation model has no height is
never sent (no invented ground): it stays pending, and :func:`ready` refuses the vehicle. ArduPilot itself refuses
to arm a terrain mission while anything is pending ("waiting for terrain data"), but without terrain data
(``TERRAIN_ENABLE`` 0) it takes terrain-frame altitudes as above home: that is refused here too. """

from __future__ import annotations

import math
import time
from collections.abc import Mapping

import numpy as np

from mission.fly import link as ml
from mission.fly.params import read_params
from mission.formats.wpl import FRAME_GLOBAL_TERRAIN_ALT, wpl_rows
from sim.items import Command

#: ArduPilot's sub-grid (the points of one TERRAIN_DATA, a side) and a block's sub-grids north and east
GRID_SIZE = 4
BLOCK_MUL_X, BLOCK_MUL_Y = 7, 8
#: every sub-grid of a block, as a mask
FULL_MASK = (1 << (BLOCK_MUL_X * BLOCK_MUL_Y)) - 1
#: m per 1e-7 degree of latitude (ArduPilot's LOCATION_SCALING_FACTOR)
LOCATION_SCALING_FACTOR = 0.011131884502145034
#: message ids asked of the vehicle (SET_MESSAGE_INTERVAL) and their interval on its clock, us
TERRAIN_REQUEST_ID, TERRAIN_REPORT_ID = 133, 136
STREAM_INTERVAL_US = 500_000
#: autopilot seconds without anything new loaded after which the vehicle is refused, and the longest wait in all
TERRAIN_TIMEOUT_S = 60.0
TERRAIN_MAX_S = 600.0
#: TERRAIN_CHECKs go out every this many autopilot seconds (its own rate of requests), for the uncovered points
#: of this many of its blocks at a time: its cache holds 12 blocks, 9 of them round its position
CHECK_EVERY_S = 2.0
CHECK_BLOCKS = 2
#: wall seconds between progress lines
PROGRESS_EVERY_S = 5.0


def in_frame(document: Mapping) -> bool:
    """Whether the plan ``document`` (plan.json) flies its altitudes above the ground (``terrain.frame``)."""
    block = document.get("terrain") or {}
    return isinstance(block, Mapping) and block.get("frame") == "terrain"


def subgrid_points(lat_e7: int, lon_e7: int, spacing: float, gridbit: int) -> tuple[np.ndarray, np.ndarray]:
    """The 16 points of sub-grid ``gridbit`` of the block whose south-west corner is ``lat_e7, lon_e7`` (1e-7
    degrees) with points ``spacing`` m apart: ``(lat [16], lon [16])`` degrees, in ``TERRAIN_DATA.data`` order.

    Each is where ArduPilot looks its height up: ``calculate_grid_info`` counts a point's indices from the whole
    degree south-west of it by ``Location::get_distance_NE`` (north 0.011131884502145034 m per 1e-7 degree, east
    that times the cosine of the mean of the two latitudes), so index ``(I, J)`` is ``I * spacing`` m north and
    ``J * spacing`` m east of that degree by this measure. (MAVProxy and ``create_terrain.py`` offset the points
    from the block's corner at the corner's latitude instead: east of the corner by up to 0.5 % of a block's width
    further, 4 m at 30 m spacing at 46 degrees.)"""
    k = np.arange(GRID_SIZE * GRID_SIZE)
    ref_lat, ref_lon = _degree(lat_e7), _degree(lon_e7)
    corner_north, corner_east = _distance_ne(ref_lat, ref_lon, lat_e7, lon_e7)
    rows = round(corner_north / spacing) + GRID_SIZE * (gridbit // BLOCK_MUL_Y) + k // GRID_SIZE
    cols = round(corner_east / spacing) + GRID_SIZE * (gridbit % BLOCK_MUL_Y) + k % GRID_SIZE
    lat = ref_lat + rows * float(spacing) / LOCATION_SCALING_FACTOR
    lon = ref_lon + cols * float(spacing) / (LOCATION_SCALING_FACTOR * _longitude_scale((ref_lat + lat) / 2))
    return lat * 1e-7, lon * 1e-7


def _degree(e7: int) -> int:
    """The whole degree at or below ``e7`` (1e-7 degrees), in 1e-7 degrees (``calculate_grid_info``)."""
    return int(math.floor(e7 / 10_000_000)) * 10_000_000


def _longitude_scale(lat_e7):
    """ArduPilot's ``Location::longitude_scale``: the cosine of the latitude, at least 0.01."""
    return np.maximum(np.cos(np.radians(np.asarray(lat_e7, float) * 1e-7)), 0.01)


def _distance_ne(lat1_e7, lon1_e7, lat2_e7, lon2_e7) -> tuple[float, float]:
    """ArduPilot's ``Location::get_distance_NE`` from point 1 to point 2, m north and east."""
    return ((lat2_e7 - lat1_e7) * LOCATION_SCALING_FACTOR,
            float((lon2_e7 - lon1_e7) * LOCATION_SCALING_FACTOR * _longitude_scale((lat1_e7 + lat2_e7) / 2)))


def subgrid_heights(terrain, lat_e7: int, lon_e7: int, spacing: float, gridbit: int) -> list[int] | None:
    """``TERRAIN_DATA.data`` of sub-grid ``gridbit`` (:func:`subgrid_points`): the heights of ``terrain``
    (:class:`mission.model.terrain.Terrain`) rounded to whole metres AMSL, or None where one has no height (or
    none an int16 holds)."""
    heights = np.asarray(terrain.height_at(*subgrid_points(lat_e7, lon_e7, spacing, gridbit)), float)
    if not np.isfinite(heights).all() or np.abs(heights).max() > 32767:
        return None
    return [int(h) for h in np.rint(heights)]


class TerrainServer:
    """A vehicle's terrain service: the connection hook that answers each ``TERRAIN_REQUEST`` at once with the
    ``TERRAIN_DATA`` of the sub-grids it asks for (whatever the code is waiting for, so it goes on over the whole
    flight), and keeps what the vehicle reports: its last ``TERRAIN_REPORT`` (``report``), those answering a
    ``TERRAIN_CHECK`` by point (``checked``), the sub-grids sent (``sent``) and the points of those it could not
    answer (``missing``: lat, lon degrees, where the elevation model has no height)."""

    def __init__(self, terrain):
        self.terrain = terrain
        self.report = None
        self.checked: dict[tuple[int, int], object] = {}
        self.sent = 0
        self.missing: dict[tuple[int, int, int, int], tuple[float, float]] = {}

    def hook(self, conn, msg) -> None:
        if getattr(conn, "target_system", 0) and msg.get_srcSystem() != conn.target_system:
            return
        kind = msg.get_type()
        if kind == "TERRAIN_REQUEST":
            self.answer(conn, msg)
        elif kind == "TERRAIN_REPORT":
            self.report = msg
            self.checked[(int(msg.lat), int(msg.lon))] = msg

    def answer(self, conn, request) -> None:
        """Send the ``TERRAIN_DATA`` of every sub-grid ``request`` asks for that the elevation model covers."""
        lat, lon, spacing = int(request.lat), int(request.lon), int(request.grid_spacing)
        if spacing <= 0:
            return
        for bit in range(BLOCK_MUL_X * BLOCK_MUL_Y):
            if not int(request.mask) >> bit & 1:
                continue
            data = subgrid_heights(self.terrain, lat, lon, spacing, bit)
            if data is None:
                lats, lons = subgrid_points(lat, lon, spacing, bit)
                bad = ~np.isfinite(np.asarray(self.terrain.height_at(lats, lons), float))
                k = int(np.argmax(bad)) if bad.any() else 0
                self.missing[(lat, lon, spacing, bit)] = (float(lats[k]), float(lons[k]))
                continue
            self.missing.pop((lat, lon, spacing, bit), None)
            conn.mav.terrain_data_send(lat, lon, spacing, bit, data)
            self.sent += 1


def serve(v) -> TerrainServer | None:
    """``v``'s terrain service on its connection now (installed once per connection; a new connection after a
    battery swap gets its own), the vehicle's terrain messages asked for; None unless it flies a terrain-frame
    mission over a terrain."""
    conn = v.link.conn
    if conn is None or v.terrain is None or not flies_terrain_frame(v):
        return None
    server = getattr(conn, "terrain_server", None)
    if server is None:
        server = TerrainServer(v.terrain)
        conn.terrain_server = server
        conn.message_hooks.append(server.hook)
        for msg_id in (TERRAIN_REQUEST_ID, TERRAIN_REPORT_ID):
            ml.command(conn, ml.CMD_SET_MESSAGE_INTERVAL, float(msg_id), float(STREAM_INTERVAL_US), timeout_s=1.0,
                       retries=2)
    return server


def needed_points(run, v, spacing: float) -> list[tuple[int, int]]:
    """The points (1e-7 degrees) whose ground ArduPilot wants before it arms ``v`` for its missions (the sortie
    loaded now and those queued): every positioned NAV_WAYPOINT and, as ``AP_Terrain::update_mission_data`` asks,
    four more round each, 10 ``spacing`` away at 45, 135, 225 and 315 degrees; once each."""
    rows = list(v.rows)
    for m in v.queue:
        rows += wpl_rows(run.origin, m.items, home=v.mission.home, terrain=v.terrain, terrain_frame=True)
    points = set()
    for row in rows[1:]:
        lat, lon = row[5] * 1e7, row[6] * 1e7
        if row[3] != int(Command.NAV_WAYPOINT) or (lat, lon) == (0.0, 0.0):
            continue
        points.add((int(round(lat)), int(round(lon))))
        for bearing in (45.0, 135.0, 225.0, 315.0):
            north = 10 * spacing * math.cos(math.radians(bearing))
            east = 10 * spacing * math.sin(math.radians(bearing))
            points.add((int(round(lat + north / LOCATION_SCALING_FACTOR)),
                        int(round(lon + east / (LOCATION_SCALING_FACTOR * float(_longitude_scale(lat)))))))
    return sorted(points)


def flies_terrain_frame(v) -> bool:
    """Whether ``v`` flies a mission above the ground (its plan says so, or a row of it is in the terrain frame)."""
    return v.terrain_frame or any(r[2] == FRAME_GLOBAL_TERRAIN_ALT for r in v.rows)


def ready(run, v) -> bool:
    """Before ``v`` arms for a terrain-frame mission: ``TERRAIN_ENABLE`` set, then (served meanwhile) every point
    of :func:`needed_points` reported known and nothing pending, within :data:`TERRAIN_MAX_S` of its clock and
    refused after :data:`TERRAIN_TIMEOUT_S` without anything new loaded, with progress on ``run.out``. Whether it
    is; marked out with the reason in one line otherwise. True at once for a vehicle that does not fly above the
    ground."""
    if not flies_terrain_frame(v):
        return True
    out, conn = run.out, v.link.conn
    if v.terrain is None:
        v.mark_out("refused before arming: its plan flies above the terrain but the scenario has no terrain "
                   "(terrain: dem:)", out)
        return False
    server = serve(v)
    params = read_params(conn, ["TERRAIN_ENABLE", "TERRAIN_SPACING"])
    if params.get("TERRAIN_ENABLE", 0.0) < 1:
        said = "is 0" if "TERRAIN_ENABLE" in params else "is not a parameter it has"
        v.mark_out(f"refused before arming: its mission flies above the terrain (frame 10) but TERRAIN_ENABLE {said}: "
                   "ArduPilot would fly those altitudes above home; set TERRAIN_ENABLE 1", out)
        return False
    spacing = params.get("TERRAIN_SPACING", 100.0)
    points = needed_points(run, v, spacing)
    print(f"{v.id}: terrain: serving the elevation model (TERRAIN_SPACING {spacing:g} m); waiting for the ground at "
          f"{len(points)} points (its waypoints and round them)", file=out)
    stalled, expired = _deadline(v, run.options, TERRAIN_TIMEOUT_S), _deadline(v, run.options, TERRAIN_MAX_S)
    asked, said, last, progress = None, 0.0, None, None
    while not stalled() and not expired():
        covered = [p for p in points if getattr(server.checked.get(p), "spacing", 0)]
        todo = [p for p in points if p not in covered]
        report = server.report
        if not todo and report is not None and report.pending == 0 and report.loaded > 0:
            print(f"{v.id}: terrain loaded: {report.loaded} grids of 4 x 4 points, none pending, all {len(points)} "
                  f"points covered ({server.sent} TERRAIN_DATA sent)", file=out)
            return True
        if (len(covered), getattr(report, "loaded", 0)) != progress:
            progress, stalled = (len(covered), getattr(report, "loaded", 0)), _deadline(v, run.options,
                                                                                         TERRAIN_TIMEOUT_S)
        # its clock, s (until heard: the wall clock, a check a second)
        now = v.link.clock_ms / 1000.0 if v.link.clock_ms is not None else time.monotonic() * CHECK_EVERY_S
        if asked is None or now - asked >= CHECK_EVERY_S:
            blocks = list(dict.fromkeys(block_of(*p, spacing) for p in todo))[:CHECK_BLOCKS]
            for lat, lon in (p for p in todo if block_of(*p, spacing) in blocks):
                ml.terrain_check(conn, lat, lon)
            asked = now
        state = (report.pending, report.loaded, len(covered)) if report is not None else None
        if state != last and time.monotonic() - said >= PROGRESS_EVERY_S:
            pending = "nothing reported yet" if report is None else \
                f"{report.loaded} grids loaded, {report.pending} pending"
            print(f"{v.id}: terrain: {pending}, {len(covered)} of {len(points)} points covered", file=out)
            said, last = time.monotonic(), state
        ml.wait_for(conn, ["TERRAIN_REPORT"], 0.2)
    report = server.report
    todo = [p for p in points if not getattr(server.checked.get(p), "spacing", 0)]
    pending = "no TERRAIN_REPORT heard" if report is None else f"{report.pending} grids of 4 x 4 pending"
    where = ""
    if server.missing:
        lat, lon = next(iter(server.missing.values()))
        where = (f"; the elevation model has no height at {lat:.5f}, {lon:.5f} ({len(server.missing)} grids asked "
                 "for cannot be sent: it must cover the vehicle's terrain blocks round its position and its waypoints)")
    why = f"after {TERRAIN_MAX_S:g} s" if expired() else f"nothing new loaded for {TERRAIN_TIMEOUT_S:g} s"
    v.mark_out(f"refused before arming: terrain incomplete, {why} ({pending}, {len(todo)} of {len(points)} "
               f"points without ground){where}", out)
    return False


def block_of(lat_e7: int, lon_e7: int, spacing: float) -> tuple[int, int, int, int]:
    """The block of ArduPilot's terrain database holding the point ``lat_e7, lon_e7`` (1e-7 degrees) at
    ``spacing`` m (``calculate_grid_info``): its whole degree (1e-7 degrees) and its indices north and east."""
    ref_lat, ref_lon = _degree(lat_e7), _degree(lon_e7)
    north, east = _distance_ne(ref_lat, ref_lon, lat_e7, lon_e7)
    spacing = max(float(spacing), 1.0)
    return (ref_lat, ref_lon, int(north // spacing) // (GRID_SIZE * (BLOCK_MUL_X - 1)),
            int(east // spacing) // (GRID_SIZE * (BLOCK_MUL_Y - 1)))


def _deadline(v, options, seconds: float):
    """Whether ``seconds`` of ``v``'s clock have passed since now (bounded in wall time too: ten times the
    expected wall time, at least a minute, as :class:`mission.fly.preflight.VehicleClock`, which imports this
    module)."""
    link, start = v.link, [v.link.clock_ms]
    wall_end = time.monotonic() + max(10 * seconds / max(options.speedup, 1e-9), 60.0)

    def expired() -> bool:
        if start[0] is None:
            start[0] = link.clock_ms
        if start[0] is not None and link.clock_ms is not None and link.clock_ms - start[0] > 1000 * seconds:
            return True
        return time.monotonic() > wall_end

    return expired
