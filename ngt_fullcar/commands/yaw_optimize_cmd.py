"""``ngt-fullcar yaw-optimize``: robust design of the yaw FDA (NSGA-II + time-domain check)."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..render import yaw_fda as render
from ..runner import Runner, check_writable
from ..studies import yaw_optimization as Y
from .common import command_line
from .table52_cmd import add_runner_options

HELP = """\
Can an FDA replace the yaw damper? NSGA-II (pymoo) on the linear model of the car in 3-D
over the yaw FDA's geometry, plunger spring (the series stiffness), plunger mass and
number per side, in the yaw damper's place (docs/studies/yaw_fda.md). Objectives: the
worst linear critical speed over conicity 0.05, 0.2, 0.4 (the quadratic loss at a stroke
amplitude of 0.1 mm), the lateral floor rms at 400 km/h and the force in a curve
transition, each against the conventional damper. Constraints: stable to 440 km/h at
every conicity, 3 sigma stroke within S/2, plunger force below 25 kN. Then designs along
the front, the yaw-matched preset and the conventional car run in the time domain: the
run-down (the loss itself) at conicity 0.05, 0.2, 0.4 and Test Track 3 at 400 and
440 km/h (10 seeds of 100 s, 95 % intervals).

Bounds (defaults: alpha 10-2000, R 0.03-0.075 m, S 0.2-0.73 m, beta 0.2-2, k_pi 1-20 MN/m,
m_pi 1-10 kg, n_per_side 1-2) and settings come from --config FILE.toml:

  [bounds]       alpha = [50, 1500]   n_per_side = [1, 2]
  [constraints]  robust_amplitude = 1e-4   force_max_N = 25e3   stroke_sigmas = 3
  [search]       pop_size = 24  n_gen = 15  n_verify = 3  verify_seeds = 10

Writes OUT/optimization.md, pareto.csv, pareto.png, verified.json. An interrupted search
resumes from its checkpoint beside the run cache, the time-domain runs from the run cache.

examples:
  ngt-fullcar yaw-optimize --quick                 a check of the whole chain (minutes)
  ngt-fullcar yaw-optimize --jobs 2 --out out/yo   the default study
"""


def register(sub) -> None:
    p = sub.add_parser("yaw-optimize", help="robust design of the yaw FDA (NSGA-II)",
                       description=HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--config", metavar="FILE.toml", default=None,
                   help="bounds, constraints and search settings")
    p.add_argument("--quick", action="store_true",
                   help="6 x 2 designs, one verified with one 20 s run per speed")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="output folder (default out/yaw-optimize, out/yaw-optimize-quick with "
                        "--quick)")
    add_runner_options(p)
    p.set_defaults(func=main)


def main(args) -> int:
    out = Path(args.out or ("out/yaw-optimize-quick" if args.quick else "out/yaw-optimize"))
    cmd = command_line(args)
    if args.config:
        cfg = Y.config_from_toml(args.config, command=cmd)
        if args.quick:
            q = Y.quick_config()
            cfg = Y.YawOptConfig(**{**cfg.__dict__, **{k: getattr(q, k) for k in (
                "pop_size", "n_gen", "n_freq", "n_verify", "verify_seeds", "verify_duration_s",
                "decel_kmh_s", "verify_conicities")}})
    else:
        cfg = Y.quick_config(command=cmd) if args.quick else Y.YawOptConfig(command=cmd)
    check_writable(out, "--out")
    runner = Runner(args.cache, args.jobs, args.scheduler)
    runner.check()
    res = Y.compute(cfg, runner, checkpoint=Y.checkpoint_path(runner))
    files = render.write_optimization(res, out)
    for d in res["designs"]:
        worst = min(600.0 if c["time_domain"] is None else c["time_domain"]
                    for c in d["critical_speed_kmh"])
        print(f"{d['label']}: worst run-down critical speed {worst:.0f} km/h")
    print(f"wrote {len(files)} files under {out}")
    return 0
