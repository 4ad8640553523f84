"""The drive's own safety input: the twin node takes EmergencyStop and Disable from the axis's
``drive/safety`` key itself, with no daemon and no SYNC in between, and no flood of the
daemon's ``cmd/safety`` reaches it, and a stopped drive applies no force
over the samples a silent master leaves behind; a flood of the key cannot push a stop out
of the node's sight, and each stop it applies is logged with when and which command."""
from __future__ import annotations

import logging
import threading
import time

import pytest
import zenoh

from arcdrive.protocol import codec, keys
from arcdrive.protocol import messages as m
from arcdrive.protocol.can import cia402
from arcdrive.protocol.can.cyclic import CyclicDrive
from arcdrive.protocol.enums import DriveState, MessageType
from arcdrive.protocol.messages import DriveCommand
from arcdrive.twin import Stage
from arcdrive.twin.node.drive import VirtualDrive
from arcdrive.twin.node import safety_record
from arcdrive.twin.node.zenoh_node import ZenohTwinNode

from helpers import zconf
from netports import free_port

WALK = (cia402.CW_SHUTDOWN, cia402.CW_SWITCH_ON, cia402.CW_ENABLE_OPERATION)


def _enabled(drive: CyclicDrive, seq0: int = 1) -> int:
    """Walk the drive to OPERATION_ENABLED with u = 2 V in force, as the master does."""
    seq = seq0
    for cw in WALK + (cia402.CW_ENABLE_OPERATION,):
        drive.exchange(DriveCommand(seq=seq, controlword=cw, u_v=2.0))
        seq += 1
    assert drive.state is DriveState.OPERATION_ENABLED and drive.u_V == 2.0
    return seq


def test_the_safety_input_latches_an_emergency_stop_until_a_fault_reset():
    drive = CyclicDrive(Stage())
    seq = _enabled(drive)
    assert drive.safety(MessageType.EMERGENCY_STOP)
    assert drive.state is DriveState.FAULT
    # the master's next SYNC comes 40 samples later, still asking for force: none is applied
    before = drive.samples
    drive.exchange(DriveCommand(seq=seq + 39, controlword=cia402.CW_ENABLE_OPERATION, u_v=2.0))
    assert drive.samples - before == 40 and drive.last_applied_V == 0.0
    assert drive.state is DriveState.FAULT      # a master that missed the stop cannot re-enable
    drive.exchange(DriveCommand(seq=seq + 40, controlword=cia402.CW_FAULT_RESET, u_v=0.0))
    assert drive.state is DriveState.SWITCH_ON_DISABLED


def test_disable_and_stop_on_the_safety_input():
    drive = CyclicDrive(Stage())
    _enabled(drive)
    assert not drive.safety(MessageType.STOP)   # the master's: the drive holds no trajectory
    assert drive.state is DriveState.OPERATION_ENABLED
    assert drive.safety(MessageType.DISABLE)
    assert drive.state is DriveState.SWITCH_ON_DISABLED
    assert not drive.safety(MessageType.DISABLE)


@pytest.mark.parametrize("command, state", [(m.EmergencyStop(), DriveState.FAULT),
                                            (m.Disable(), DriveState.SWITCH_ON_DISABLED)])
def test_the_twin_node_applies_the_safety_key_with_no_daemon(command, state):
    port = free_port()
    drive = VirtualDrive(Stage())
    _enabled(drive)
    with zenoh.open(zconf(listen=[f"tcp/127.0.0.1:{port}"])) as twin_session, \
            zenoh.open(zconf(connect=[f"tcp/127.0.0.1:{port}"])) as client, \
            ZenohTwinNode(twin_session, "x", drive) as node:
        pub = client.declare_publisher(keys.key_drive_safety("x"))
        # the node must be in sight first: publish until a well-formed non-safety payload is
        # counted, then the safety command
        assert _until(lambda: pub.put(b"\x00garbage") or node.safety.refused > 0, 5.0)
        assert drive.state is DriveState.OPERATION_ENABLED
        pub.put(codec.encode(m.Enable(), 1))                     # not a safety command
        pub.put(codec.encode(command, 2))
        assert drive.wait_for(lambda d: d.state is state, 5.0), drive.state
        assert node.safety.applied == 1 and node.safety.refused >= 2


@pytest.mark.parametrize("command, state", [(m.EmergencyStop(), DriveState.FAULT),
                                            (m.Disable(), DriveState.SWITCH_ON_DISABLED)])
