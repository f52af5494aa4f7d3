"""``ngt-fullcar table52``: reproduce the study's Table 5.2 (same as scenarios/table_5_2.py)."""

from __future__ import annotations

import argparse

from ..errors import UserError
from ..render import table52 as render
from ..runner import Runner, check_writable
from ..studies import table52 as study
from ..simulate import check_resources
from ..spec import RunSpec
from .common import (add_fmu_options, add_run_options, checked_fmu, command_line,
                     spec_from_args, toml_from_args)

HELP = """\
Run the baseline and the five FDA designs of Table 5.1 on Test Track 3 (440 km/h,
100 s), with the FDA native and as FMU, for N irregularity seeds (common random
numbers: every case of a seed sees the same track). The first seed gives the
table row and runs every --modes entry; the further seeds give the mean and the
95 % confidence interval of each reduction and run --mc-modes (default native).
Writes OUT/table_5_2.md, .csv, .json and the comfort report OUT/report/index.html.

Parameters come from the defaults, then --params FILE.toml (an [fda] table changes
every Table 5.1 design), then the flags. Runs are cached by a hash of the run and
of the code that computes it (--cache); an interrupted study resumes without
recomputing finished runs.

examples:
  ngt-fullcar table52                          the full study (10 seeds, native and FMU)
  ngt-fullcar table52 --quick                  1 seed, 20 s, native only (a smoke test)
  ngt-fullcar table52 --seeds 2 --duration-s 20 --out /tmp/t52
  ngt-fullcar table52 --speed-kmh 400          the design speed of Table B.1
  ngt-fullcar table52 --scheduler tcp://host:8786   on a Dask cluster
"""


def add_runner_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--jobs", type=int, default=None, help="worker processes (default: all cores)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="Dask scheduler address; needs pip install 'ngt_fullcar[dask]'")
    p.add_argument("--cache", default=".ngt_cache/runs", metavar="DIR",
                   help="run cache (default .ngt_cache/runs)")


def register(sub) -> None:
    p = sub.add_parser("table52", help="reproduce Table 5.2 with confidence intervals and a report",
                       description=HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--seeds", type=int, default=10, help="number of irregularity seeds (default 10)")
    p.add_argument("--first-seed", type=int, default=None, dest="seed",
                   help="seed of the table row (default 1)")
    p.add_argument("--modes", default="native,fmu",
                   help="FDA implementations, comma separated: native, fmu (default both)")
    p.add_argument("--mc-modes", default=None,
                   help="FDA implementations for the seeds after the first (default native, "
                        "or the first of --modes without native; 'all' runs every --modes "
                        "entry for every seed)")
    p.add_argument("--quick", action="store_true",
                   help="1 seed, 20 s, native only: checks the whole chain in about a minute")
    add_fmu_options(p)
    p.add_argument("--out", default=None, metavar="DIR",
                   help="output folder (default results; out/table52-quick with --quick, so "
                        "that a check never overwrites the committed results)")
    p.add_argument("--no-report", action="store_true", help="skip the HTML report")
    add_runner_options(p)
    add_run_options(p, seed=False)
    p.set_defaults(func=main)


def config_from_args(args) -> study.Table52Config:
    """The study's configuration: defaults -> --params -> flags (-> --quick)."""
    if args.quick:
        args.seeds, args.modes, args.mc_modes = 1, "native", "native"
        if args.duration_s is None:
            args.duration_s = 20.0
    if args.seed is not None and not 0 <= args.seed < 2 ** 32:
        raise UserError(f"--first-seed = {args.seed} is not allowed: must be an integer in "
                        "[0, 2^32)")
    toml = toml_from_args(args) or {}
    # the [fda] table changes every design; the common parameters come from the rest
    spec = spec_from_args(args, "baseline", toml={k: v for k, v in toml.items() if k != "fda"})
    modes = tuple(m.strip() for m in args.modes.split(",") if m.strip())
    if args.mc_modes is None:   # native where it runs, else what --modes gives
        mc = ("native",) if "native" in modes else modes[:1]
    else:
        mc = None if args.mc_modes == "all" else tuple(m.strip() for m in args.mc_modes.split(",")
                                                       if m.strip())
    fmu = checked_fmu(args.fmu, args.skip_fmu_check) if "fmu" in modes else None
    cfg = study.Table52Config(params=spec.params, fda_overrides=toml.get("fda"), seeds=args.seeds,
                              modes=modes, mc_modes=mc, fmu=fmu, command=command_line(args))
    check_resources(RunSpec(cfg.params.replace(fda=None)))
    return cfg


def main(args) -> int:
    cfg = config_from_args(args)
    runner = Runner(args.cache, args.jobs, args.scheduler)
    runner.check()
    out = check_writable(args.out or ("out/table52-quick" if args.quick else "results"), "--out")
    result = study.compute(cfg, runner)
    stem = study.stem_for(cfg.params)
    flex = stem != "table_5_2"
    render.write(result, out, None if args.no_report else
                 runner.stored, stem=stem,
                 title="Table 5.2 with the flexible car body" if flex else "Table 5.2 reproduced")
    for r in result["rows"]:
        st = result["stats"].get(f"{r['case']}/{r['fda']}", {})
        red = "" if r["reduction_pct"] is None else (
            f" reduction {r['reduction_pct']:5.2f} % (study {r['study_reduction_pct']:.2f} %)"
            + ("" if st.get("reduction_ci95_pct") is None or st["n_seeds"] < 2 else
               f", mean over seeds {st['reduction_mean_pct']:.2f} +- {st['reduction_ci95_pct']:.2f} %"))
        print(f"{r['case']:8s} {r['fda']:6s} rms {r['rms_acc_z_m_s2']:.4f} (study "
              f"{r['study_rms_acc_z_m_s2']:.4f}) Wz {r['wz']:.2f} (study {r['study_wz']:.2f}){red}")
    report_dir = "report" if not flex else f"report_{stem}"
    print(f"wrote {out}/{stem}.md" + ("" if args.no_report else f" and {out}/{report_dir}/index.html"))
    return 0
