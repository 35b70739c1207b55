"""The MAVLink mission protocol and vehicle URLs, against a fake autopilot (no SITL needed)."""

from __future__ import annotations

from collections import deque
from types import SimpleNamespace

import pytest
from mission_server import MissionServer

from mission.fly import link as ml


class Message(SimpleNamespace):
    def get_type(self):
        return self.kind

    def get_srcSystem(self):
        return 1

    def get_srcComponent(self):
        return 1


class FakeAutopilot(MissionServer):
    """A mission server (:class:`mission_server.MissionServer`) speaking to the code under test, in memory.

    ``drop_items`` item sequence numbers whose first MISSION_ITEM_INT is lost; ``reject`` ``(seq, code)``: the
    item answered with a MISSION_ACK of that code; ``mangle`` seq whose latitude it stores 1e-5 deg off."""

    def __init__(self, drop_items=(), reject=None, mangle=None, repeat_requests=()):
        self.target_system, self.target_component = 1, 1
        self.mav, self.queue, self.stored, self.expect = self, deque(), [], 0
        self.drop, self.reject, self.mangle = set(drop_items), reject, mangle
        self.repeat = set(repeat_requests)  # seqs it requests twice, as ArduPilot does when an answer is slow
        self.received = []

    def _request(self, seq):
        self._say("MISSION_REQUEST_INT", seq=seq, mission_type=0)
        if seq in self.repeat:
            self.repeat.discard(seq)
            self._say("MISSION_REQUEST_INT", seq=seq, mission_type=0)

    def _say(self, kind, **fields):
        self.queue.append(Message(kind=kind, **fields))

    def recv_match(self, type=None, blocking=False, timeout=None):
        while self.queue:
            msg = self.queue.popleft()
            if type is None or msg.kind in type:
                return msg
        return None

    def mission_item_int_send(self, ts, tc, seq, frame, command, current, auto, p1, p2, p3, p4, x, y, z, mtype=0):
        self.received.append(seq)
        if seq in self.drop:
            self.drop.discard(seq)
            return
        if self.reject and seq == self.reject[0]:
            self._say("MISSION_ACK", type=self.reject[1], mission_type=0)
            return
        x = x + 100 if seq == self.mangle else x
        super().mission_item_int_send(ts, tc, seq, frame, command, current, auto, p1, p2, p3, p4, x, y, z, mtype)


ROWS = [(0, 1, 0, 16, (0.0, 0.0, 0.0, 0.0), 46.4925, 6.734, 520.0),
        (1, 0, 3, 22, (0.0, 0.0, 0.0, 0.0), 0.0, 0.0, 30.0),
        (2, 0, 3, 178, (1.0, 10.0, -1.0, 0.0), 0.0, 0.0, 0.0),
        (3, 0, 3, 16, (0.0, 0.0, 0.0, 0.0), 46.4935, 6.7355, 30.0),
        (4, 0, 3, 20, (0.0, 0.0, 0.0, 0.0), 0.0, 0.0, 0.0)]


def test_upload_then_download_gives_the_same_mission():
    """A mission uploaded item by item and downloaded back compares equal, item for item."""
    fake = FakeAutopilot()
    ml.upload_mission(fake, ROWS, timeout_s=0.01)
    back = ml.download_mission(fake, timeout_s=0.01)
    assert [r[3] for r in back] == [r[3] for r in ROWS]
    assert ml.compare_missions(ROWS, back) == []


def test_lost_item_is_sent_again():
    """When an item is lost on the link, the uploader re-sends it after the timeout and the upload completes."""
    fake = FakeAutopilot(drop_items={2})
    ml.upload_mission(fake, ROWS, timeout_s=0.01)
    assert fake.received.count(2) == 2
    assert len(fake.stored) == len(ROWS)


def test_a_repeated_request_answered_twice_does_not_fail_the_upload():
    """An autopilot that repeats a request (its own timeout on a slow link) gets that item twice and refuses the
    duplicate with MAV_MISSION_INVALID_SEQUENCE, keeping the transfer open (ArduPilot's
    libraries/GCS_MAVLink/MissionItemProtocol.cpp, handle_mission_item: ``if (cmd.seq != request_i)
    send_mission_ack(msg, MAV_MISSION_INVALID_SEQUENCE); return;``): the upload goes on with the item it asks
    for next and the vehicle ends with the whole mission."""
    fake = FakeAutopilot(repeat_requests={1, 3})
    ml.upload_mission(fake, ROWS, timeout_s=0.01)
    assert fake.stored == [(r[0], 0, *r[2:]) for r in ROWS]
    assert fake.received.count(1) >= 2 and fake.received.count(3) >= 2


def test_rejected_upload_reports_the_ack_code():
    """An autopilot that answers an item with a MISSION_ACK error stops the upload with that code named."""
    fake = FakeAutopilot(reject=(3, 10))
    with pytest.raises(ml.UploadRejected) as info:
        ml.upload_mission(fake, ROWS, timeout_s=0.01)
    assert info.value.code == 10
    assert "MAV_MISSION_INVALID_PARAM5_X" in str(info.value)


