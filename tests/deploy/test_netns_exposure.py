"""An endpoint exposed beyond its host, as an attacker finds it: two hosts in private network
namespaces (``unshare -n``, lo up, a veth pair between them and no other interface), a daemon on
A and a bare zenoh peer with no credentials on B (``netns_exposure.py`` runs the phases inside
the namespace and prints what it saw).

- A daemon listening on loopback only but with multicast scouting is refused at start; let
  through (``allow_insecure``), the peer on B finds it and its Enable is accepted: the refusal
  is about a real exposure. Without scouting B finds nothing.
- An empty password dictionary on every interface is refused at start, and nothing answers B;
  with a real dictionary the anonymous peer gets no answer and the password is let in.
"""
from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from netports import free_port

HERE = Path(__file__).resolve().parent


def _unshare_refused() -> str | None:
    for tool in ("unshare", "nsenter", "ip"):
        if shutil.which(tool) is None:
            return f"{tool} is not installed"
    r = subprocess.run(["unshare", "-n", "true"], capture_output=True)
    return None if r.returncode == 0 else f"unshare -n is not permitted: {r.stderr.decode().strip()}"


@pytest.fixture(scope="module")
def seen(tmp_path_factory):
    reason = _unshare_refused()
    if reason:
        pytest.skip(reason)
    work = tmp_path_factory.mktemp("exposure")
    setup = "ip link set lo up && exec \"$0\" \"$@\""
    proc = subprocess.Popen(["unshare", "-n", "sh", "-c", setup, sys.executable,
                             str(HERE / "netns_exposure.py"), str(work), str(free_port())],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True, env=dict(os.environ, PYTHONUNBUFFERED="1"))
    try:
        out, err = proc.communicate(timeout=400)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
    assert proc.returncode == 0, err[-3000:]
    return json.loads(out.strip().splitlines()[-1])


@pytest.mark.slow
@pytest.mark.netns
def test_multicast_scouting_on_a_loopback_daemon_is_refused_and_would_expose_it(seen):
    refused = seen["scouting"]
    assert not refused["started"] and refused["exit"] == 2, refused
    assert "scouting/multicast/enabled = true" in refused["text"], refused["text"]
    assert "is reachable beyond loopback" in refused["text"]
    # the exposure the refusal is about: let through, B's peer is connected and obeyed
    through = seen["scouting_let_through"]
    assert through["started"] and "allow_insecure" in through["text"], through
    attack = through["attack"]
    assert attack["status"] and attack["enable_accepted"], attack
    print(f"an unauthenticated peer on B was obeyed after {attack['after_s']} s")
    # control: the same daemon without scouting is out of B's reach
    quiet = seen["loopback_only"]
    assert quiet["started"] and not quiet["attack"]["status"], quiet


@pytest.mark.slow
@pytest.mark.netns
def test_an_empty_password_file_is_no_authentication_across_hosts(seen):
    empty = seen["empty_dictionary"]
    assert not empty["started"] and empty["exit"] == 2, empty
    assert "dictionary_file" in empty["text"] and "let every client in" in empty["text"]
    assert not empty["attack"]["status"]                  # nothing listens at A for B
    anonymous, password = seen["dictionary_anonymous"], seen["dictionary_password"]
    assert anonymous["started"] and not anonymous["attack"]["status"], anonymous
    assert not anonymous["attack"]["enable_accepted"]
    assert password["started"] and password["attack"]["status"], password   # control
    assert password["attack"]["enable_accepted"]
