"""``ngt-fullcar sweep``: comfort against one parameter, in parallel, cached."""

from __future__ import annotations

import argparse
import csv
import io
from pathlib import Path

from .run_cmd import add_run_options, fda_for_case, params_from_args

HELP = """\
Run one case for each value of one parameter and write DIR/sweep.csv and
DIR/sweep.png (rms car-body acceleration and Wz against the parameter).

--set takes SECTION.NAME=START:STOP:COUNT (COUNT values, linearly spaced) or
SECTION.NAME=V1,V2,...; SECTION is fda, vehicle, track_model, contact, track,
solver or run, NAME a field of it (units SI, e.g. fda.k_pi in N/m, run.speed in m/s).
The baseline of the same seed runs too, for the reduction. Runs are cached
(--cache), so a repeated or interrupted sweep only computes what is missing.

examples:
  ngt-fullcar sweep --case 2 --set fda.k_pi=20e3:400e3:20 --out out/kpi
  ngt-fullcar sweep --case 5 --set fda.alpha=50,75,100 --duration-s 30 --jobs 2
"""


def register(sub) -> None:
    p = sub.add_parser("sweep", help="sweep one parameter (comfort vs parameter, CSV and plot)",
                       description=HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--case", default="2", help="1..5 (Table 5.1), or baseline (default 2)")
    p.add_argument("--fda", default="native", choices=("native", "fmu"), help="FDA implementation")
    p.add_argument("--set", required=True, dest="spec", metavar="SECTION.NAME=RANGE",
                   help="the parameter and its values, e.g. fda.k_pi=20e3:400e3:20")
    p.add_argument("--seed", type=int, default=None, help="irregularity seed (default 1)")
    p.add_argument("--jobs", type=int, default=None, help="worker processes (default: all cores)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS", help="Dask scheduler address")
    p.add_argument("--cache", default=".ngt_cache/runs", metavar="DIR", help="run cache")
    p.add_argument("--out", default="out/sweep", metavar="DIR", help="output folder")
    add_run_options(p)
    p.set_defaults(func=main)


def main(args) -> int:
    from ..io import atomic_write_text
    from ..report import _plt, _save
    from ..simulate import TABLE_POSITION, normalize_case
    from ..sweep import Cache, Task, apply_setting, parse_set, run_tasks
    from ..studies.table52 import reduction
    case = normalize_case(args.case)
    params, fda_over = params_from_args(args)
    fda = fda_for_case(case, fda_over)
    name, values = parse_set(args.spec)
    tasks = [Task("baseline", "none", params)]
    for v in values:
        p, f = apply_setting(params, fda, name, v)
        tasks.append(Task(case, args.fda if case != "baseline" else "none", p, f))
    res = run_tasks(tasks, Cache(args.cache), jobs=args.jobs, scheduler=args.scheduler)
    base = res[0].summary
    pos = TABLE_POSITION
    rows = []
    for v, r in zip(values, res[1:]):
        s = r.summary
        rows.append({name: v, "rms_acc_z_m_s2": s["rms_acc_z_m_s2"][pos],
                     "rms_acc_z_dyn_m_s2": s["rms_acc_z_dyn_m_s2"][pos], "wz": s["wz"][pos],
                     "reduction_pct": reduction(base["rms_acc_z_m_s2"][pos], s["rms_acc_z_m_s2"][pos]),
                     "max_wheel_force_N": s["max_wheel_force_N"],
                     "fda_max_s_rel_m": s.get("fda_max_s_rel_m")})
    out = Path(args.out)
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(rows[0]))
    w.writeheader()
    w.writerows(rows)
    atomic_write_text(out / "sweep.csv", buf.getvalue())
    plt = _plt()
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    xs = [r[name] for r in rows]
    a1.plot(xs, [r["rms_acc_z_m_s2"] for r in rows], "o-", label=f"{case} ({args.fda})")
    a1.axhline(base["rms_acc_z_m_s2"][pos], color="0.5", ls="--", label="baseline")
    a1.set_ylabel(f"rms acc. z, {pos} [m/s$^2$]")
    a2.plot(xs, [r["wz"] for r in rows], "o-")
    a2.axhline(base["wz"][pos], color="0.5", ls="--")
    a2.set_ylabel("Wz [-]")
    a2.set_xlabel(f"{name} [SI]")
    for a in (a1, a2):
        a.grid(alpha=0.3)
    a1.legend(fontsize=8)
    fig.suptitle(f"Comfort against {name}")
    _save(fig, out / "sweep.png")
    for r in rows:
        print(f"{name} = {r[name]:.6g}: rms {r['rms_acc_z_m_s2']:.4f} m/s^2, Wz {r['wz']:.3f}, "
              f"reduction {r['reduction_pct']:.2f} %")
    print(f"wrote {out / 'sweep.csv'} and {out / 'sweep.png'}")
    return 0
