"""Daemon + CAN (the protocol's raw CiA 402 frames) + the twin as a virtual drive."""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import canopen
import pytest

from arcdrive.clients.compose.simulate import run_closed_loop
from arcdrive.protocol.can import cia402
from arcdrive.protocol.can.files import eds_path
from arcdrive.protocol.enums import DriveState
from arcdrive.service.law import Controller, make_law
from arcdrive.service.trajectory import Sine
from arcdrive.twin import Stage

from can_rig import run
from netports import free_port

WALK = ["SWITCH_ON_DISABLED", "READY_TO_SWITCH_ON", "SWITCHED_ON", "OPERATION_ENABLED"]
HERE = Path(__file__).resolve().parent


def reference(duration_s):
    return run_closed_loop(Controller(make_law("DCARC1")), Stage(),
                           Sine(duration_s=duration_s)).indices().as_dict()


def check(result, duration_s):
    assert result["done"], result
    assert result["walk"][:4] == WALK
    assert result["final_state"] == "SWITCH_ON_DISABLED" and result["last_u_V"] == 0.0
    ref = reference(duration_s)
    # u crosses the bus in whole µV, so the twin's position leaves the in-process run's by one
    # count after a few hundred samples (README): seen e_M equal, L2[e] 3.5e-3, L2[u] 5e-4 and
    # c_u 8.5e-3 apart (2 s, both buses); held at 2.5 %, three times that
    for key in ("e_M_um", "L2e_um", "L2u_V", "c_u"):
        assert result["indices"][key] == pytest.approx(ref[key], rel=0.025), key


@pytest.mark.slow
def test_virtual_bus_state_machine_sdo_and_sinusoid():
    channel = "arcdrive-test-can-1"
    net = canopen.Network()
    net.connect(interface="virtual", channel=channel)
    try:
        remote = net.add_node(1, str(eds_path()))

        def sdo_check():
            return {"statusword": int.from_bytes(remote.sdo.upload(0x6041, 0), "little"),
                    "position": int.from_bytes(remote.sdo.upload(0x6064, 0), "little",
                                               signed=True),
                    "mode": int.from_bytes(remote.sdo.upload(0x6060, 0), "little")}

        result = run("virtual", channel, None, 2.0, free_port(), sdo_check=sdo_check)
    finally:
        net.disconnect()
    check(result, 2.0)
    sdo = result["sdo"]
    assert cia402.state_of(sdo["statusword"]) is DriveState.OPERATION_ENABLED
    assert sdo["mode"] == cia402.MODES_OF_OPERATION_CST and abs(sdo["position"]) <= 50_000


def _unshare_ok() -> str | None:
    if shutil.which("unshare") is None or shutil.which("ip") is None:
        return "unshare or ip is not installed"
    r = subprocess.run(["unshare", "-n", "true"], capture_output=True)
    return None if r.returncode == 0 else f"unshare -n is not permitted: {r.stderr.decode().strip()}"


@pytest.mark.slow
@pytest.mark.netns
@pytest.mark.parametrize("stray", [0, 3])
def test_udp_multicast_in_a_private_namespace(stray):
    """The sinusoid over udp_multicast between the daemon's link and the twin's node; with
    ``stray``, that many datagrams that are no CAN frame come to the bus's group meanwhile
    (another program on the same group and port). python-can fails a receive for each: the
    daemon's link and the twin count them and run on, the run the same (the daemon's loop
    had ended on the first, and the twin's receive thread with it)."""
    reason = _unshare_ok()
    if reason:
        pytest.skip(reason)
    setup = ("ip link set lo up && ip link set lo multicast on && "
             "ip route add 224.0.0.0/4 dev lo && exec \"$0\" \"$@\"")
    env = dict(os.environ, PYTHONPATH=str(HERE) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    proc = subprocess.Popen(["unshare", "-n", "sh", "-c", setup, sys.executable,
                             str(HERE / "can_rig.py"), "43100", "17431", "2.0", str(stray)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env,
                            start_new_session=True)
    try:
        out, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, 9)
            proc.communicate()
    assert proc.returncode == 0, err.decode()[-2000:]
    result = json.loads(out.decode().strip().splitlines()[-1])
    check(result, 2.0)
    assert (result["counters"]["bus_errors"], result["drive_bus_errors"]) == (stray, stray), result



@pytest.mark.slow
def test_real_time_split_over_can_fd_rides_through_a_stalled_master():
    """Real time on a virtual CAN FD bus: the split exchange, and a 30 ms stall of the loop
    thread mid-sinusoid (the master sends nothing): the drive runs on from its horizon, so
    tracking holds and every sample reaches the daemon. Holding u over those 30 ms, as the
    plain exchange does, would leave the stage millimetres off the sinusoid."""
    import threading
    import time
    stalled = []

    def stall_once(d):
        link = d.loop.axes[0].link
        send, t_stall = link.send, time.monotonic() + 1.5

        def send_then_stall(cmd):
            if not stalled and time.monotonic() > t_stall \
                    and threading.current_thread() is not threading.main_thread():
                t0 = time.monotonic()
                time.sleep(0.030)
                stalled.append(time.monotonic() - t0)
            send(cmd)
        link.send = send_then_stall

    result = run("virtual", "arcdrive-test-can-fd", None, 3.0, free_port(), clock="realtime",
                 on_start=stall_once, wait_s=30.0)
    why = (f"faults {result['faults_raised']}; trajectory rows {result['active_rows']} of "
           f"{result['n']}; restarted {result['restarted']}; lost {result['samples_lost']}; "
           f"own stop {result['own_stop_samples']}; link {result['counters']}; stall {stalled}; "
           f"drive law {result['drive_law']}; drive frames {result['drive_horizons']}")
    assert result["done"] and stalled and stalled[0] >= 0.030, why
    assert result["split"] and result["drive_split"], why
    # whole horizons: at the start, for each new trajectory, after the stall (seen 3-7), and
    # for a trajectory started again, its refused horizons and the fresh ones after it (seen
    # 15-16 with one restart, beside four busy processes); an answer read late had asked for
    # one each time, and a loaded host sent them by the hundred (102-128 in 3 s, each then
    # 128 frames, tracking 72-81 µm off)
    assert 1 <= result["counters"]["horizons_sent_whole"] <= 12 + 8 * result["restarted"], why
    # the sinusoid begins on the drive as on the master. It starts again only when its
    # command reached the drive after its start (a loaded host: the drive refused it,
    # ``discontinuous``; seen 0 or 1 restarts) and at most twice: an answer's y_d read back
    # as anything but the y_d sent made every sample look like another trajectory's (the
    # master restarted it 13 times, then the horizon ran out), and a master that took the
    # refused sinusoid for begun streamed it until the drive's horizon ran out (a loaded
    # host, 4 of 6 runs beside four busy processes)
    refused = result["drive_law"]["discontinuous"]
    assert result["restarted"] <= (2 if refused else 0), why
    assert result["counters"]["feedback_malformed"] == 0, why
    assert (result["samples_lost"], result["own_stop_samples"], result["faults"]) == (0, 0, 0), why
    # seen 3.9-5.7 µm in most runs, 12-50 µm in 1 of 6 and 72 µm in 1 of about 60 (daemon and
    # twin in one process here, one GIL: θ̂ jumped just after the stall, not traced; between
    # processes bench-loop's 19 stops of 10 ms leave e_M at 4.3 µm): bounded at 150 µm, far
    # below the millimetres a u held for 30 ms gives
    assert result["indices"]["e_M_um"] < 150.0, (result["indices"]["e_M_um"], why)
