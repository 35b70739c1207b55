"""Start and stop ArduPilot SITL autopilots (the real flight code on a physics model, speaking MAVLink on TCP):
ArduCopter quadcopters and ArduPlane fixed wings and QuadPlanes, each in its own folder on free ports, for the
flights of ``bench sitl`` and of the tests. The binaries are given by path; nothing here finds them."""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import socket
import subprocess
import tempfile
import time
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

#: the simulated clock's speed-up, unless told
SPEEDUP = 100
#: the physics model's steps per simulated second of a quadcopter (``--rate``; the copter model's default is
#: 1200): the autopilot and its parameters stay as shipped, but a SITL costs about a sixth less CPU. ArduCopter
#: refuses to arm below 1.8 times its 400 Hz loop ("PreArm: Gyro 0 rate 400Hz < loop ratex1.8"). Measured on
#: the three-copter flight, each vehicle landed within 3 s of its time at the default rate (the runs of one rate
#: differ by as much).
FRAME_RATE_HZ = 800
#: the SITL airframe of each of the scenario's airframes (``--model``)
MODELS = {"multirotor": "+", "fixed_wing": "plane", "vtol": "quadplane"}


#: the height, m, under which the SITL wind of :func:`wind_params` dies down to calm at the ground
WIND_GROUND_LAYER_M = 5.0


def wind_params(speed: float, from_deg: float, ground_layer: float = WIND_GROUND_LAYER_M) -> dict:
    """The SITL parameters of a steady wind of ``speed`` m/s blowing from ``from_deg`` degrees clockwise from
    north (the meteorological convention, the scenario's ``wind: {speed, from}``), without gusts, the same at every
    height from ``ground_layer`` m up and calm at the ground.

    ArduPilot's physics model takes ``SIM_WIND_DIR`` as the direction the wind comes from (libraries/SITL/SITL.cpp:
    "Direction simulated wind is coming from", true degrees; SIM_Aircraft.cpp's ``update_wind`` builds the NED
    vector (cos, sin) of it times ``SIM_WIND_SPD`` and negates it into the air's velocity, so the air moves
    towards ``SIM_WIND_DIR + 180``). ``SIM_WIND_T`` (libraries/AP_HAL_SITL/SITL_State.cpp) is the profile over the
    barometric height: 1 (``WIND_TYPE_NO_LIMIT``) the same speed at every height, 0 (``WIND_TYPE_SQRT``) the
    speed times ``sqrt(height / SIM_WIND_T_ALT)`` under ``SIM_WIND_T_ALT``, 2 the speed plus ``(height -
    SIM_WIND_T_ALT) * SIM_WIND_T_COEF``. A copter standing in a wind does not see itself landed (measured: two
    ArduCopter SITLs stood armed on the ground in AUTO for over 5000 s after their RTL with ``SIM_WIND_T`` 1 at
    8 m/s; presumably its accelerometers feel the drag), so the wind is the sqrt profile under ``ground_layer`` m
    (the full wind from there up: every transit and sweep line) unless ``ground_layer`` is 0 (``SIM_WIND_T`` 1).
    ``SIM_WIND_TURB`` 0: no random variation; ``SIM_WIND_DIR_Z`` 0: a level wind (90 would be a pure updraft)."""
    params = {"SIM_WIND_SPD": float(speed), "SIM_WIND_DIR": float(from_deg) % 360.0, "SIM_WIND_TURB": 0,
              "SIM_WIND_DIR_Z": 0}
    if ground_layer > 0:
        return {**params, "SIM_WIND_T": 0, "SIM_WIND_T_ALT": float(ground_layer)}
    return {**params, "SIM_WIND_T": 1}


@dataclass
class Instance:
    """A running SITL vehicle: its process, folder and MAVLink URL, the speed-up it runs at and whether it
    has been handed to a flight (``flown``)."""

    process: subprocess.Popen
    folder: Path
    number: int
    speedup: int = SPEEDUP
    flown: bool = False

    @property
    def url(self) -> str:
        return f"tcp:127.0.0.1:{5760 + 10 * self.number}"

    def stop(self) -> None:
        self._signal(signal.SIGKILL)
        self.process.wait(10)

    def pause(self) -> None:
        """Freeze it (SIGSTOP): it costs no CPU and its clock stands still until :meth:`resume`."""
        self._signal(signal.SIGSTOP)

    def resume(self) -> None:
        self._signal(signal.SIGCONT)

    def _signal(self, number: int) -> None:
        """Send its process group ``number``, unless it has died (killed by another thread a moment before, its
        group gone though not yet reaped)."""
        if self.process.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(self.process.pid, number)