def test_a_can_drive_takes_the_safety_key_with_no_master_on_the_bus(command, state):
    """The CAN twin with ``[node.can] safety_input``: the master sends nothing on the bus (a
    stalled daemon), and the stop put on the axis's safety key reaches the drive all the same."""
    import can

    from arcdrive.twin.node.can_node import CanTwinNode
    port = free_port()
    drive = VirtualDrive(Stage())
    _enabled(drive)
    bus = can.Bus(interface="virtual", channel=f"arcdrive-test-safety-{port}")
    with zenoh.open(zconf(listen=[f"tcp/127.0.0.1:{port}"])) as twin_session, \
            zenoh.open(zconf(connect=[f"tcp/127.0.0.1:{port}"])) as client, \
            CanTwinNode(bus, drive, 1, safety=twin_session, axis="y") as node:
        assert node.safety is not None
        pub = client.declare_publisher(keys.key_drive_safety("y"))
        assert _until(lambda: pub.put(b"\x00garbage") or node.safety.refused > 0, 5.0)
        assert drive.state is DriveState.OPERATION_ENABLED
        syncs = drive.syncs
        pub.put(codec.encode(command, 2))
        assert drive.wait_for(lambda d: d.state is state, 5.0), drive.state
        assert node.safety.applied == 1 and drive.syncs == syncs    # no SYNC in between


def test_the_can_twin_has_no_safety_input_unless_its_config_gives_one(tmp_path):
    from arcdrive.protocol.errors import ConfigError
    from arcdrive.twin.node.app import parse_node
    assert not parse_node({"transport": "can"}).can_safety_input
    node = parse_node({"transport": "can", "can": {"safety_input": True},
                       "zenoh": {"connect": ["tcp/127.0.0.1:7447"]}})
    assert node.can_safety_input and node.connect == ("tcp/127.0.0.1:7447",)
    with pytest.raises(ConfigError, match="node.can.safety_input"):
        parse_node({"transport": "can", "can": {"safety_input": "yes"}})


def test_an_emergency_stop_among_a_burst_is_applied_while_the_safety_thread_is_held():
    """The safety thread is held inside a Disable while thousands of non-stops, one
    EmergencyStop and more non-stops arrive (more than the 4,096 a ring that held them all kept).
    The EmergencyStop takes effect on zenoh's thread all the same, without the held thread;
    once that is free it writes its record, with its seq, session and time."""
    port = free_port()
    drive = VirtualDrive(Stage())
    _enabled(drive)
    entered, release, real = threading.Event(), threading.Event(), drive.safety

    def held(kind):                          # the Disable holds the safety thread
        if kind is MessageType.DISABLE:
            entered.set()
            release.wait(20.0)
        return real(kind)
    drive.safety = held
    before, after, seq = 3000, 6000, 4242     # more than a ring of 4,096 that held them all
    estop = codec.encode(m.EmergencyStop(m.Origin(0, 0xC0FFEE)), seq)
    other = codec.encode(m.ResetEstimates(m.Origin(0, 1)), 1)
    with _Lines("arcdrive.twin") as lines, \
            zenoh.open(zconf(listen=[f"tcp/127.0.0.1:{port}"])) as twin_session, \
            zenoh.open(zconf(connect=[f"tcp/127.0.0.1:{port}"])) as client, \
            ZenohTwinNode(twin_session, "x", drive) as node:
        seen = []
        counter = twin_session.declare_subscriber(keys.key_drive_safety("x"),
                                                  lambda s: seen.append(1))
        pub = client.declare_publisher(keys.key_drive_safety("x"),
                                       congestion_control=zenoh.CongestionControl.BLOCK)
        assert _until(lambda: pub.put(b"\x00garbage") or node.safety.refused > 0, 5.0)
        pub.put(codec.encode(m.Disable(), 1))
        assert entered.wait(5.0)
        n0, t_put = len(seen), time.monotonic()
        for _ in range(before):
            pub.put(other)
        pub.put(estop)
        for _ in range(after):
            pub.put(other)
        assert _until(lambda: len(seen) >= n0 + before + after + 1, 10.0), len(seen) - n0
        assert drive.wait_for(lambda d: d.state is DriveState.FAULT, 5.0), drive.state
        assert entered.is_set() and not release.is_set()           # the thread is still held
        assert safety_record.parse(lines) == []                    # its record waits for it
        release.set()
        assert _until(lambda: len(safety_record.parse(lines)) >= 1, 5.0)
        counter.undeclare()
        assert node.safety.refused >= before + after
        assert node.safety.applied == 1          # the Disable then found the drive in FAULT
    records = safety_record.parse(lines)
    assert [r.kind for r in records] == ["EMERGENCY_STOP"], records
    r = records[0]
    assert (r.seq, r.session_id, r.state) == (seq, 0xC0FFEE, "FAULT")
    assert t_put < r.t_monotonic_s < time.monotonic()


