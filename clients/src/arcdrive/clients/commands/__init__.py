"""One module per ``arcdrive`` subcommand. Each exposes ``register(subparsers)``, which adds
its parser and sets ``func(args) -> int``. Modules are imported only when their command runs,
so a broken optional dependency cannot take down the other commands."""
