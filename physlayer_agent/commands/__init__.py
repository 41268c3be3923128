"""One module per ``physlayer`` subcommand: ``register(subparsers)`` and ``run(args)``."""
