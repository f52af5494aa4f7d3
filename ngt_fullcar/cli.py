"""The ``ngt-fullcar`` command line (also ``python -m ngt_fullcar``).

Each subcommand is a module of ``ngt_fullcar.commands`` with ``register(subparsers)``
and a handler that calls one public function of the package and prints its result.
Every ``ngt_fullcar.errors.UserError`` (bad input, a failed run, a broken FMU, an
unwritable folder) prints one line ``ngt-fullcar: error: ...`` and exits with 2, without
a traceback; Ctrl-C prints ``ngt-fullcar: interrupted`` and exits with 130.
"""

from __future__ import annotations

import argparse
import importlib
import signal
import sys

from .errors import UserError, shorten

#: the commands in the order of --help: name, module of ngt_fullcar.commands, one line.
#: A command's module (and what it imports: Exudyn, scipy, matplotlib) is loaded only
#: when that command runs, so that ``ngt-fullcar --help`` answers at once.
COMMANDS = (
    ("run", "run_cmd", "one full-car run (baseline or an FDA case)"),
    ("table52", "table52_cmd", "reproduce Table 5.2 with confidence intervals and a report"),
    ("sweep", "sweep_cmd", "sweep one parameter (comfort vs parameter, CSV and plot)"),
    ("stability", "stability_cmd", "critical speed of the car in 3-D (hunting)"),
    ("yaw-study", "yaw_cmd", "the FDA as a yaw damper (stability, comfort, curving)"),
    ("yaw-optimize", "yaw_optimize_cmd", "robust design of the yaw FDA (NSGA-II)"),
    ("contact", "contact_cmd", "contact geometry and equivalent conicity of a wheel-rail pair"),
    ("optimize", "optimize_cmd", "robust multi-objective FDA design (NSGA-II)"),
    ("active-robust", "active_cmd", "the scheduled active FDA, searched in the time domain"),
    ("report", "report_cmd", "rebuild a study's markdown, plots and HTML from its result"),
    ("results", "results_cmd", "regenerate everything under results/ (or --quick)"),
    ("track", "track_cmd", "synthesize track irregularities (ERRI B176) and show the Test "
                           "Track 3 layout"),
    ("comfort", "comfort_cmd", "Sperling Wz and EN 12299 comfort of accelerations in a CSV file"),
    ("fmu", "fmu_cmd", "build and check the FDA FMU"),
    ("quarter", "quarter_cmd", "quarter-car run (road, mb1, ngt) or the study's quarter-car "
                               "tables"),
    ("design", "design_cmd", "tune the FDA's k_pi (equal peaks) on a quarter car"),
    ("bench", "bench_cmd", "speed benchmark: ratios to the limit anchor, memory"),
)
NAMES = tuple(c[0] for c in COMMANDS)


def command_module(name: str):
    """The module of command ``name`` (imported now)."""
    mod = dict((c[0], c[1]) for c in COMMANDS)[name]
    return importlib.import_module(f"ngt_fullcar.commands.{mod}")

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


def build_parser(only: str | None = "*") -> argparse.ArgumentParser:
    """The parser: every command registered (``only="*"``), or only ``only`` with the others
    listed by name and one line (``None``: none registered, for the top-level --help)."""
    parser = _Parser(
        prog="ngt-fullcar",
        description="High-speed railway car with Fluid Dynamic Absorbers (FDA): Exudyn full-car "
                    "model on Test Track 3, FDA as native element or FMU, ride comfort (Sperling "
                    "Wz, EN 12299).",
        epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name, _, line in COMMANDS:
        if only == "*" or only == name:
            command_module(name).register(sub)
        else:
            sub.add_parser(name, help=line, add_help=False)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(argv[0] if argv and argv[0] in NAMES else None)
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse already printed its one-line usage error
        return int(exc.code or 0)
    if not getattr(args, "func", None):
        parser.print_help()
        return 0
    args._argv = argv                      # what the outputs name as their command
    # SIGTERM (a kill, a scheduler) ends the run like Ctrl-C: one line, nothing half-written
    signal.signal(signal.SIGTERM, signal.default_int_handler)
    return _run(args)


def _run(args) -> int:
    """``args.func(args)``, its failures as one line and an exit code."""
    try:
        return int(args.func(args) or 0)
    except UserError as exc:
        msg = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        _say(f"ngt-fullcar: error: {msg}")
        return 2
    except KeyboardInterrupt:
        _say("ngt-fullcar: interrupted")
        return 130
    # the last resort: what no check foresaw is still one line and exit 2
    except MemoryError:
        _say("ngt-fullcar: error: out of memory: shorten the run or lower its sizes "
             "(see the limits in docs/reliability.md)")
        return 2
    except RecursionError:
        _say("ngt-fullcar: error: an input nests too deeply (more than a few levels)")
        return 2
    except OSError as exc:
        where = f": {shorten(exc.filename)}" if exc.filename else ""
        _say(f"ngt-fullcar: error: {exc.strerror or type(exc).__name__}{where}")
        return 2


def _say(line: str) -> None:
    """Print ``line`` on stderr on a line of its own: a progress bar still open is closed
    first (it would otherwise share the line)."""
    tq = sys.modules.get("tqdm.std")
    for bar in list(getattr(getattr(tq, "tqdm", None), "_instances", ()) or ()):
        try:
            bar.close()
        except Exception:  # noqa: BLE001 - a bar that cannot close must not hide the error
            pass
    print(line, file=sys.stderr)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
