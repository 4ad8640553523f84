"""Fixtures of the deployment tests: ports from netports (a block of this run's own),
certificates from deploy/make-certs.sh, the shipped router ACL, and processes that always end.

Every process is started in its own process group and ended by that group (never by name);
the autouse ``no_leaks`` fixture fails a test that leaves a child process running.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import psutil
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from deploy_rig import DEPLOY  # noqa: E402
from netports import free_port  # noqa: E402


def next_port() -> int:
    return free_port()


@pytest.fixture
def port() -> int:
    return next_port()


@pytest.fixture(autouse=True)
def no_leaks() -> Iterator[None]:
    yield
    children = psutil.Process().children(recursive=True)
    for child in children:
        child.kill()
    # reaped here, so that a leak fails the test that made it and not every test after it
    psutil.wait_procs(children, timeout=5)
    assert not children, f"test left child processes running: {[c.pid for c in children]}"


@pytest.fixture(scope="session")
def certs(tmp_path_factory) -> Path:
    """CA, router and identity certificates, made by the shipped script (SAN 10.77.0.1 too,
    the router's address in the netns test)."""
    out = tmp_path_factory.mktemp("certs")
    env = dict(os.environ, ARCDRIVE_CERT_SAN="IP:10.77.0.1")
    r = subprocess.run(["sh", str(DEPLOY / "make-certs.sh"), str(out)], capture_output=True,
                       text=True, timeout=60, env=env)
    assert r.returncode == 0, r.stderr
    return out


@pytest.fixture(scope="session")
def shipped_acl() -> dict:
    """The access_control section of deploy/router.json5, as zenoh itself reads it."""
    import zenoh
    return json.loads(zenoh.Config.from_file(str(DEPLOY / "router.json5")).get_json("access_control"))


