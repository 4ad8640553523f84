"""A certificate from another make-certs.sh CA, whose CA has the same name ("arcdrive CA"),
is named as such on both sides of the handshake: the client's own certificate refused by the
router (an alert, decrypt_error, since the router finds an issuer by that name whose key did
not sign it), and the router's certificate refused by a client holding the other ca.pem."""
from __future__ import annotations

import subprocess

from deploy_rig import Proc, router_json5, run_cli, write_json
from test_tls import other_ca  # noqa: F401 - a fixture: a second CA with its own identities

NO_SCOUTING = {"multicast": {"enabled": False}, "gossip": {"enabled": False}}


def _client(path, endpoint, ca, cert_dir):
    return write_json(path, {"mode": "client", "scouting": NO_SCOUTING,
                             "connect": {"endpoints": [endpoint], "timeout_ms": 800,
                                         "exit_on_failure": True},
                             "transport": {"link": {"tls": {
                                 "root_ca_certificate": str(ca), "enable_mtls": True,
                                 "connect_certificate": str(cert_dir / "operator.pem"),
                                 "connect_private_key": str(cert_dir / "operator.key")}}}})


def test_a_certificate_of_another_ca_of_the_same_name_is_named_so(tmp_path, port, certs, other_ca):  # noqa: F811
    for d in (certs, other_ca):                     # the premise: two CAs, one name
        out = subprocess.run(["openssl", "x509", "-in", str(d / "ca.pem"), "-noout", "-subject"],
                             capture_output=True, text=True, check=True).stdout
        assert out.strip() == "subject=CN = arcdrive CA"
    ep = f"tls/127.0.0.1:{port}"
    router = router_json5(tmp_path / "router.json5", [ep], certs=certs, mtls=True)
    ours_theirs = _client(tmp_path / "mine.json5", ep, certs / "ca.pem", other_ca)
    theirs_ours = _client(tmp_path / "theirs.json5", ep, other_ca / "ca.pem", certs)
    control = _client(tmp_path / "ok.json5", ep, certs / "ca.pem", certs)
    with Proc("router", "--config", str(router)) as r:
        r.wait_line('"msg": "router ready"', 30)
        mine = run_cli("status", "--zenoh-config", str(ours_theirs), timeout_s=60)
        assert mine.returncode != 0
        assert "the router refused your certificate: it is signed by another CA than the " \
               "router's, one of the same name" in mine.stderr, mine.stderr
        assert "DECRYPT_ERROR" not in mine.stderr.upper().replace(" ", "_"), mine.stderr
        theirs = run_cli("status", "--zenoh-config", str(theirs_ours), timeout_s=60)
        assert theirs.returncode != 0
        assert "TLS failed: the certificate presented at 127.0.0.1 is refused: it is" \
               in theirs.stderr, theirs.stderr
        # control: this installation's CA and certificate reach the router (no daemon: the
        # status query then finds nobody, which is a different sentence)
        ok = run_cli("status", "--zenoh-config", str(control), timeout_s=60)
        assert "TLS failed" not in ok.stderr, ok.stderr
        assert r.terminate() == 0, r.lines[-8:]
