"""``ngt-fullcar results``: regenerate every file under results/ in dependency order."""

from __future__ import annotations

import argparse

from ..results import STEP_NAMES, STEPS, regenerate
from ..runner import Runner
from .common import command_line
from .table52_cmd import add_runner_options

HELP = """\
Regenerate everything under results/ in dependency order: the quarter-car tables,
the design method, Table 5.2 with its report, the linear sensitivity, FMU versus
native, the band sensitivity and the speed benchmark. Each file states the command
that wrote it; results/MANIFEST.md lists them.

--quick shortens every study (fewer seeds, 20 s runs, coarse grids) and writes to
out/results-quick unless --out is given: a check of the whole chain, not results.

steps: """ + ", ".join(f"{n} ({w})" for n, w, _ in STEPS) + """

examples:
  ngt-fullcar results                          everything (about two hours on 2 cores)
  ngt-fullcar results --quick                  the whole chain in a few minutes
  ngt-fullcar results --only table52,fmu_vs_native
"""


def register(sub) -> None:
    p = sub.add_parser("results", help="regenerate everything under results/ (or --quick)",
                       description=HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--quick", action="store_true", help="shortened studies, into out/results-quick")
    p.add_argument("--only", default=None, metavar="STEP[,STEP]",
                   help=f"run only these steps ({', '.join(STEP_NAMES)})")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="output folder (default results, or out/results-quick with --quick)")
    add_runner_options(p)
    p.set_defaults(func=main)


def main(args) -> int:
    out = args.out or ("out/results-quick" if args.quick else "results")
    only = [s.strip() for s in args.only.split(",") if s.strip()] if args.only else None
    files = regenerate(out, Runner(args.cache, args.jobs, args.scheduler), args.quick, only,
                       command_line(args))
    print(f"wrote {len(files)} files under {out} (see {out}/MANIFEST.md)")
    return 0
