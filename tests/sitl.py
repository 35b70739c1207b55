"""SITL instances for the flight tests (started by :mod:`bench.sitl`): ArduCopter from ``MISSION_SITL``,
ArduPlane (a fixed wing, or a QuadPlane VTOL) from ``MISSION_SITL_PLANE``; the binaries come only from there."""

from __future__ import annotations

import os
import socket
import struct
import threading
import time

import pytest

from bench.sitl import SPEEDUP, Instance, free_instance_numbers, remove, start, started

__all__ = ["SPEEDUP", "Instance", "free_instance_numbers", "remove", "start", "started", "sitl_binary", "standing",
           "ResettingProxy", "ENV", "ENV_PLANE"]

ENV = "MISSION_SITL"
ENV_PLANE = "MISSION_SITL_PLANE"


def sitl_binary(env: str = ENV) -> str:
    """The SITL binary named by ``env`` (``MISSION_SITL``: ArduCopter; ``MISSION_SITL_PLANE``: ArduPlane), or
    skip the test naming the variable."""
    path = os.environ.get(env)
    what = "ArduPlane" if env == ENV_PLANE else "ArduCopter"
    if not path:
        pytest.skip(f"{env} is not set (the path of an {what} SITL binary; .ci/run sets it)")
    if not os.access(path, os.X_OK):
        pytest.fail(f"{env}={path} is not an executable file")
    return path


def standing(instance: Instance, speedup: int, timeout_s: float = 30.0) -> bool:
    """Whether ``instance`` answers on its MAVLink port disarmed (landed after an earlier flight, or never
    flown); if so its simulated clock is set to run ``speedup`` times the wall clock (``SIM_SPEEDUP``) and it is
    put in mode 0 (:func:`_in_mode_zero`). (A fresh instance starts its clock at this first connection.)"""
    from pymavlink import mavutil

    if instance.process.poll() is not None:
        return False
    link = mavutil.mavlink_connection(instance.url, source_system=250)
    try:
        heartbeat = link.wait_heartbeat(timeout=timeout_s)
        if heartbeat is None or heartbeat.base_mode & mavutil.mavlink.MAV_MODE_FLAG_SAFETY_ARMED:
            return False
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            link.mav.param_set_send(link.target_system, link.target_component, b"SIM_SPEEDUP", float(speedup),
                                    mavutil.mavlink.MAV_PARAM_TYPE_REAL32)
            value = link.recv_match(type="PARAM_VALUE", blocking=True, timeout=1.0)
            if value is not None and value.param_id == "SIM_SPEEDUP" and value.param_value == speedup:
                instance.speedup = speedup
                return _in_mode_zero(link, deadline)
        return False
    finally:
        link.close()


def _in_mode_zero(link, deadline: float) -> bool:
    """Put the vehicle in custom mode 0 (ArduCopter's STABILIZE, ArduPlane's MANUAL), as a pilot leaves it
    between flights: one left in AUTO after a flight whose upload was cut (its mission cleared) fails its pre-arm
    checks ("Mode requires mission") in the next test."""
    while time.monotonic() < deadline:
        link.mav.set_mode_send(link.target_system, 1, 0)  # MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, custom mode 0
        beat = link.recv_match(type="HEARTBEAT", blocking=True, timeout=1.0)
        if beat is not None and beat.get_srcComponent() == 1 and beat.custom_mode == 0:
            return True
    return False


class ResettingProxy:
    """A TCP relay between ``fly`` and a vehicle's MAVLink port (``target``: ``tcp:HOST:PORT``) that can reset
    ``fly``'s side (``reset()``: the socket closed with SO_LINGER 0, so the next read there raises
    ``ConnectionResetError``), as a vehicle's end does when it is killed with data unread or a router drops it.
    ``url`` is what ``fly`` connects to; one connection at a time. With ``reset_on`` (a MAVLink message id) it
    resets instead of passing on the ``nth`` (default the first) MAVLink 2 message of that id ``fly`` sends (44:
    ``MISSION_COUNT``, the start of an upload; the second is an amendment's in flight); ``fired`` says whether it
    did, and ``on_fire()`` is called as it does (the vehicle's SITL killed with it)."""

    def __init__(self, target: str, reset_on: int | None = None, nth: int = 1, on_fire=None):
        _, host, port = target.split(":")
        self.target, self.reset_on, self.nth, self.seen, self.fired = (host, int(port)), reset_on, nth, 0, False
        self.on_fire = on_fire
        self.server = socket.create_server(("127.0.0.1", 0))
        self.url = f"tcp:127.0.0.1:{self.server.getsockname()[1]}"
        self.client = None
        threading.Thread(target=self._serve, daemon=True).start()

    def _serve(self) -> None:
        try:
            self.client, _ = self.server.accept()
        except OSError:
            return
        vehicle = socket.create_connection(self.target)
        for a, b in ((self.client, vehicle), (vehicle, self.client)):
            threading.Thread(target=self._pump, args=(a, b), daemon=True).start()

    def _sends(self, data: bytes, msg_id: int) -> bool:
        """Whether ``data`` holds a MAVLink 2 frame (0xFD, len, flags, flags, seq, sys, comp, id x3) of ``msg_id``."""
        return any(data[k] == 0xFD and int.from_bytes(data[k + 7:k + 10], "little") == msg_id
                   for k in range(len(data) - 9))

    def _pump(self, a: socket.socket, b: socket.socket) -> None:
        try:
            while data := a.recv(65536):
                if self.reset_on is not None and a is self.client and self._sends(data, self.reset_on):
                    self.seen += 1
                    if self.seen >= self.nth:
                        self.fired = True
                        self.reset()
                        if self.on_fire is not None:
                            self.on_fire()
                        break
                b.sendall(data)
        except (OSError, AttributeError):
            pass
        for s in (a, b):
            try:
                s.close()
            except OSError:
                pass

    def reset(self) -> None:
        client, self.client = self.client, None
        if client is not None:
            try:
                client.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
                # wakes the relay's read of it, which then closes it: a socket another thread reads is only
                # released (and the reset sent) once that read returns
                client.shutdown(socket.SHUT_RD)
            except OSError:  # closed already (fly hung up)
                pass
            client.close()

    def close(self) -> None:
        self.reset()
        self.server.close()
