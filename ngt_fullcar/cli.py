"""The ``ngt-fullcar`` command line (also ``python -m ngt_fullcar``).

Each subcommand is a module of :mod:`ngt_fullcar.commands` with ``register(subparsers)``
and a handler that calls one public function of the package and prints its result.
Every :class:`~ngt_fullcar.errors.UserError` (bad input, a failed run, a broken FMU, an
unwritable folder) prints one line ``ngt-fullcar: error: ...`` and exits with 2, without
a traceback; Ctrl-C prints ``ngt-fullcar: interrupted`` and exits with 130.
"""

from __future__ import annotations

import argparse
import signal
import sys

from .commands import (bench_cmd, comfort_cmd, contact_cmd, design_cmd, fmu_cmd, optimize_cmd,
                       quarter_cmd, report_cmd, results_cmd, run_cmd, stability_cmd, sweep_cmd,
                       table52_cmd, track_cmd, yaw_cmd)
from .errors import UserError

#: the commands in the order of --help
COMMANDS = (run_cmd, table52_cmd, sweep_cmd, stability_cmd, yaw_cmd, contact_cmd, optimize_cmd,
            report_cmd, results_cmd, track_cmd, comfort_cmd, fmu_cmd, quarter_cmd, design_cmd,
            bench_cmd)

EPILOG = """\
examples:
  ngt-fullcar table52                       reproduce the study's Table 5.2 (results/)
  ngt-fullcar run --case baseline --out out/base
  ngt-fullcar run --case 2 --fda fmu --duration-s 20 --out out/c2fmu
  ngt-fullcar results --quick               every study, shortened, into out/results-quick
  ngt-fullcar run --model 3d --conicity 0.1 --out out/lat   the car in 3-D (lateral)
  ngt-fullcar stability --vehicle mb1 --time-domain         critical speed (hunting)
  ngt-fullcar contact --out out/contact     S1002 on 60E1: contact functions, conicity
  ngt-fullcar optimize --quick              robust FDA design (NSGA-II), shortened
  ngt-fullcar track --psd vertical-high --length-m 2000 --out profile.csv --plot profile.png
  ngt-fullcar comfort accel.csv --time-column t --columns az
  ngt-fullcar fmu build                     build the FDA FMU from fda_fmu/
  ngt-fullcar <command> --help              options of one command

Errors are one line and exit code 2; Ctrl-C exits with 130. Results that a command
writes say which command wrote them.
"""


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
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for mod in COMMANDS:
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
    # SIGTERM (a kill, a scheduler) ends the run like Ctrl-C: one line, nothing half-written
    signal.signal(signal.SIGTERM, signal.default_int_handler)
    try:
        return int(args.func(args) or 0)
    except UserError as exc:
        msg = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        print(f"ngt-fullcar: error: {msg}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("ngt-fullcar: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