class _Lines(logging.Handler):
    """The messages ``logger`` logs while in the block (whatever the root's handlers)."""

    def __init__(self, logger: str) -> None:
        super().__init__(logging.WARNING)
        self.lines: list[str] = []
        self._logger = logging.getLogger(logger)

    def emit(self, record: logging.LogRecord) -> None:
        self.lines.append(record.getMessage())

    def __enter__(self) -> list[str]:
        self._logger.addHandler(self)
        return self.lines

    def __exit__(self, *exc: object) -> None:
        self._logger.removeHandler(self)


def _until(predicate, timeout_s: float) -> bool:
    import threading
    done = threading.Event()
    for _ in range(int(timeout_s / 0.05)):
        if predicate():
            return True
        done.wait(0.05)
    return predicate()


def test_a_flood_of_emergency_stops_applies_the_first_and_records_the_rest_sparingly():
    """2,000 EmergencyStops in a burst (an operator script in a loop): the first changes the
    drive's state and is recorded; of those that found it in FAULT already, one record per
    UNCHANGED_LOG_S at most, the rest counted skipped, so the flood cannot flood the log."""
    from arcdrive.twin.node.safety_input import UNCHANGED_LOG_S
    port = free_port()
    drive = VirtualDrive(Stage())
    _enabled(drive)
    with _Lines("arcdrive.twin") as lines, \
            zenoh.open(zconf(listen=[f"tcp/127.0.0.1:{port}"])) as twin_session, \
            zenoh.open(zconf(connect=[f"tcp/127.0.0.1:{port}"])) as client, \
            ZenohTwinNode(twin_session, "x", drive) as node:
        pub = client.declare_publisher(keys.key_drive_safety("x"),
                                       congestion_control=zenoh.CongestionControl.BLOCK)
        assert _until(lambda: pub.put(b"\x00garbage") or node.safety.refused > 0, 5.0)
        t0 = time.monotonic()
        for seq in range(1, 2001):
            pub.put(codec.encode(m.EmergencyStop(m.Origin(0, 0xE5)), seq))
        assert _until(lambda: node.safety.skipped + len(safety_record.parse(lines)) >= 2000,
                      10.0), (node.safety.skipped, len(safety_record.parse(lines)))
        wall_s = time.monotonic() - t0
    records = safety_record.parse(lines)
    assert drive.state is DriveState.FAULT and node.safety.applied == 1
    assert records[0].seq == 1 and records[0].state == "FAULT"
    assert 1 <= len(records) <= 2 + wall_s / UNCHANGED_LOG_S, (len(records), wall_s)
    assert len(records) + node.safety.skipped == 2000


def test_arcdrive_twin_on_can_serves_its_safety_input_as_configured():
    """``arcdrive twin``'s CAN node with ``[node.can] safety_input``: the E-stop put on the
    key reaches the drive it serves, with nothing on the bus."""
    from arcdrive.twin.config import load_twin_config
    from arcdrive.twin.node.app import parse_node, serve
    params, effects = load_twin_config({})
    port = free_port()
    node = parse_node({"transport": "can", "axis": "y",
                       "can": {"channel": f"arcdrive-test-serve-{port}", "safety_input": True},
                       "zenoh": {"listen": [f"tcp/127.0.0.1:{port}"]}})
    stop, ready, served = threading.Event(), threading.Event(), []
    thread = threading.Thread(target=lambda: served.append(
        serve(params, effects, node, stop, ready)))
    thread.start()
    try:
        assert ready.wait(10.0)
        with zenoh.open(zconf(connect=[f"tcp/127.0.0.1:{port}"])) as client:
            pub = client.declare_publisher(keys.key_drive_safety("y"))
            time.sleep(0.5)                       # the twin's subscriber in sight
            for seq in range(1, 6):               # repeated: a put before it is seen is lost
                pub.put(codec.encode(m.EmergencyStop(), seq))
                time.sleep(0.1)
    finally:
        stop.set()
        thread.join(10.0)
    assert served and served[0].state is DriveState.FAULT, served


