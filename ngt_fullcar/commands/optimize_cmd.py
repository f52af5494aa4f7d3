"""``ngt-fullcar optimize``: robust multi-objective FDA design (NSGA-II + time-domain check)."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..render import optimization as render
from ..runner import Runner, check_writable
from ..studies import optimization as O
from .common import command_line
from .table52_cmd import add_runner_options

HELP = """\
Search the FDA design space for designs that improve ride comfort on any track: NSGA-II
(pymoo) on the quasi-linear full car, objectives = the worst case over nine scenarios
(bands 3-25, 3-70, 3-150 m at 400 and 440 km/h with the rigid car body; the flexible car
body with its first bending at 8, 10 and 12 Hz in 3-150 m at 440 km/h) of the centre floor
rms, the worst floor point and the dynamic wheel force, each as a ratio to the
conventional car; constraints:
3 sigma stroke within S/2 and 3 sigma plunger force below 25 kN. Then 8 designs along the
Pareto front, the best robust one and the five Table 5.1 designs run in the nonlinear
time domain (10 seeds of 100 s per scenario, common random numbers, 95 % intervals).

Bounds (defaults: alpha 10-200, R 0.03-0.075 m, S 0.2-0.73 m, beta 0.2-2, k_pi 5-600 kN/m,
m_pi 0.1-2 kg) and settings come from --config FILE.toml:

  [bounds]       alpha = [20, 150]   n_per_point = [1, 2]   c_secondary = [5e3, 3e4]
  [constraints]  stroke_sigmas = 3   plunger_force_max_N = 25e3
  [robust]       robust = "worst"    (or "mean_k_sd" with k = 1)
  [search]       pop_size = 32  n_gen = 20  n_freq = 200  n_verify = 8  verify_seeds = 10
                 verify_duration_s = 100  (simulated time of each time-domain run)

Writes OUT/optimization/optimization.md, pareto.csv, pareto.png, verified.json. An
interrupted search resumes from its checkpoint in the cache folder (one per generation,
kept only for the same study), the time-domain runs from the run cache.

examples:
  ngt-fullcar optimize                       the default study (about an hour on 2 cores)
  ngt-fullcar optimize --quick               a check of the whole chain (minutes)
  ngt-fullcar optimize --config fda_l.toml   Table 2.2's FDA-L space, say
"""


def register(sub) -> None:
    p = sub.add_parser("optimize", help="robust multi-objective FDA design (NSGA-II)",
                       description=HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--config", metavar="FILE.toml", default=None,
                   help="bounds, constraints, robustness and search settings")
    p.add_argument("--quick", action="store_true",
                   help="2 scenarios, 12 x 4 designs, 2 verified with 2 seeds of 20 s")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="output folder (default results, or out/optimize-quick with --quick)")
    add_runner_options(p)
    p.set_defaults(func=main)


def main(args) -> int:
    out = Path(args.out or ("out/optimize-quick" if args.quick else "results"))
    cmd = command_line(args)
    if args.config:
        cfg = O.config_from_toml(args.config, command=cmd)
        if args.quick:
            q = O.quick_config()
            cfg = O.OptimizationConfig(**{**cfg.__dict__, "scenarios": q.scenarios,
                                          "pop_size": q.pop_size, "n_gen": q.n_gen,
                                          "n_freq": q.n_freq, "n_verify": q.n_verify,
                                          "verify_seeds": q.verify_seeds,
                                          "verify_duration_s": q.verify_duration_s})
    else:
        cfg = O.quick_config(command=cmd) if args.quick else O.OptimizationConfig(command=cmd)
    check_writable(out / "optimization", "--out")
    runner = Runner(args.cache, args.jobs, args.scheduler)
    runner.check()
    res = O.compute(cfg, runner, checkpoint=O.checkpoint_path(runner))
    files = render.write(res, out)
    best = next((d for d in res["designs"] if d["best_robust"]), None)
    if best is not None:
        worst = min(v["reduction_mean_pct"] for v in best["time_domain"].values())
        print(f"best robust design: alpha {best['fda']['alpha']:.4g}, R {best['fda']['R']:.3g} m, "
              f"S {best['fda']['stroke']:.3g} m, k_pi {best['fda']['k_pi']:.4g} N/m; worst "
              f"time-domain reduction of the centre floor rms {worst:+.2f} %")
    print(f"wrote {len(files)} files under {out / 'optimization'}")
    return 0
