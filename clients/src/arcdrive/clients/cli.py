"""``arcdrive`` command line: a thin dispatcher over library calls.

Every subcommand lives in ``arcdrive.clients.commands.<module>`` and is imported lazily.
Shell completion (argcomplete): ``eval "$(register-python-argcomplete arcdrive)"`` in the
shell's rc file completes the commands, then the options of the command typed.
"""
from __future__ import annotations

import argparse
import importlib
import importlib.metadata
import importlib.util
import os
import re
import sys
from collections.abc import Sequence

from arcdrive.protocol.errors import ArcdriveError

# subcommand -> (module under arcdrive.clients.commands, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "experiment": ("experiment", "run the paper's experiments (or close-loop) on the twin"),
    "bench": ("bench", "print controller, twin and codec cost figures"),
    "demo": ("demo", "the main job: twin, daemon and client on loopback"),
    "analyze": ("analyze", "fit a model to measured data, trace and add what it lacks"),
    "replay": ("replay", "replay a twin under the axis's controller on a recording; errors and plots"),
    "augment": ("augment", "send the analyzer's law extensions to a running daemon"),
    "serve": ("serve", "run the drive-controller daemon"),
    "twin": ("twin", "serve the digital twin over zenoh or as a virtual CAN drive"),
    "move": ("move", "command a trajectory on a running daemon"),
    "stop": ("stop", "stop the motion on a running daemon"),
    "control": ("control", "enable, disable, clear fault, select law, reset estimates, e-stop"),
    "status": ("status", "print a running daemon's status"),
    "axes": ("axes", "list the axes the reachable daemons serve, with their state"),
    "record": ("record", "record telemetry and estimates to a file"),
    "monitor": ("monitor", "stream telemetry and estimates to rerun"),
    "monitor-snapshot": ("monitor_snapshot", "save the monitor's web viewer as a browser shows it (PNG)"),
    "soak": ("soak", "real-time run with injected faults; report what held"),
    "router": ("router", "run a zenoh router from a JSON5 config"),
}


def _available() -> dict[str, tuple[str, str]]:
    found = {}
    for name, (module, text) in COMMANDS.items():
        if importlib.util.find_spec(f"arcdrive.clients.commands.{module}") is not None:
            found[name] = (module, text)
    return found


def _version() -> str:
    try:
        return importlib.metadata.version("arcdrive-clients")
    except importlib.metadata.PackageNotFoundError:
        return "(not installed)"


COMPLETION_HELP = 'shell completion: eval "$(register-python-argcomplete arcdrive)"'


def _words(argv: Sequence[str]) -> list[str]:
    """The arguments, or while the shell asks for completions the words typed so far."""
    if "_ARGCOMPLETE" not in os.environ:
        return list(argv)
    line = os.environ.get("COMP_LINE", "")[:int(os.environ.get("COMP_POINT", "0") or 0)]
    words = line.split()[1:]
    return words if line.endswith(" ") else words[:-1]   # the word being typed picks nothing


def build_parser(argv: Sequence[str]) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="arcdrive", description="precision motion control of linear motors",
                                     epilog=COMPLETION_HELP)
    parser.add_argument("--version", action="version", version=f"arcdrive {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    available = _available()
    wanted = next((a for a in _words(argv) if not a.startswith("-")), None)
    for name, (module, text) in available.items():
        if name == wanted:
            mod = importlib.import_module(f"arcdrive.clients.commands.{module}")
            mod.register(sub)
            command = sub.choices[name]
            command.description = command.description or text
            _describe(command)
        else:
            sub.add_parser(name, help=text, add_help=False)
    return parser


def _describe(parser: argparse.ArgumentParser) -> None:
    """Every command's help, subcommands included, opens with what it does (its one-line help
    when it has no description), in plain text: the docstrings' ``literal`` marks are dropped."""
    parser.description = re.sub(r"``([^`]+)``", r"\1", parser.description or "") or None
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            helps = {choice.dest: choice.help for choice in action._choices_actions}
            for name, child in action.choices.items():
                child.description = child.description or helps.get(name)
                _describe(child)


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser(argv)
    if "_ARGCOMPLETE" in os.environ:      # the shell asks for completions: answer, then exit
        import argcomplete
        argcomplete.autocomplete(parser)
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    try:
        return int(args.func(args))
    except ArcdriveError as err:
        print(f"arcdrive {args.command}: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
