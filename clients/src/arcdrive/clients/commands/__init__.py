"""One module per ``arcdrive`` subcommand. Each exposes ``register(subparsers)``, which adds
its parser and sets ``func(args) -> int``. Modules are imported only when their command runs,
so a broken optional dependency cannot take down the other commands."""

import argparse


def command_parser(subparsers: argparse._SubParsersAction, name: str, help: str, doc: str | None,
                   **options) -> argparse.ArgumentParser:
    """The subcommand's parser: ``help`` in the command list, the module's docstring ``doc`` as
    its description, printed as written."""
    return subparsers.add_parser(name, help=help, description=doc,
                                 formatter_class=argparse.RawDescriptionHelpFormatter, **options)