def test_silent_autopilot_is_a_link_error():
    """An autopilot that never answers the count ends the upload with a LinkError after the retries."""
    fake = FakeAutopilot()
    fake.mission_count_send = lambda *a: None
    with pytest.raises(ml.LinkError, match="stalled"):
        ml.upload_mission(fake, ROWS, timeout_s=0.01, retries=2)


def test_verification_finds_a_moved_waypoint():
    """A waypoint stored elsewhere than sent is reported by the item-by-item comparison."""
    fake = FakeAutopilot(mangle=3)
    ml.upload_mission(fake, ROWS, timeout_s=0.01)
    problems = ml.compare_missions(ROWS, ml.download_mission(fake, timeout_s=0.01))
    assert len(problems) == 1 and problems[0].startswith("item 3: at")


@pytest.mark.parametrize("url", ["tcp:127.0.0.1:5760", "udpin:0.0.0.0:14550", "/dev/ttyUSB0,57600", "/dev/ttyACM0"])
def test_good_urls_are_accepted(url):
    """pymavlink's usual vehicle URLs parse; a serial device without a rate gets 57600 baud."""
    endpoint = ml.parse_endpoint(url)
    assert endpoint.url == url
    if url.startswith("/dev/"):
        assert endpoint.baud == 57600 and "," not in endpoint.device


@pytest.mark.parametrize("url, reason", [("tcp:127.0.0.1:99999", "port"), ("http://x", "expected"),
                                         ("tcp::5760", "needs a host"), ("/dev/ttyUSB0,1234", "baud")])
def test_bad_urls_are_refused(url, reason):
    """Malformed vehicle URLs are refused with the reason."""
    with pytest.raises(ValueError, match=reason):
        ml.parse_endpoint(url)


def test_a_serial_vehicle_that_is_not_plugged_in_is_a_link_error():
    """A serial URL (a telemetry radio, as the README gives it) whose device is missing is a LinkError naming the
    URL: pyserial is installed with the tool (without it, once, a ModuleNotFoundError traceback)."""
    with pytest.raises(ml.LinkError, match=r"/dev/ttyUSB-none,57600: cannot connect \(could not open port"):
        ml.connect(ml.parse_endpoint("/dev/ttyUSB-none,57600"), timeout_s=0.1)


def test_a_tcp_vehicle_that_closes_its_connection_is_noted_quietly(capsys):
    """A vehicle on TCP that sends its heartbeat and then closes the socket: ``connect`` succeeds, reads after the
    close return nothing without pymavlink's 'EOF on TCP socket' line on every read, and the connection says the
    peer closed it (what ``fly`` reports as a lost link at once, instead of waiting out the link timeout)."""
    import socket
    import threading

    from pymavlink.dialects.v20 import ardupilotmega as mavlink

    server = socket.create_server(("127.0.0.1", 0))
    port = server.getsockname()[1]

    def vehicle():
        peer, _ = server.accept()
        mav = mavlink.MAVLink(None, srcSystem=1, srcComponent=1)
        peer.sendall(mav.heartbeat_encode(2, 3, 0, 0, 0).pack(mav))
        peer.close()

    thread = threading.Thread(target=vehicle)
    thread.start()
    try:
        conn = ml.connect(ml.parse_endpoint(f"tcp:127.0.0.1:{port}"), timeout_s=5.0)
        thread.join()
        assert conn.target_system == 1 and not conn.peer_closed
        for _ in range(20):
            assert conn.recv_match(blocking=False) is None
        assert conn.peer_closed
        conn.close()
    finally:
        server.close()
    assert "EOF" not in capsys.readouterr().out


class FailingAutopilot(FakeAutopilot):
    """A FakeAutopilot whose transport raises ``error`` on every send (``on="send"``) or receive."""

    def __init__(self, error: OSError, on: str):
        super().__init__()
        self.error, self.on = error, on

    def mission_count_send(self, *args):
        if self.on == "send":
            raise self.error
        super().mission_count_send(*args)

    def terrain_check_send(self, *args):
        if self.on == "send":
            raise self.error

    def recv_match(self, type=None, blocking=False, timeout=None):
        if self.on == "receive":
            raise self.error
        return super().recv_match(type, blocking, timeout)


@pytest.mark.parametrize("error", [ConnectionResetError(104, "Connection reset by peer"),
                                   BrokenPipeError(32, "Broken pipe"), OSError(5, "Input/output error")])
