"""The ``ngt-fullcar`` command line (also ``python -m ngt_fullcar``).

Each subcommand lives in :mod:`ngt_fullcar.commands` as a module with
``register(subparsers)``; its handler returns an exit code. Bad input raises
:class:`~ngt_fullcar.parameters.ParameterError` (or :class:`UserError`), which
prints one line ``ngt-fullcar: error: ...`` and exits 2, without a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from .parameters import ParameterError

# order as shown in --help
COMMAND_MODULES = ("run", "table52", "sweep", "report", "track", "comfort", "fmu",
                   "quarter", "design", "bench")

EPILOG = """\
examples:
  ngt-fullcar table52                       reproduce the study's Table 5.2 (results/)
  ngt-fullcar run --case baseline --out out/base
  ngt-fullcar run --case 2 --fda fmu --duration-s 20 --out out/c2fmu
  ngt-fullcar track --psd vertical-high --length-m 2000 --out profile.csv --plot profile.png
  ngt-fullcar comfort accel.csv --time-column t --columns az
  ngt-fullcar fmu build                     build the FDA FMU from fda_fmu/
  ngt-fullcar <command> --help              options of one command
"""


class UserError(Exception):
    """A problem with the user's input that is reported as one line (exit 2)."""


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors: ``ngt-fullcar run: error: ...`` and exit 2."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="ngt-fullcar",
        description="High-speed railway car with Fluid Dynamic Absorbers (FDA): Exudyn full-car "
                    "model on Test Track 3, FDA as native element or FMU, ride comfort (Sperling "
                    "Wz, EN 12299).",
        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMAND_MODULES:
        try:
            mod = importlib.import_module(f"ngt_fullcar.commands.{name}_cmd")
        except ModuleNotFoundError as exc:
            if exc.name == f"ngt_fullcar.commands.{name}_cmd":
                continue  # command not built yet
            raise
        mod.register(sub)
    return parser



def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse already printed its one-line usage error
        return int(exc.code or 0)
    if not getattr(args, "func", None):
        parser.print_help()
        return 0
    try:
        return int(args.func(args) or 0)
    except (ParameterError, UserError, FileNotFoundError) as exc:
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        print(f"ngt-fullcar: error: {msg}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("ngt-fullcar: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
