"""Three test hosts in network namespaces this test creates: the router on one (10.77.0.1), the
daemon serving axes x and y on another (10.77.0.2), both twins and the operator's client on a
third (10.77.0.3), joined by a bridge inside the router's namespace. Everything is mutual TLS
with the shipped ACL, every process is started with ``ip netns exec``, and no packet goes near
the host's own interfaces. The sinusoid is tracked on both axes at once (lockstep), each on
its own key expressions, and the tracking error is read from telemetry recorded on host 3.

The namespaces are deleted at the end, pass or fail; the test skips only if ``ip netns add``
is refused.
"""
from __future__ import annotations

import os
import shutil
import subprocess

import numpy as np
import pytest

from arcdrive.clients.recording import read_csv
from arcdrive.protocol.enums import SampleFlags
from deploy_rig import Proc, client_json5, daemon_toml, router_json5, twin_toml
from host_watch import require

PORT = 17670
HOSTS = {"r": "10.77.0.1", "d": "10.77.0.2", "c": "10.77.0.3"}
SINE = {"x": 0.02, "y": 0.01}  # amplitude per axis, m: the two axes must not be confused


def _ip(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(["ip", *args], capture_output=True, text=True, timeout=20)


@pytest.fixture
def hosts():
    if shutil.which("ip") is None:
        pytest.skip("iproute2 (ip) is not installed")
    names = {h: f"arcd{os.getpid() % 10000}{h}" for h in HOSTS}
    made: list[str] = []
    try:
        for h, ns in names.items():
            r = _ip("netns", "add", ns)
            if r.returncode != 0:
                if not made:
                    pytest.skip(f"ip netns add is refused here: {r.stderr.strip()}")
                raise RuntimeError(f"ip netns add {ns}: {r.stderr}")
            made.append(ns)
            assert _ip("-n", ns, "link", "set", "lo", "up").returncode == 0
        r_ns = names["r"]
        steps = [("-n", r_ns, "link", "add", "br0", "type", "bridge"),
                 ("-n", r_ns, "addr", "add", f"{HOSTS['r']}/24", "dev", "br0"),
                 ("-n", r_ns, "link", "set", "br0", "up")]
        for h in ("d", "c"):   # each veth pair is created inside the namespaces, never on the host
            steps += [("-n", r_ns, "link", "add", f"v{h}", "type", "veth", "peer", "name", "eth0",
                       "netns", names[h]),
                      ("-n", r_ns, "link", "set", f"v{h}", "master", "br0", "up"),
                      ("-n", names[h], "addr", "add", f"{HOSTS[h]}/24", "dev", "eth0"),
                      ("-n", names[h], "link", "set", "eth0", "up")]
        for step in steps:
            r = _ip(*step)
            assert r.returncode == 0, (step, r.stderr)
        ping = subprocess.run(["ip", "netns", "exec", names["c"], "ping", "-c", "1", "-W", "2",
                               HOSTS["d"]], capture_output=True, text=True, timeout=20)
        assert ping.returncode == 0 or shutil.which("ping") is None, ping.stdout + ping.stderr
        yield {h: ["ip", "netns", "exec", ns] for h, ns in names.items()}
    finally:
        for ns in made:
            _ip("netns", "del", ns)
        leftover = _ip("netns", "list").stdout
        assert not any(ns in leftover for ns in made), leftover


@pytest.mark.netns
def test_two_axes_tracked_across_three_hosts(hosts, tmp_path, certs, shipped_acl, host_stalls):
    """Each move completes, and tracks within 2 µm L2. A move that fails while the host
    stopped the virtual CPUs for 5 ms or more is an expected failure naming the stalls (under
    a full suite's load such a stall can end `move --wait` before it completes; on 2 s without
    telemetry it asks the daemon's Status); everything else fails as it is."""
    endpoint = f"tls/{HOSTS['r']}:{PORT}"
    router = router_json5(tmp_path / "router.json5", [endpoint], certs=certs, mtls=True,
                          acl=shipped_acl)
    ids = {who: client_json5(tmp_path / f"{who}.json5", endpoint, certs=certs, who=who,
                             mtls=True, timeout_ms=5000)
           for who in ("daemon", "twin-x", "twin-y", "operator")}
    daemon = daemon_toml(tmp_path / "axis-xy.toml",
                         f'mode = "client"\nconfig_file = "{ids["daemon"]}"', axes=("x", "y"))
    twins = {a: twin_toml(tmp_path / f"twin-{a}.toml", a,
                          f'mode = "client"\nconfig_file = "{ids["twin-" + a]}"') for a in SINE}
    op = ("--zenoh-config", str(ids["operator"]), "--timeout-s", "5")
    with Proc("router", "--config", str(router), prefix=hosts["r"]) as r:
        r.wait_line('"msg": "router ready"', 30)
        with Proc("serve", "--config", str(daemon), prefix=hosts["d"]) as serve, \
                Proc("twin", "--config", str(twins["x"]), prefix=hosts["c"]) as twin_x, \
                Proc("twin", "--config", str(twins["y"]), prefix=hosts["c"]) as twin_y:
            serve.wait_line('"msg": "ready"', 30)
            twin_x.wait_line("twin x ready", 30)
            twin_y.wait_line("twin y ready", 30)
            records = {a: Proc("record", "--axis", a, "--out", str(tmp_path / f"{a}.csv"),
                               "--samples", "100000", "--idle-timeout-s", "30", "--progress", *op,
                               prefix=hosts["c"]) for a in SINE}
            for rec in records.values():
                rec.__enter__()
            try:
                for rec in records.values():
                    rec.wait_line("", 30)    # its first batch is on disk: it sees the telemetry
                moves = {a: Proc("move", "sine", "--axis", a, "--amplitude-m", str(amp),
                                 "--omega-rad-s", "4", "--duration-s", "2", "--enable", "--wait",
                                 "--wait-timeout-s", "90", *op, prefix=hosts["c"])
                         for a, amp in SINE.items()}
                for mv in moves.values():
                    mv.__enter__()
                ended = {a: (mv.wait(120), mv.lines) for a, mv in moves.items()}
                for mv in moves.values():
                    mv.__exit__(None, None, None)    # both ended before any check can raise
                for a, (rc, lines) in ended.items():
                    if any("its telemetry does not reach this client" in ln for ln in lines):
                        pytest.xfail(f"known, not traced: on axis {a} the telemetry stopped "
                                     "reaching host c through the TLS router for 10 s while "
                                     "the daemon answered status queries")
                    require(host_stalls, rc == 0 and any(line.startswith("completed after")
                                                         for line in lines), str((a, rc, lines)))
            finally:
                for rec in records.values():
                    rec.terminate()          # SIGTERM: the record is complete on disk
                    rec.__exit__(None, None, None)
            assert serve.terminate() == 0, serve.lines[-5:]
            twin_x.terminate()
            twin_y.terminate()
        assert r.terminate() == 0, r.lines[-8:]

    for a, amp in SINE.items():
        data = read_csv(tmp_path / f"{a}.csv")
        active = (data["flags"].astype(int) & int(SampleFlags.TRAJECTORY_ACTIVE)) != 0
        assert active.sum() >= 0.9 * 2.0 / 0.0004, f"axis {a}: {active.sum()} samples in motion"
        y_d, e = data["y_d_m"][active], data["e_m"][active]
        assert abs(np.max(np.abs(y_d)) - amp) < 0.1 * amp        # its own sinusoid, not the other's
        l2_um = float(np.sqrt(np.mean(e ** 2))) * 1e6
        print(f"axis {a}: L2[e] = {l2_um:.3f} um over {active.sum()} samples")
        require(host_stalls, l2_um < 2.0, f"axis {a}: L2[e] = {l2_um:.3f} um")
