"""``ngt-fullcar report DIR``: rebuild the comfort report from stored runs."""

from __future__ import annotations

import argparse
from pathlib import Path

HELP = """\
Rebuild the comfort report (index.html with PNGs) and the Table 5.2 files from
stored runs: DIR holds run folders (each with summary.json and timeseries.npz),
such as the run cache of `ngt-fullcar table52` (.ngt_cache/runs) or folders
written by `ngt-fullcar run --out`. The run with time series of the lowest seed
gives the per-case pages; all seeds of runs with the same parameters (but for the
seed) give the statistics; runs of other studies in DIR are left out.

example:
  ngt-fullcar report .ngt_cache/runs --out results
"""


def _study_key(run) -> str:
    import json
    p = json.loads(json.dumps(run.summary["params"]))
    p["run"].pop("seed", None)
    return json.dumps(p, sort_keys=True)


def register(sub) -> None:
    p = sub.add_parser("report", help="rebuild the HTML comfort report from stored runs",
                       description=HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("dir", metavar="DIR", help="folder of stored runs")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="where table_5_2.* and report/ go (default: DIR)")
    p.set_defaults(func=main)


def main(args) -> int:
    from ..cli import UserError
    from ..report import write_report
    from ..simulate import RunResult, software_versions
    from ..studies.table52 import analyse, write_tables
    root = Path(args.dir)
    if not root.is_dir():
        raise UserError(f"DIR {str(root)!r} is not a folder")
    runs = [RunResult.load(p.parent) for p in sorted(root.glob("*/summary.json"))]
    if not runs:
        raise UserError(f"no stored runs (*/summary.json) in {str(root)!r}")
    with_series = [r for r in runs if r.series]
    seeds = sorted({r.summary["seed"] for r in (with_series or runs)})
    report_seed = seeds[0]
    # one study only: the runs whose parameters equal the table seed's, but for the seed
    ref = next(r for r in (with_series or runs) if r.summary["seed"] == report_seed)
    runs = [r for r in runs if _study_key(r) == _study_key(ref)]
    modes = sorted({r.summary["fda"] for r in runs} - {"none"}) or ["native"]
    analysis = analyse(runs, modes, report_seed)
    s0 = runs[0].summary
    p = s0["params"]
    meta = {"speed_kmh": s0["speed_kmh"], "duration_s": s0["duration_s"],
            "eval_fraction": p["run"]["eval_fraction"], "step_s": s0["step_s"],
            "psd_vertical": p["track"]["psd_vertical"], "psd_crosslevel": p["track"]["psd_crosslevel"],
            "lambda_min_m": p["track"]["lambda_min"], "lambda_max_m": p["track"]["lambda_max"],
            "layout": p["track"]["layout"], "report_seed": report_seed, "modes": modes,
            "software": s0.get("software", software_versions()), "params": p}
    out = Path(args.out) if args.out else root
    write_tables(out, analysis, meta)
    page = write_report(out / "report", [r for r in runs if r.summary["seed"] == report_seed],
                        analysis, meta)
    print(f"wrote {page} and {out / 'table_5_2.md'} from {len(runs)} runs")
    return 0
