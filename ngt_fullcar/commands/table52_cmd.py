"""``ngt-fullcar table52``: reproduce the study's Table 5.2 (same as scenarios/table_5_2.py)."""

from __future__ import annotations

import argparse

import numpy as np

from .run_cmd import add_run_options, params_from_args

HELP = """\
Run the baseline and the five FDA designs of Table 5.1 on Test Track 3 (440 km/h,
100 s), with the FDA native and as FMU, for N irregularity seeds (common random
numbers: every case of a seed sees the same track). The first seed gives the
table row and runs every --modes entry; the further seeds give the mean and the
95 % confidence interval of each reduction and run --mc-modes (default native). Writes results/table_5_2.md,
.csv, .json and the comfort report results/report/index.html.

Runs are cached by a hash of (parameters, settings, code version) under --cache;
an interrupted study resumes without recomputing finished runs.

examples:
  ngt-fullcar table52                          the full study (10 seeds, native and FMU)
  ngt-fullcar table52 --seeds 2 --duration-s 20 --out /tmp/t52
  ngt-fullcar table52 --speed-kmh 400          the design speed of Table B.1
  ngt-fullcar table52 --scheduler tcp://host:8786   on a Dask cluster
"""


def register(sub) -> None:
    p = sub.add_parser("table52", help="reproduce Table 5.2 with confidence intervals and a report",
                       description=HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--seeds", type=int, default=10, help="number of irregularity seeds (default 10)")
    p.add_argument("--first-seed", type=int, default=1, help="seed of the table row (default 1)")
    p.add_argument("--modes", default="native,fmu",
                   help="FDA implementations, comma separated: native, fmu (default both)")
    p.add_argument("--mc-modes", default="native",
                   help="FDA implementations for the seeds after the first (default native; "
                        "'all' runs every --modes entry for every seed)")
    p.add_argument("--jobs", type=int, default=None, help="worker processes (default: all cores)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="Dask scheduler address; needs pip install 'ngt_fullcar[dask]'")
    p.add_argument("--cache", default=".ngt_cache/runs", metavar="DIR",
                   help="run cache (default .ngt_cache/runs)")
    p.add_argument("--fmu", default=None, metavar="PATH", help="FMU to use (default: ours)")
    p.add_argument("--out", default="results", metavar="DIR", help="output folder (default results)")
    p.add_argument("--no-report", action="store_true", help="skip the HTML report")
    add_run_options(p)
    p.set_defaults(func=main, speed_kmh=440.0, duration_s=100.0)


def main(args) -> int:
    from ..studies.table52 import run_table52
    args.seed = args.first_seed
    params, _ = params_from_args(args)
    modes = tuple(m.strip() for m in args.modes.split(",") if m.strip())
    an = run_table52(args.out, seeds=args.seeds, speed_kmh=params.run.speed * 3.6,
                     duration_s=params.run.duration, modes=modes, jobs=args.jobs,
                     scheduler=args.scheduler, cache_dir=args.cache, params=params,
                     fmu_path=args.fmu, report=not args.no_report,
                     mc_modes=None if args.mc_modes == "all" else
                     tuple(m.strip() for m in args.mc_modes.split(",") if m.strip()))
    for r in an["rows"]:
        st = an["stats"].get(f"{r['case']}/{r['fda']}", {})
        red = "" if r["reduction_pct"] is None else (
            f" reduction {r['reduction_pct']:5.2f} % (study {r['study_reduction_pct']:.2f} %)"
            + ("" if not np.isfinite(st.get("reduction_ci95_pct") or float("nan")) else
               f", mean over seeds {st['reduction_mean_pct']:.2f} +- {st['reduction_ci95_pct']:.2f} %"))
        print(f"{r['case']:8s} {r['fda']:6s} rms {r['rms_acc_z_m_s2']:.4f} (study "
              f"{r['study_rms_acc_z_m_s2']:.4f}) Wz {r['wz']:.2f} (study {r['study_wz']:.2f}){red}")
    print(f"wrote {args.out}/table_5_2.md" + ("" if args.no_report else f" and {args.out}/report/index.html"))
    return 0
