"""``arcdrive serve --config FILE.toml``: the drive-controller daemon (thin: parse, call)."""
from __future__ import annotations

import argparse
import logging


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("serve", help="run the drive-controller daemon")
    p.add_argument("--config", required=True, help="daemon config (TOML), see deploy/axis-x.toml")
    p.add_argument("--log-level", default="INFO", choices=("DEBUG", "INFO", "WARNING", "ERROR"))
    p.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    from arcdrive.service.config import load_config
    from arcdrive.service.daemon import jsonlog
    from arcdrive.service.daemon.main import run_foreground

    jsonlog.setup(getattr(logging, args.log_level))
    return run_foreground(load_config(args.config))
