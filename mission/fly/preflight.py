"""Before a vehicle may fly: a 3-D GPS fix, its autopilot's pre-arm checks passing, its home near the scenario's
base, waited for on the vehicle's own clock, an autopilot that flies the UAV's airframe as planned (a fixed
wing's or VTOL's ArduPlane parameters), and for a mission above the terrain the ground under it loaded
(:func:`mission.fly.terrain.ready`); a vehicle that fails is marked out with the reason."""

from __future__ import annotations

import math
import time

from mission.fly import link as ml
from mission.fly import terrain
from mission.fly.params import read_params
from mission.fly.vehicle import Phase, Vehicle
from mission.model.geodesy import geodesic_distance_m
from sim.items import Command

#: ``GPS_RAW_INT.fix_type`` of a 3-D fix
GPS_3D = 3
#: ``MAV_SYS_STATUS_PREARM_CHECK``: the health bit of the autopilot's pre-arm checks passing
PREARM_BIT = 1 << 28


def preflight(run, v: Vehicle) -> bool:
    """Check ``v`` before it may fly: GPS 3-D fix, pre-arm checks passing, home within the radius of the base
    (``run``: the executor's flight, its options, origin, scenario and output). Whether it passed: checked (a
    vehicle reconnected in its battery swap stays swapping); marked out with the reason otherwise."""
    options, link = run.options, v.link
    base_lat, base_lon, _ = (float(a) for a in run.origin.to_geodetic(*run.scenario.base, 0.0))
    clock = VehicleClock(v, options, options.preflight_timeout_s)
    asked = 0.0
    terrain.serve(v)  # its requests answered from now on, over the whole flight
    while not clock.expired():
        if time.monotonic() - asked > 1.0:
            ml.command(link.conn, ml.CMD_REQUEST_MESSAGE, ml.MSG_HOME_POSITION, timeout_s=0.3, retries=1)
            asked = time.monotonic()
        ml.wait_for(link.conn, ["SYS_STATUS"], 0.5)
        where = link.home if link.home is not None and (link.home[0] or link.home[1]) else None
        fixed = link.fix >= GPS_3D and link.position is not None and (link.position[0] or link.position[1])
        if where is None and fixed:
            where = link.position
        if where is not None:
            far = geodesic_distance_m(where[0], where[1], base_lat, base_lon)
            if far > options.home_radius_m:
                v.mark_out(f"refused before arming: home {far:.0f} m from the scenario's base (at most "
                           f"{options.home_radius_m:g} m, --home-radius)", run.out)
                return False
        if link.fix >= GPS_3D and where is not None and _prearm_ok(v):
            if not _airframe_ok(run, v) or not terrain.ready(run, v):
                return False
            if v.status is Phase.CONNECTED:
                v.move(Phase.CHECKED)
            return True
    missing = [what for what, ok in (("no 3-D GPS fix", link.fix >= GPS_3D),
                                     ("no home position", link.home is not None),
                                     ("pre-arm checks failing", _prearm_ok(v))) if not ok]
    said = f" (it says: {last_text(v)})" if link.texts else ""
    v.mark_out(f"refused before arming: {', '.join(missing)} after {options.preflight_timeout_s:g} s{said}", run.out)
    return False


#: how far a fixed wing may point off its planned take-off heading, degrees
RUNWAY_TOLERANCE_DEG = 15.0
#: the ArduPlane parameters the checks read, by what they hold: the current name first, then the legacy one and
#: the factor that turns its value into the current one's unit
PLANE_PARAMS = {"roll_limit": (("ROLL_LIMIT_DEG", 1.0), ("LIM_ROLL_CD", 0.01)),
                "airspeed_min": (("AIRSPEED_MIN", 1.0), ("ARSPD_FBW_MIN", 1.0)),
                "airspeed_max": (("AIRSPEED_MAX", 1.0), ("ARSPD_FBW_MAX", 1.0)),
                "q_enable": (("Q_ENABLE", 1.0),), "rtl_autoland": (("RTL_AUTOLAND", 1.0),),
                "l1_period": (("NAVL1_PERIOD", 1.0),), "wp_radius": (("WP_RADIUS", 1.0),),
                "land_disarm_delay": (("LAND_DISARMDELAY", 1.0),)}


def _airframe_ok(run, v: Vehicle) -> bool:
    """Whether ``v``'s autopilot flies its UAV's airframe as planned (:func:`airframe_problems`, on the ArduPlane
    parameters of a fixed wing or VTOL); marked out with every refusal otherwise, the warnings said."""
    params = plane_params(v.link.conn) if v.uav.fixed_wing and v.link.vehicle_type in ml.PLANE_TYPES else {}
    runway = (90.0 - math.degrees(v.mission.heading)) % 360.0
    refusals, warnings = airframe_problems(v.uav, v.link.vehicle_type, params, v.items, pointing=v.link.yaw,
                                           runway=runway)
    if v.uav.airframe == "fixed_wing" and v.link.yaw is None:
        warnings.append(f"its heading is unknown (no ATTITUDE heard): check that it points {runway:.0f} deg, its "
                        "planned take-off heading")
    for warning in warnings:
        print(f"{v.id}: warning: {warning}", file=run.out)
    if refusals:
        v.mark_out(f"refused before arming: {'; '.join(refusals)}", run.out)
        return False
    return True