@pytest.mark.parametrize("on", ["send", "receive"])
def test_a_failing_transport_is_a_lost_link_never_an_os_error(error, on):
    """Every link operation turns the transport's ``OSError`` (a reset or closed TCP connection, a broken pipe, an
    unplugged serial device), on a send or a receive, into :class:`LinkLost` (a ``LinkError``) saying what the
    system said: an upload, a read of what arrived, a wait for a message, the terrain check fly sends while it
    serves terrain (before it was guarded, an unplugged serial device there ended ``fly`` as a bug)."""
    rows = [(0, 0, 0, 16, (0, 0, 0, 0), 46.0, 6.0, 0.0), (1, 0, 3, 16, (0, 0, 0, 0), 46.001, 6.001, 30.0)]
    operations = [(lambda c: ml.upload_mission(c, rows, clear=False, timeout_s=0.01), "send receive"),
                  (lambda c: ml.upload_verified(c, rows, clear=False), "send receive"),
                  (lambda c: ml.drain(c), "receive"), (lambda c: ml.wait_for(c, ["HEARTBEAT"], 0.01), "receive"),
                  (lambda c: ml.terrain_check(c, 468120000, 69430000), "send")]
    for operation, does in operations:
        if on not in does.split():
            continue
        with pytest.raises(ml.LinkLost) as lost:
            operation(FailingAutopilot(error, on))
        assert str(lost.value) == error.strerror and isinstance(lost.value, ml.LinkError)


def test_a_connection_its_vehicle_closed_is_a_lost_link_for_every_wait():
    """Once pymavlink saw the TCP peer close (``peer_closed``; its sends then fail silently), a wait for a message
    or a read raises :class:`LinkLost` at once instead of waiting out the retries."""
    conn = FakeAutopilot()
    conn.peer_closed = True
    with pytest.raises(ml.LinkLost, match="closed the connection"):
        ml.upload_mission(conn, [(0, 0, 0, 16, (0, 0, 0, 0), 46.0, 6.0, 0.0)], clear=False, timeout_s=5.0)
    with pytest.raises(ml.LinkLost, match="closed the connection"):
        ml.drain(conn)


def test_a_tcp_vehicle_that_resets_before_its_heartbeat_is_a_link_error():
    """A TCP endpoint that accepts and resets the connection (SO_LINGER 0) before any heartbeat: ``connect``
    raises a ``LinkError`` naming the URL and the reset (what ``fly`` reports as that vehicle's missing link),
    never the ``ConnectionResetError`` itself."""
    import socket
    import struct
    import threading

    server = socket.create_server(("127.0.0.1", 0))
    port = server.getsockname()[1]

    def vehicle():
        peer, _ = server.accept()
        peer.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
        peer.close()

    thread = threading.Thread(target=vehicle)
    thread.start()
    try:
        with pytest.raises(ml.LinkError, match=f"tcp:127.0.0.1:{port}: link lost before a heartbeat "
                                               r"\(Connection reset by peer\)"):
            ml.connect(ml.parse_endpoint(f"tcp:127.0.0.1:{port}"), timeout_s=5.0)
    finally:
        thread.join()
        server.close()


class LoggingAutopilot(FakeAutopilot):
    """A FakeAutopilot that, as pymavlink does inside its receive, writes every message it hands out to its
    ``logfile`` (70 kB each: past any write buffer at once)."""

    message_hooks: list = []

    def request_data_stream_send(self, *args):
        pass

    def message_interval_send(self, *args):
        pass

    def command_long_send(self, ts, tc, command, *args):
        self._say("COMMAND_ACK", command=command, result=0)

    def recv_match(self, type=None, blocking=False, timeout=None):
        msg = super().recv_match(type, blocking, timeout)
        if msg is not None and getattr(self, "logfile", None):
            self.logfile.write(b"\0" * 70_000)
        return msg


def test_a_telemetry_log_that_cannot_be_written_stops_and_never_loses_the_link():
    """The ``.tlog`` on a full disk (``/dev/full``: every write fails with ENOSPC): reading the vehicle goes on
    (no :class:`LinkLost`, before: the write's OSError inside pymavlink's receive was taken for the link's and a
    healthy vehicle was marked out), the log stops, and the failure is reported once, naming the file and the
    cause."""
    conn, failures = LoggingAutopilot(), []
    ml.listen(conn, lambda c, m: None, tlog="/dev/full", on_tlog_failure=lambda path, why: failures.append((path, why)))
    for _ in range(3):
        conn._say("HEARTBEAT")
    ml.drain(conn)
    assert failures == [("/dev/full", "No space left on device")]
    assert conn.queue == deque()  # every message was read
    conn.logfile.close()  # closing a stopped log raises nothing either


def test_a_telemetry_log_that_cannot_be_opened_is_said_and_the_link_kept(tmp_path):
    """A ``.tlog`` in a folder the tool cannot write (here: a path under a file) fails to open: that is reported
    once, naming the file, and listening goes on (before, the OSError of the open was taken for the link's)."""
    conn, failures = LoggingAutopilot(), []
    (tmp_path / "file").write_text("")
    path = str(tmp_path / "file" / "A.tlog")
    ml.listen(conn, lambda c, m: None, tlog=path, on_tlog_failure=lambda p, why: failures.append((p, why)))
    conn._say("HEARTBEAT")
    ml.drain(conn)
    assert failures == [(path, "Not a directory")] and conn.queue == deque()
