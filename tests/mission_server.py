"""The vehicle's side of the MAVLink mission protocol, in memory, for the fake autopilots of the tests."""

from __future__ import annotations


class MissionServer:
    """Answers ``mission_*_send`` calls as ArduPilot's mission protocol does (``MISSION_REQUEST_INT`` per item,
    ``MISSION_ACK``, an item it did not ask for refused with ``MAV_MISSION_INVALID_SEQUENCE`` and asked for
    again), keeping the mission in ``stored`` as rows ``(seq, 0, frame, command, (p1..p4), lat, lon, alt)`` and
    the fence (mission type 1) apart in ``fence``; and parameters (``param_set_send``, ``param_request_read_send``
    answered with ``PARAM_VALUE``) in ``params``.

    A subclass gives ``_say(kind, **fields)`` (queue a message to the ground station) and may override
    ``_request(seq)``, ``_row(...)`` (what an item is stored as) and ``_stored()`` (after the last mission item)."""

    stored: list
    fence: list = []
    params: dict = {}
    _type: int = 0

    def _request(self, seq: int) -> None:
        self._say("MISSION_REQUEST_INT", seq=seq, mission_type=self._type)

    def _row(self, seq, frame, command, params, x, y, z) -> tuple:
        return (seq, 0, frame, command, params, x / 1e7, y / 1e7, z)

    def _stored(self) -> None:
        pass

    def mission_clear_all_send(self, ts, tc, mission_type=0):
        if mission_type == 1:
            self.fence = []
        else:
            self.stored = []
        self._say("MISSION_ACK", type=0, mission_type=mission_type)

    def mission_count_send(self, ts, tc, count, mission_type=0):
        self.count, self.pending, self.expect, self._type = count, [None] * count, 0, mission_type
        self._request(0)

    def mission_item_int_send(self, ts, tc, seq, frame, command, current, auto, p1, p2, p3, p4, x, y, z, mtype=0):
        if seq != self.expect:
            self._say("MISSION_ACK", type=13, mission_type=self._type)
            self._say("MISSION_REQUEST_INT", seq=self.expect, mission_type=self._type)
            return
        self.pending[seq] = self._row(seq, frame, command, (p1, p2, p3, p4), x, y, z)
        self.expect = seq + 1
        if seq + 1 < self.count:
            self._request(seq + 1)
        elif self._type == 1:
            self.fence = list(self.pending)
            self._say("MISSION_ACK", type=0, mission_type=1)
        else:
            self.stored = list(self.pending)
            self._stored()
            self._say("MISSION_ACK", type=0, mission_type=0)

    def mission_request_list_send(self, ts, tc, mission_type=0):
        rows = self.fence if mission_type == 1 else self.stored
        self._say("MISSION_COUNT", count=len(rows), mission_type=mission_type)

    def mission_request_int_send(self, ts, tc, seq, mission_type=0):
        r = (self.fence if mission_type == 1 else self.stored)[seq]
        self._say("MISSION_ITEM_INT", seq=r[0], current=0, frame=r[2], command=r[3], param1=r[4][0],
                  param2=r[4][1], param3=r[4][2], param4=r[4][3], x=round(r[5] * 1e7), y=round(r[6] * 1e7),
                  z=r[7], mission_type=mission_type)

    def mission_ack_send(self, ts, tc, type, mission_type=0):
        pass

    def param_set_send(self, ts, tc, name, value, kind=9):
        name = name.decode() if isinstance(name, bytes) else name
        self.params = {**self.params, name: float(value)}
        self._say("PARAM_VALUE", param_id=name, param_value=float(value), param_type=kind, param_count=0,
                  param_index=-1)

    def param_request_read_send(self, ts, tc, name, index=-1):
        name = name.decode() if isinstance(name, bytes) else name
        if name in self.params:
            self._say("PARAM_VALUE", param_id=name, param_value=self.params[name], param_type=9, param_count=0,
                      param_index=-1)
