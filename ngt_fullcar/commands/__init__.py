"""Subcommands of ``ngt-fullcar``: one module each, with ``register(subparsers)``."""
