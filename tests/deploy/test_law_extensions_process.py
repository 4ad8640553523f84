"""LawExtensions that would end the daemon unchecked, as processes: ``arcdrive serve`` with
axes x and y and their twins. A basis spec with period 5e-324 m (the wire takes it) is refused
INFEASIBLE, nothing is persisted, and the move that would end an unchecked loop with "math
domain error" runs; a persisted file holding that spec makes ``serve`` refuse to start, naming
file and spec."""
from __future__ import annotations

import time

import pytest

from arcdrive.clients.api import DriveClient, ZenohOptions
from arcdrive.protocol import messages as m
from arcdrive.protocol.effects import EffectKind, Term
from arcdrive.protocol.enums import DriveState, EventKind, Fault
from arcdrive.protocol.errors import CommandRejected
from arcdrive.protocol.extensions_toml import to_toml
from deploy_rig import Proc, daemon_toml, run_cli, twin_toml

BAD = m.BasisSpec(EffectKind.POSITION_PERIODIC, Term.SIN, 5e-324, 0.0, -0.03, 0.03, 500.0)


def _client(ep: str, axis: str) -> DriveClient:
    return DriveClient(axis, ZenohOptions.resolve([ep], env={}, connect_timeout_s=10.0),
                       reply_timeout_s=5.0)


def _held(c: DriveClient) -> bool:
    deadline = time.monotonic() + 20
    while time.monotonic() < deadline:
        try:
            if c.status(1.0).state is DriveState.SWITCH_ON_DISABLED:
                return True
        except Exception:  # noqa: BLE001 - not answering yet
            pass
        time.sleep(0.1)
    return False


def test_an_out_of_range_extension_is_refused_and_a_persisted_one_stops_the_start(tmp_path, port):
    ep = f"tcp/127.0.0.1:{port}"
    cfg = daemon_toml(tmp_path / "axis.toml", f'mode = "peer"\nlisten = ["{ep}"]', axes=("x", "y"))
    store = tmp_path / "x.extensions.toml"
    twins = [twin_toml(tmp_path / f"twin-{a}.toml", a, f'mode = "peer"\nconnect = ["{ep}"]')
             for a in ("x", "y")]
    with Proc("serve", "--config", str(cfg)) as serve:
        serve.wait_line('"msg": "ready"', 30)
        with Proc("twin", "--config", str(twins[0])), Proc("twin", "--config", str(twins[1])), \
                _client(ep, "x") as x, _client(ep, "y") as y:
            assert _held(x) and _held(y)
            with pytest.raises(CommandRejected) as err:
                x.augment((BAD,))
            assert err.value.reason == "INFEASIBLE"
            assert "extensions[0] (position_periodic sin period_m = 4.94066e-324 m): period_m = " \
                   "5e-324 is outside [2e-06, 0.38] m" in str(err.value)
            assert x.extensions() == () and not store.exists()     # nothing applied or kept
            for c in (x, y):
                assert c.enable().kind is EventKind.COMMAND_ACCEPTED
            result = x.move_p2p(0.001, 0.1, 1.0, wait=True, wait_timeout_s=30)
            assert result.report is not None                       # ran to its end
            assert x.status(2.0).faults == Fault.NONE and y.status(2.0).faults == Fault.NONE
            assert serve.proc.poll() is None                       # the daemon runs on
            x.disable()
            y.disable()
        assert serve.terminate() == 0, serve.lines[-8:]
    # the file a daemon without the check had written: refused at start, naming file and spec
    store.write_text(to_toml([BAD]))
    r = run_cli("serve", "--config", str(cfg), timeout_s=60)
    assert r.returncode == 2, r.stderr
    assert f"{store}: extensions[0] (position_periodic sin period_m = 4.94066e-324 m): " \
           "period_m = 5e-324 is outside" in r.stderr, r.stderr
    assert "Traceback" not in r.stderr