def test_a_flood_of_the_daemons_safety_key_never_reaches_the_drive_and_the_clients_stop_does():
    """20,000 payloads on ``cmd/safety`` (non-stops and Stops, a runaway operator script) go
    to the daemon's subscriber alone: the drive's receiver is given none of them. Then
    ``DriveClient``'s EmergencyStop reaches the drive on ``drive/safety``; the stand-in
    daemon subscribes but never answers, so the client reports the missing answer."""
    from arcdrive.clients.api import DriveClient, ZenohOptions
    from arcdrive.protocol.errors import TransportTimeout
    port, flood = free_port(), 20_000
    drive = VirtualDrive(Stage())
    _enabled(drive)
    daemon_seen = []
    with zenoh.open(zconf(listen=[f"tcp/127.0.0.1:{port}"])) as twin_session, \
            zenoh.open(zconf(connect=[f"tcp/127.0.0.1:{port}"])) as flooder, \
            ZenohTwinNode(twin_session, "x", drive) as node:
        daemon = twin_session.declare_subscriber(keys.key_cmd_safety("x"),
                                                 lambda s: daemon_seen.append(1))
        probe = flooder.declare_publisher(keys.key_drive_safety("x"))
        assert _until(lambda: probe.put(b"\x00garbage") or node.safety.refused > 0, 5.0)
        refused0 = node.safety.refused
        pub = flooder.declare_publisher(keys.key_cmd_safety("x"),
                                        congestion_control=zenoh.CongestionControl.BLOCK)
        stop, other = codec.encode(m.Stop(), 1), codec.encode(m.ResetEstimates(), 2)
        for i in range(flood):
            pub.put(stop if i % 8 == 0 else other)
        assert _until(lambda: len(daemon_seen) >= flood, 20.0), len(daemon_seen)
        time.sleep(0.2)
        assert node.safety.refused == refused0 and node.safety.applied == 0
        assert drive.state is DriveState.OPERATION_ENABLED
        with DriveClient("x", ZenohOptions.resolve([f"tcp/127.0.0.1:{port}"], env={}),
                         reply_timeout_s=1.0) as client:
            with pytest.raises(TransportTimeout, match="EMERGENCY_STOP"):
                client.command(m.EmergencyStop())
        assert drive.wait_for(lambda d: d.state is DriveState.FAULT, 5.0), drive.state
        assert node.safety.applied == 1
        daemon.undeclare()


def test_the_twin_serves_with_the_gil_switch_interval_its_config_gives():
    """A stop arriving while the SYNC thread computes waits for the GIL at most the switch
    interval: Python's default 5 ms unless ``[node] gil_switch_s`` (default 0.1 ms) is held."""
    import sys

    from arcdrive.twin.config import load_twin_config
    from arcdrive.twin.node.app import parse_node, serve
    assert parse_node({}).gil_switch_s == 1e-4
    params, effects = load_twin_config({})
    port = free_port()
    node = parse_node({"transport": "zenoh", "axis": "x", "gil_switch_s": 0.0023,
                       "zenoh": {"listen": [f"tcp/127.0.0.1:{port}"]}})
    before = sys.getswitchinterval()
    stop, ready, seen = threading.Event(), threading.Event(), []
    thread = threading.Thread(target=lambda: serve(params, effects, node, stop, ready))
    thread.start()
    try:
        assert ready.wait(10.0)
        seen.append(sys.getswitchinterval())
    finally:
        stop.set()
        thread.join(10.0)
        sys.setswitchinterval(before)
    assert seen == [pytest.approx(0.0023)]


def test_with_no_daemon_the_clients_stop_still_reaches_the_drive_and_the_error_says_so():
    from arcdrive.clients.api import DriveClient, ZenohOptions
    from arcdrive.protocol.errors import TransportTimeout
    port = free_port()
    drive = VirtualDrive(Stage())
    _enabled(drive)
    with zenoh.open(zconf(listen=[f"tcp/127.0.0.1:{port}"])) as twin_session, \
            ZenohTwinNode(twin_session, "x", drive) as node, \
            DriveClient("x", ZenohOptions.resolve([f"tcp/127.0.0.1:{port}"], env={}),
                        reply_timeout_s=1.0) as client:
        with pytest.raises(TransportTimeout, match="no daemon subscribes to arcdrive/x/cmd/safety"
                           r".*it was put on arcdrive/x/drive/safety, which a drive takes itself"):
            client.command(m.EmergencyStop())
        assert drive.wait_for(lambda d: d.state is DriveState.FAULT, 5.0), drive.state
        assert node.safety.applied == 1
    with zenoh.open(zconf(listen=[f"tcp/127.0.0.1:{port}"])), \
            DriveClient("x", ZenohOptions.resolve([f"tcp/127.0.0.1:{port}"], env={}),
                        reply_timeout_s=0.5) as client:
        with pytest.raises(TransportTimeout, match="no drive subscribes to arcdrive/x/drive/safety"):
            client.command(m.Disable())
