"""``arcdrive monitor-snapshot``: the picture of the monitor's web viewer, as a browser shows it.

    arcdrive monitor-snapshot (--web PORT | --url URL) --out FILE.png [--timeout-s 180]
                              [--settle-s 30]

Opens the page of a running ``arcdrive monitor --web PORT`` in headless Chromium (Debian's
package) and saves its picture once the viewer has drawn the monitor's panels (their estimate
colour is in the picture) and holds still for 3 s, or ``--settle-s`` after it first drew them
(a live stream keeps it moving). A plain ``chromium --headless --screenshot`` cannot: it
shoots at the page's load event, before the viewer has started. Exits 0 with the PNG written; 2 when chromium is not installed or an option is not accepted; 4
when the viewer has not drawn the monitor within ``--timeout-s`` (the message says what the
page showed).
"""
from __future__ import annotations

import argparse
import sys
import urllib.parse
from pathlib import Path

from arcdrive.protocol.errors import ArcdriveError, ConfigError
from arcdrive.clients.api.cli_args import EXIT_ERROR, EXIT_OK, exit_code_of, positive_float
from arcdrive.clients.commands import command_parser
from arcdrive.clients.monitor import snapshot
from arcdrive.clients.monitor.browser import chromium_path
from arcdrive.clients.monitor.viewer import web_viewer_url


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = command_parser(subparsers, "monitor-snapshot",
                            "save the monitor's web viewer as a browser shows it (PNG)", __doc__)
    page = parser.add_mutually_exclusive_group(required=True)
    page.add_argument("--web", type=int, metavar="PORT",
                      help="the page of `arcdrive monitor --web PORT` on this machine")
    page.add_argument("--url", metavar="URL", help="the page's full http:// address")
    parser.add_argument("--out", required=True, type=Path, metavar="FILE.png",
                        help="where the picture goes (its folder must exist)")
    parser.add_argument("--timeout-s", type=positive_float, default=180.0, metavar="T",
                        help="fail when the viewer has not drawn within T s (default 180)")
    parser.add_argument("--settle-s", type=positive_float, default=snapshot.SETTLE_S, metavar="T",
                        help="save the picture T s after the viewer first drew the monitor, even "
                             f"if it still moves (default {snapshot.SETTLE_S:g})")
    parser.set_defaults(func=run)


def _url(args: argparse.Namespace) -> str:
    if args.web is not None:
        if not 1024 <= args.web <= 65534:
            raise ConfigError(f"--web {args.web}; accepted: the port given to monitor --web, "
                              "1024..65534")
        return web_viewer_url(args.web)[0]
    if urllib.parse.urlsplit(args.url).scheme not in ("http", "https"):
        raise ConfigError(f"--url {args.url!r}; accepted: an http:// or https:// address, as "
                          "monitor --web prints it")
    return args.url


def run(args: argparse.Namespace) -> int:
    try:
        url = _url(args)
        if not args.out.parent.is_dir():
            raise ConfigError(f"--out {args.out}: no folder {args.out.parent}; accepted: a file "
                              "in an existing folder")
        chromium_path()
        took_s = snapshot.take(url, args.out, args.timeout_s, args.settle_s)
    except ArcdriveError as err:
        return exit_code_of("monitor-snapshot", err)
    except OSError as err:
        print(f"arcdrive monitor-snapshot: {err}", file=sys.stderr)
        return EXIT_ERROR
    print(f"saved {args.out} ({took_s:.1f} s after the page opened)")
    return EXIT_OK
