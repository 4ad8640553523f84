"""TLS and mutual TLS on loopback with the certificates of deploy/make-certs.sh.

``arcdrive status`` reaches a daemon behind ``arcdrive router`` over tls/127.0.0.1; under
mutual TLS (with the shipped ACL, identities by certificate CN) a client without a
certificate, or with one from another CA, is refused, with a clear message and a non-zero exit.
"""
from __future__ import annotations

import os
import subprocess

import pytest

from deploy_rig import DEPLOY, Proc, client_json5, daemon_toml, router_json5, run_cli


@pytest.fixture(scope="module")
def other_ca(tmp_path_factory):
    out = tmp_path_factory.mktemp("other-ca")
    subprocess.run(["sh", str(DEPLOY / "make-certs.sh"), str(out)], check=True,
                   capture_output=True, timeout=60, env=dict(os.environ))
    return out


@pytest.mark.parametrize("mtls", [False, True], ids=["tls", "mtls"])
def test_tls_on_loopback_and_who_is_refused(mtls, tmp_path, port, certs, shipped_acl, other_ca):
    endpoint = f"tls/127.0.0.1:{port}"
    router = router_json5(tmp_path / "router.json5", [endpoint], certs=certs, mtls=mtls,
                          acl=shipped_acl if mtls else None)
    daemon_cfg = client_json5(tmp_path / "daemon.json5", endpoint, certs=certs, who="daemon",
                              mtls=mtls)
    toml = daemon_toml(tmp_path / "axis.toml", f'mode = "client"\nconfig_file = "{daemon_cfg}"')
    with Proc("router", "--config", str(router)) as r:
        r.wait_line('"msg": "router ready"', 30)
        with Proc("serve", "--config", str(toml)) as serve:
            serve.wait_line('"msg": "ready"', 30)
            operator = client_json5(tmp_path / "op.json5", endpoint, certs=certs, who="operator",
                                    mtls=mtls)
            ok = run_cli("status", "--zenoh-config", str(operator), timeout_s=30)
            assert ok.returncode == 0 and ok.stdout.startswith("axis x: state"), ok.stderr
            # the server's name is checked too: localhost is in the SAN
            by_name = client_json5(tmp_path / "name.json5", f"tls/localhost:{port}", certs=certs,
                                   who="operator", mtls=mtls)
            assert run_cli("status", "--zenoh-config", str(by_name), timeout_s=30).returncode == 0

            refused = {"plain tcp": client_json5(tmp_path / "tcp.json5", f"tcp/127.0.0.1:{port}",
                                                 timeout_ms=1000),
                       "no CA (web roots)": client_json5(tmp_path / "noca.json5", endpoint,
                                                         timeout_ms=1000)}
            if mtls:
                refused["no certificate"] = client_json5(tmp_path / "nocert.json5", endpoint,
                                                         certs=certs, timeout_ms=1000)
                refused["other CA"] = client_json5(tmp_path / "other.json5", endpoint,
                                                   certs=other_ca, who="operator", mtls=True,
                                                   timeout_ms=1000)
            for what, cfg in refused.items():
                r2 = run_cli("status", "--zenoh-config", str(cfg), timeout_s=30)
                assert r2.returncode != 0, what
                assert "cannot reach a zenoh peer" in r2.stderr, (what, r2.stderr)
            assert serve.terminate() == 0, serve.lines[-8:]
        assert r.terminate() == 0, r.lines[-8:]
