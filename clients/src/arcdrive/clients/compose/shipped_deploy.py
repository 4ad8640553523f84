"""The shipped ``deploy/`` files, on this host: ``deploy_dir()`` finds them, ``localized``
writes one with this host's paths and a loopback port, ``unit_args`` reads a unit's command.

``deploy/`` is found at $ARCDRIVE_DEPLOY, else below the working directory, else in the
source checkout this file sits in. ``localized`` rewrites the installed paths (the
certificates and identity configs under /etc/arcdrive, the state under /var/lib/arcdrive) to
a directory of the caller's and the router's address to ``localhost:PORT``; every other line
stays as shipped, the real-time settings included.
"""
from __future__ import annotations

import os
import subprocess
from pathlib import Path

from arcdrive.protocol.errors import ConfigError

DEPLOY_ENV = "ARCDRIVE_DEPLOY"
ROUTER_UNIT = "arcdrive-router.service"
IDENTITIES = ("daemon", "twin-x", "twin-y", "operator", "viewer")   # deploy/zenoh/<identity>.json5
_CHECKOUT = Path(__file__).resolve().parents   # …/clients/src/arcdrive/clients/compose/<this>


def deploy_dir() -> Path:
    """The shipped deploy/ folder; ConfigError, saying where it looked, when none is found."""
    if os.environ.get(DEPLOY_ENV):
        candidates = [Path(os.environ[DEPLOY_ENV])]
    else:
        candidates = [Path.cwd() / "deploy"] + ([_CHECKOUT[5] / "deploy"] if len(_CHECKOUT) > 5 else [])
    for path in candidates:
        if (path / "router.json5").is_file():
            return path
    raise ConfigError(f"the shipped deploy/ folder was not found (looked at "
                      f"{', '.join(map(str, candidates))}); run from the repository root or set "
                      f"{DEPLOY_ENV}=/path/to/deploy")


def localized(name: str, tmp: Path, port: int, certs: Path) -> Path:
    """deploy/<name> written below ``tmp`` (same relative path) with this host's paths:
    certificates from ``certs``, identity configs in tmp/zenoh, state in tmp/var, the router
    at localhost:``port``."""
    text = (deploy_dir() / name).read_text()
    for old, new in (("/etc/arcdrive/certs/", f"{certs}/"), ("/etc/arcdrive/zenoh/", f"{tmp}/zenoh/"),
                     ("/var/lib/arcdrive/", f"{tmp}/var/"),
                     ("tls/arcdrive-router:7447", f"tls/localhost:{port}"),
                     ("tls/0.0.0.0:7447", f"tls/127.0.0.1:{port}")):
        text = text.replace(old, new)
    out = tmp / name
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    return out


def unit_args(unit: str) -> list[str]:
    """The arguments after ``arcdrive`` in deploy/<unit>'s ExecStart."""
    for line in (deploy_dir() / unit).read_text().splitlines():
        if line.startswith("ExecStart="):
            return line.split()[1:]
    raise ConfigError(f"deploy/{unit} has no ExecStart= line")


def router_unit_args(config: Path) -> list[str]:
    """The router's arguments as its unit gives them (after ``arcdrive router``), with
    ``config`` for the unit's config file."""
    args = unit_args(ROUTER_UNIT)[1:]
    args[args.index("--config") + 1] = str(config)
    return args


def make_certs(out: Path) -> Path:
    """The shipped make-certs.sh's CA and identities (twin-x, twin-y) in ``out``."""
    done = subprocess.run(["sh", str(deploy_dir() / "make-certs.sh"), str(out)],
                          capture_output=True, text=True, timeout=120)
    if done.returncode != 0:
        raise ConfigError(f"deploy/make-certs.sh failed ({done.returncode}): {done.stderr[-400:]}")
    return out