def plane_params(conn) -> dict[str, float]:
    """:data:`PLANE_PARAMS` the vehicle has, by what they hold, in the current names' units (a legacy name read
    only where the current one is missing)."""
    values = {}
    for legacy in (0, 1):
        asked = {names[legacy][0]: (key, names[legacy][1]) for key, names in PLANE_PARAMS.items()
                 if key not in values and len(names) > legacy}
        if asked:
            got = read_params(conn, list(asked), timeout_s=3.0 if legacy == 0 else 2.0)
            values.update((asked[name][0], value * asked[name][1]) for name, value in got.items())
    return values


def airframe_problems(uav, vehicle_type: int | None, params: dict, items, *, pointing: float | None = None,
                      runway: float | None = None) -> tuple[list[str], list[str]]:
    """Why the autopilot (``vehicle_type``: its ``MAV_TYPE``; ``params``: :func:`plane_params`; ``pointing``:
    where its nose points, degrees clockwise from north) may not fly ``uav``'s mission ``items`` as planned,
    and what it will fly differently from the plan: (refusals, warnings), each a sentence. ``runway``: the
    heading, degrees, a fixed wing's take-off is planned along (it rolls and climbs out the way it points)."""
    kind = {"multirotor": "a multirotor", "fixed_wing": "a fixed wing", "vtol": "a VTOL"}[uav.airframe]
    if vehicle_type is None:
        return [], []
    plane = vehicle_type in ml.PLANE_TYPES
    if plane != uav.fixed_wing:
        flies = "ArduPlane (a fixed wing or VTOL)" if plane else "a multirotor"
        return [f"planned as {kind} but its autopilot flies {flies} (MAV_TYPE {vehicle_type})"], []
    if not plane:
        return [], []
    refusals, warnings = [], []
    hovers = params.get("q_enable", 0.0) >= 1
    if uav.airframe == "vtol" and not hovers:
        refusals.append("planned as a VTOL but Q_ENABLE is not 1 (a plane without lift motors cannot take off "
                        "vertically)")
    if uav.airframe == "fixed_wing" and hovers:
        refusals.append("planned as a fixed wing (runway take-off) but Q_ENABLE is 1: plan it as airframe: vtol")
    if any(i.command == Command.DO_LAND_START for i in items) and params.get("rtl_autoland", 1.0) == 0:
        refusals.append("RTL_AUTOLAND is 0: ArduPlane does not arm a mission holding DO_LAND_START without it; set "
                        "it to 2 (an RTL then flies the planned landing)")
    runway_takeoff = any(i.command == Command.NAV_TAKEOFF for i in items)
    if uav.airframe == "fixed_wing" and runway_takeoff and pointing is not None and runway is not None:
        off = abs((pointing - runway + 180.0) % 360.0 - 180.0)
        if off > RUNWAY_TOLERANCE_DEG:
            refusals.append(f"it points {pointing:.0f} deg, its take-off is planned along {runway:.0f} deg "
                            f"(landing_heading): it would roll and climb out {off:.0f} deg off; line it up on its "
                            "runway")
    speeds = [float(i.params[1]) for i in items if i.command == Command.DO_CHANGE_SPEED]
    if speeds and "airspeed_min" in params and min(speeds) < params["airspeed_min"] - 1e-6:
        refusals.append(f"its AIRSPEED_MIN {params['airspeed_min']:g} m/s is above the plan's slowest airspeed "
                        f"{min(speeds):g} m/s")
    if speeds and "airspeed_max" in params and max(speeds) > params["airspeed_max"] + 1e-6:
        refusals.append(f"its AIRSPEED_MAX {params['airspeed_max']:g} m/s is below the plan's fastest airspeed "
                        f"{max(speeds):g} m/s")
    wing = uav.wing
    if "roll_limit" in params and params["roll_limit"] < wing.max_bank:
        refusals.append(f"its roll limit {params['roll_limit']:g} deg is below the plan's max_bank "
                        f"{wing.max_bank:g} deg: it could not fly the planned turns")
    guidance = [("l1_period", "NAVL1_PERIOD", wing.l1_period), ("wp_radius", "WP_RADIUS", wing.wp_radius)]
    if uav.airframe == "fixed_wing":
        guidance.append(("land_disarm_delay", "LAND_DISARMDELAY", wing.land_disarm_delay))
    for key, name, planned in guidance:
        if key in params and abs(params[key] - planned) > 1e-3 * max(planned, 1.0):
            warnings.append(f"its {name} is {params[key]:g}, the plan's simulator assumed {planned:g} (sim: "
                            f"{key}): its turns and times will differ from the predicted ones")
    return refusals, warnings


def last_text(v: Vehicle) -> str:
    """The vehicle's last ``PreArm:`` / ``Arm:`` status text, else its last one."""
    return next((t for t in reversed(v.link.prearm) if t), v.link.texts[-1] if v.link.texts else "")


def _prearm_ok(v: Vehicle) -> bool:
    return bool(v.link.health is not None and v.link.health & PREARM_BIT)


class VehicleClock:
    """A wait of ``seconds`` on the vehicle's own clock (``time_boot_ms``), bounded in wall time too (a clock
    that stops, a machine that cannot keep up with the speed-up: ten times the expected wall time, at least a
    minute)."""

    def __init__(self, v: Vehicle, options, seconds: float):
        self.link, self.seconds = v.link, seconds
        self.start_ms = v.link.clock_ms
        self.wall_end = time.monotonic() + max(10 * seconds / max(options.speedup, 1e-9), 60.0)

    def expired(self) -> bool:
        if self.start_ms is None:
            self.start_ms = self.link.clock_ms
        if self.start_ms is not None and self.link.clock_ms is not None \
                and self.link.clock_ms - self.start_ms > 1000 * self.seconds:
            return True
        return time.monotonic() > self.wall_end
