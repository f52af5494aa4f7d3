"""``ngt-fullcar run``: one full-car run on Test Track 3."""

from __future__ import annotations

import argparse

from ..render.plots import label, run_figures
from ..runner import check_writable
from ..simulate import check_resources, run
from .common import (add_fmu_options, add_run_options, checked_fmu, command_line,
                     spec_from_args)

HELP = """\
Simulate the NGT full car (Exudyn) on Test Track 3 and write DIR/summary.json,
DIR/timeseries.npz and plots (floor acceleration time history and PSD).

The defaults are the study's Table 5.2 runs: 440 km/h, 100 s, ERRI B176 "high"
irregularities with wavelengths 3-150 m, comfort over the last 90 % of the run.
Parameters come from the defaults, then --params FILE.toml, then the flags.
summary.json is written last and only for a successful run.

examples:
  ngt-fullcar run --case baseline --out out/base
  ngt-fullcar run --case 2 --fda native --duration-s 20 --out out/c2
  ngt-fullcar run --case 2 --fda fmu --fmu my_fda.fmu --out out/c2fmu
  ngt-fullcar run --case 5 --params my.toml --seed 3 --out out/c5s3
  ngt-fullcar run --model 3d --conicity 0.1 --speed-kmh 400 --out out/lat
  ngt-fullcar run --model 3d --vehicle mb1 --speed-kmh 200 --out out/mb1
"""


def register(sub) -> None:
    p = sub.add_parser("run", help="one full-car run (baseline or an FDA case)",
                       description=HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--case", default="baseline",
                   help="baseline, or 1..5 for the FDA designs of Table 5.1 (default baseline)")
    p.add_argument("--fda", default="native", choices=("native", "fmu"),
                   help="FDA as native Exudyn element or as FMU (default native)")
    add_fmu_options(p)
    p.add_argument("--python-callbacks", action="store_true",
                   help="Python user functions instead of symbolic (C++) ones: slow, for debugging")
    p.add_argument("--out", default="out/run", metavar="DIR", help="output folder (default out/run)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    add_run_options(p)
    p.set_defaults(func=main)


def main(args) -> int:
    fmu = checked_fmu(args.fmu, args.skip_fmu_check) if args.fda == "fmu" else None
    spec = spec_from_args(args, args.case, args.fda, fmu)
    check_resources(spec)
    out = check_writable(args.out, "--out")
    # an earlier run's summary must not stay beside a failed or interrupted run's files
    (out / "summary.json").unlink(missing_ok=True)
    res = run(spec, progress=True, symbolic=not args.python_callbacks)
    if not args.no_plots:
        run_figures(res, out, command_line(args))
    res.save(out)
    s = res.summary
    print(f"{label(s)}: rms acc z centre {s['rms_acc_z_m_s2']['centre']:.4f} m/s^2 "
          f"(dynamic {s['rms_acc_z_dyn_m_s2']['centre']:.4f}), Wz {s['wz']['centre']:.3f}, "
          f"wheel force {s['min_wheel_force_N'] / 1e3:.1f}..{s['max_wheel_force_N'] / 1e3:.1f} kN, "
          f"wall {s['wall_time_s']:.1f} s -> {out / 'summary.json'}")
    if "rms_acc_y_m_s2" in s:
        print(f"  lateral: rms acc y centre {s['rms_acc_y_m_s2']['centre']:.4f} m/s^2 (dynamic "
              f"{s['rms_acc_y_dyn_m_s2']['centre']:.4f}), Wz lateral {s['wz_lateral']['centre']:.3f}, "
              f"N_MV {s['n_mv']['centre']:.2f}, max Y/Q {s['max_y_over_q']:.2f}, max Sum Y "
              f"{max(s['max_sum_y_kN'].values()):.1f} kN (Prud'homme {s['prudhomme_limit_kN']:.1f}), "
              f"wheelsets {s['max_wheelset_lateral_mm']:.2f} mm")
        for note in s["operating_range"]["notes"]:
            if not note.startswith("a wheel is in tension"):   # said below, with its time
                print(f"warning: {note}")
        for note in s.get("safety", {}).get("notes", []):
            print(f"safety (EN 14363): {note}")
    asked = spec.params.run.output_rate
    if abs(s["output_rate_hz"] - asked) > 1e-6 * asked:
        print(f"note: the sensors write at {s['output_rate_hz']:g} Hz, every "
              f"{round(1 / (s['output_rate_hz'] * s['step_s']))} steps of {s['step_s'] * 1e3:g} ms "
              f"(run.output_rate = {asked:g} Hz is not a whole number of steps)")
    if s["contact_loss"]:
        print(f"warning: wheel-rail contact lost at t = {s['contact_loss_first_t_s']:.3f} s")
    return 0
