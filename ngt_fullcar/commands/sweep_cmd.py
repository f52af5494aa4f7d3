"""``ngt-fullcar sweep``: comfort against one parameter, in parallel, cached."""

from __future__ import annotations

import argparse

from ..errors import UserError
from ..render import parameter_sweep as render
from ..runner import Runner, check_writable
from ..studies import parameter_sweep as study
from ..sweep import MAX_VALUES, parse_set
from ..simulate import check_resources
from .common import (add_fmu_options, add_run_options, checked_fmu, command_line,
                     spec_from_args)
from .table52_cmd import add_runner_options

HELP = """\
Run one case for each value of one parameter and write DIR/sweep.csv, sweep.json and
sweep.png (rms car-body acceleration and Wz against the parameter).

--set takes SECTION.NAME=START:STOP:COUNT (COUNT values, linearly spaced) or
SECTION.NAME=V1,V2,...; SECTION is fda, vehicle, track_model, contact, track,
solver or run, NAME a field of it (SI units, e.g. fda.k_pi in N/m, run.speed in m/s;
integer fields such as run.seed take integers). The baseline of the same seed runs
too, for the reduction. Runs are cached (--cache), so a repeated or interrupted
sweep only computes what is missing. Every value is checked before the first run.

examples:
  ngt-fullcar sweep --case 2 --set fda.k_pi=20e3:400e3:20 --out out/kpi
  ngt-fullcar sweep --case 5 --set fda.alpha=50,75,100 --duration-s 30 --jobs 2
  ngt-fullcar sweep --case 2 --set run.seed=1:10:10
"""


def register(sub) -> None:
    p = sub.add_parser("sweep", help="sweep one parameter (comfort vs parameter, CSV and plot)",
                       description=HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--case", default="2", help="1..5 (Table 5.1), or baseline (default 2)")
    p.add_argument("--fda", default="native", choices=("native", "fmu"), help="FDA implementation")
    add_fmu_options(p)
    p.add_argument("--set", required=True, dest="spec", metavar="SECTION.NAME=RANGE",
                   help="the parameter and its values, e.g. fda.k_pi=20e3:400e3:20")
    p.add_argument("--max-runs", type=int, default=MAX_VALUES,
                   help=f"the most values --set may ask for (default {MAX_VALUES})")
    p.add_argument("--out", default="out/sweep", metavar="DIR", help="output folder")
    add_runner_options(p)
    add_run_options(p)
    p.set_defaults(func=main)


def main(args) -> int:
    spec = spec_from_args(args, args.case, args.fda, checked_fmu(args.fmu, args.skip_fmu_check) if args.fda == "fmu" else None)
    if args.max_runs < 1:
        raise UserError(f"--max-runs = {args.max_runs} is not allowed: must be an integer >= 1")
    name, values = parse_set(args.spec, args.max_runs)
    runner = Runner(args.cache, args.jobs, args.scheduler)
    runner.check()
    out = check_writable(args.out, "--out")
    specs = study.specs(spec, name, values)          # every value checked before any run
    for s in specs:
        check_resources(s)
    result = study.compute(spec, name, values, runner, command_line(args))
    render.write(result, out)
    for r in result["rows"]:
        print(f"{name} = {r[name]:.6g}: rms {r['rms_acc_z_m_s2']:.4f} m/s^2, Wz {r['wz']:.3f}, "
              f"reduction {r['reduction_pct']:.2f} %")
    print(f"wrote {out / 'sweep.csv'} and {out / 'sweep.png'}")
    return 0
