"""``ngt-fullcar active-robust``: the scheduled active FDA, searched in the time domain."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..render import active_robust as render
from ..runner import Runner, check_writable
from ..studies import active_robust as A
from .common import command_line
from .table52_cmd import add_runner_options

HELP = """\
Search an active FDA whose area ratio alpha follows the excitation (controller
"scheduled": alpha_low while the stroke rate's energy is mostly above a split frequency,
the short waves; alpha_high while the low-frequency share passes a threshold, the long
waves), against the robust passive FDA of `ngt-fullcar optimize`.

NSGA-II (pymoo) over the geometry (R, S, beta, k_pi, m_pi), alpha_low, alpha_high and the
controller (window, split frequency, threshold). Each candidate runs in the nonlinear time
domain in the nine scenarios of the robust set, with common random numbers. Objectives:
the worst margin over the passive design across the scenarios, and the mean margin in the
rigid car's 3-150 m scenarios. Then the best designs get 10 seeds of 100 s, the best fixed
alpha per scenario is found for their geometry (the oracle bound), and the best design runs
on a mixed track (short waves, then the full band).

The passive references come from --passive (default results/optimization/verified.json):
its best robust design, and the same geometry at the largest alpha of its front.

Writes OUT/active_robust/active_robust.md, verified.json, active_robust.json and plots.
Every run is cached, and the search checkpoints each generation: an interrupted study
resumes where it stopped.

examples:
  ngt-fullcar active-robust --quick          a check of the whole chain (minutes)
  ngt-fullcar active-robust --jobs 2         the study (about 1.5 hours on 2 cores)
  ngt-fullcar active-robust --pop-size 24 --n-gen 10 --scheduler tcp://host:8786
"""


def register(sub) -> None:
    p = sub.add_parser("active-robust", help="the scheduled active FDA, searched in the time "
                       "domain", description=HELP,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--quick", action="store_true",
                   help="2 scenarios, 4 x 2 designs of 20 s runs, 2 verification seeds")
    p.add_argument("--passive", default=str(A.PASSIVE_RESULT), metavar="FILE",
                   help="verified.json of the passive optimization (default %(default)s)")
    p.add_argument("--pop-size", type=int, default=None,
                   help="NSGA-II population (default 16; 4 with --quick)")
    p.add_argument("--n-gen", type=int, default=None,
                   help="NSGA-II generations (default 6; 2 with --quick)")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="output folder (default results, or out/active-quick with --quick)")
    add_runner_options(p)
    p.set_defaults(func=main)


def main(args) -> int:
    out = Path(args.out or ("out/active-quick" if args.quick else "results"))
    ref, high = A.references(Path(args.passive))
    kw = {k: v for k, v in (("pop_size", args.pop_size), ("n_gen", args.n_gen)) if v is not None}
    cmd = command_line(args)
    cfg = (A.quick_config(ref, high, command=cmd, **kw) if args.quick
           else A.ActiveRobustConfig(reference=ref, high_alpha=high, command=cmd, **kw))
    check_writable(out / "active_robust", "--out")
    runner = Runner(args.cache, args.jobs, args.scheduler)
    runner.check()
    res = A.compute(cfg, runner, checkpoint=A.checkpoint_path(runner))
    files = render.write(res, out)
    for line in render.answer_lines(res):
        print(line)
    print(f"wrote {len(files)} files under {out / 'active_robust'}")
    return 0
