"""``arcdrive router --config deploy/router.json5``: a zenoh router from a JSON5 config.

The config is the one zenohd would take (listen endpoints, ``transport/auth/usrpwd``,
``transport/link/tls``, ``access_control``); this command opens it as a zenoh session in
router mode, logs one JSON line per event, tells systemd READY=1 (then WATCHDOG=1 while the
session is open) and ends cleanly on SIGTERM or SIGINT. Like the daemon, it refuses to listen
beyond loopback unless the config authenticates (usrpwd dictionary or mutual TLS), or
``--allow-insecure`` is given.

``--fifo-priority N``: SCHED_FIFO for the router's threads, zenoh's included, when the machine
permits it (else a log line, and SCHED_OTHER). A router through which the daemon reaches its
drives carries every exchange and every drive's safety input; on SCHED_OTHER beside a
real-time daemon and real-time twins it waits for whatever CPU they leave, and on a 2-core
host the routed X-Y deployment then left commands and Status queries unanswered
(BENCHMARKS.md, "Routed deployment"). The shipped unit runs it where the twins run.
"""
from __future__ import annotations

import argparse
import json
import logging
from contextlib import closing
from pathlib import Path

PING_S = 1.0  # WATCHDOG=1 period; the unit's WatchdogSec must be several times this
# zenoh's own log (stderr, its format; RUST_LOG overrides): each TLS link accepted, with the
# peer's address and certificate CN, each TLS handshake refused and why, each session whose
# password was refused, right after the accepted link that names the peer
ZENOH_LOG = ("error,zenoh_link_tls::unicast=debug,"
             "zenoh_transport::unicast::establishment::accept=debug")

log = logging.getLogger("arcdrive.router")


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("router", help="run a zenoh router from a JSON5 config")
    p.add_argument("--config", required=True, help="zenoh JSON5 config, see deploy/router.json5")
    p.add_argument("--allow-insecure", action="store_true",
                   help="listen beyond loopback without authentication (isolated networks only)")
    p.add_argument("--fifo-priority", type=int, default=None, metavar="N",
                   help="SCHED_FIFO priority 1-99 for the router's threads when permitted "
                        "(the shipped unit: 20, the twins' priority)")
    p.add_argument("--log-level", default="INFO", choices=("DEBUG", "INFO", "WARNING", "ERROR"))
    p.set_defaults(func=main)


def router_config(path: str | Path, allow_insecure: bool = False):
    """The zenoh.Config of ``path`` in router mode, checked; ConfigError names what is wrong."""
    import zenoh

    from arcdrive.protocol.errors import ConfigError
    from arcdrive.runtime.zenoh_settings import check_exposure

    if not Path(path).is_file():
        raise ConfigError(f"--config {path}: no such file; give the router's JSON5 config "
                          "(deploy/router.json5)")
    try:
        conf = zenoh.Config.from_file(str(path))
        conf.insert_json5("mode", json.dumps("router"))
    except zenoh.ZError as err:
        raise ConfigError(f"--config {path} is not a valid zenoh JSON5 config: {err}") from err
    for warning in check_exposure(lambda k: json.loads(conf.get_json(k)), where="router",
                                  allow_insecure=allow_insecure, source=str(path),
                                  insecure_flag="--allow-insecure"):
        log.warning(warning)
    return conf


def main(args: argparse.Namespace) -> int:
    import zenoh

    from arcdrive.protocol.errors import TransportError
    from arcdrive.runtime.stop_signals import StopSignals
    from arcdrive.service.daemon import jsonlog
    from arcdrive.service.daemon.notify import Notifier
    from arcdrive.protocol.errors import ConfigError
    from arcdrive.runtime import realtime

    jsonlog.setup(getattr(logging, args.log_level))
    if args.fifo_priority is not None and not 1 <= args.fifo_priority <= 99:
        raise ConfigError(f"--fifo-priority {args.fifo_priority}: SCHED_FIFO priorities are 1 "
                          "to 99 (the shipped unit gives 20)")
    zenoh.init_log_from_env_or(ZENOH_LOG)
    conf = router_config(args.config, args.allow_insecure)
    fifo = args.fifo_priority is not None and realtime.apply(None, args.fifo_priority)["fifo"]
    with StopSignals() as stop, closing(Notifier()) as notifier:
        try:
            session = zenoh.open(conf)
        except zenoh.ZError as err:
            raise TransportError(f"router did not start: {str(err).split(' at /')[0]}; check "
                                 "the listen endpoints (port in use?) and the certificate "
                                 "paths of --config") from err
        with session:
            listener = _watch_transports(session)
            acl = json.loads(conf.get_json("access_control/enabled"))
            log.info("router ready", extra={
                "zid": str(session.info.zid()), "config": str(args.config),
                "listen": json.loads(conf.get_json("listen/endpoints")),
                "usrpwd": json.loads(conf.get_json("transport/auth/usrpwd/dictionary_file")) is not None,
                "mtls": bool(json.loads(conf.get_json("transport/link/tls/enable_mtls"))),
                "access_control": bool(acl), "fifo_priority": args.fifo_priority if fifo else None})
            notifier.ready()
            while not stop.wait(PING_S):
                if session.is_closed():
                    raise TransportError("the router's zenoh session closed on its own")
                notifier.watchdog()
            notifier.stopping()
            log.info("router stopping", extra={"signal": True})
            if listener is not None:
                listener.undeclare()
    log.info("router stopped")
    return 0


def _watch_transports(session):
    """Log each session that opens or closes through the router (who connected, as what)."""
    import zenoh

    def on_event(event) -> None:
        t = event.transport
        log.info("session opened" if event.kind == zenoh.SampleKind.PUT else "session closed",
                 extra={"zid": str(t.zid), "whatami": str(t.whatami)})
    try:
        return session.info.declare_transport_events_listener(on_event)
    except (AttributeError, zenoh.ZError):  # older zenoh-python: no transport events
        return None