def _port_free(port: int) -> bool:
    with socket.socket() as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            s.bind(("127.0.0.1", port))
        except OSError:
            return False
    return True


def free_instance_numbers(count: int, first: int | None = None) -> list[int]:
    """``count`` instance numbers whose TCP ports (5760 + 10 N .. + 3) are free (other developers fly too).
    Each pytest-xdist worker searches its own range (gw0 from 20, gw1 from 50, ...): two workers starting
    vehicles at once would otherwise both find the same ports free, and one test would talk to the other's
    vehicles."""
    if first is None:
        worker = os.environ.get("PYTEST_XDIST_WORKER", "gw0")
        first = 20 + 30 * int(worker.removeprefix("gw") or 0)
    numbers, n = [], first
    while len(numbers) < count and n < first + 30:
        if all(_port_free(5760 + 10 * n + k) for k in range(4)):
            numbers.append(n)
        n += 1
    return numbers


def start(binary: str, number: int, home: tuple[float, float, float], *, speedup: int = SPEEDUP,
          model: str = "+", params: dict | None = None, heading: float = 0.0) -> Instance:
    """Start instance ``number`` (``--sysid number + 1``) standing at ``home`` (lat, lon, alt m AMSL) in its own
    temporary folder; returns once its MAVLink port accepts connections. ``model``: ``+`` (ArduCopter's
    quadcopter, ``copter.parm``), ``plane`` or ``quadplane`` (ArduPlane, ``plane.parm`` or ``quadplane.parm``);
    ``params``: parameters set over those defaults, as an operator's own parameter file would; ``heading``: the
    way it points, degrees clockwise from north (a fixed wing on its runway)."""
    folder = Path(tempfile.mkdtemp(prefix=f"sitl-{number}-"))
    parms = [os.path.join(os.path.dirname(binary), "copter.parm" if model == "+" else f"{model}.parm")]
    if params:
        (folder / "own.parm").write_text("".join(f"{name} {value}\n" for name, value in params.items()))
        parms.append(str(folder / "own.parm"))
    command = [binary, "--model", model, "--speedup", str(speedup), "-w", "--defaults", ",".join(parms),
               "-I", str(number), "--sysid", str(number + 1),
               "--home", f"{home[0]:.7f},{home[1]:.7f},{home[2]:.2f},{heading:g}",
               *(["--rate", str(FRAME_RATE_HZ)] if model == "+" else [])]
    log = open(folder / "sitl.log", "wb")
    process = subprocess.Popen(command, cwd=folder, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    log.close()
    instance = Instance(process, folder, number, speedup)
    deadline = time.monotonic() + 30
    while _port_free(5760 + 10 * number):
        if process.poll() is not None or time.monotonic() > deadline:
            instance.stop()
            raise RuntimeError(f"SITL {number} did not start: {(folder / 'sitl.log').read_text()[-500:]}")
        time.sleep(0.1)
    return instance


@contextmanager
def started(binary: str, homes, *, speedup: int = SPEEDUP, models: list | None = None, params: dict | None = None,
            headings: list | None = None):
    """Instances standing at ``homes`` (lat, lon, alt m AMSL) on free instance numbers (of ``models``, default
    quadcopters; ``params`` over every one's defaults; pointing ``headings``, degrees, default north): the list,
    whose members (also any put in it meanwhile) are removed on leaving."""
    instances: list[Instance] = []
    models = models or ["+"] * len(homes)
    headings = headings or [0.0] * len(homes)
    try:
        for n, home, model, heading in zip(free_instance_numbers(len(homes)), homes, models, headings):
            instances.append(start(binary, n, home, speedup=speedup, model=model, params=params, heading=heading))
        yield instances
    finally:
        for instance in instances:
            remove(instance)


def remove(instance: Instance) -> None:
    instance.stop()
    shutil.rmtree(instance.folder, ignore_errors=True)
