"""``ngt-fullcar run``: one full-car run on Test Track 3."""

from __future__ import annotations

import argparse
from pathlib import Path

HELP = """\
Simulate the NGT full car (Exudyn) on Test Track 3 and write DIR/summary.json,
DIR/timeseries.npz and plots (floor acceleration time history and PSD).

The defaults are the study's Table 5.2 runs: 440 km/h, 100 s, ERRI B176 "high"
irregularities with wavelengths 3-150 m, comfort over the last 90 % of the run.
summary.json is written last and only for a successful run.

examples:
  ngt-fullcar run --case baseline --out out/base
  ngt-fullcar run --case 2 --fda native --duration-s 20 --out out/c2
  ngt-fullcar run --case 2 --fda fmu --fmu my_fda.fmu --out out/c2fmu
  ngt-fullcar run --case 5 --params my.toml --seed 3 --out out/c5s3
"""


def add_run_options(p: argparse.ArgumentParser) -> None:
    """Options shared by run, table52 and sweep."""
    p.add_argument("--speed-kmh", type=float, default=None,
                   help="running speed [km/h] (default 440, the study's 1.1 x 400 km/h)")
    p.add_argument("--duration-s", type=float, default=None,
                   help="simulated time [s] (default 100)")
    p.add_argument("--params", metavar="FILE.toml", default=None,
                   help="parameter overrides: tables [vehicle], [track_model], [contact], "
                        "[track], [solver], [run], [fda]")
    p.add_argument("--step-s", type=float, default=None, help="time step [s] (default 1e-3)")
    p.add_argument("--lambda-min-m", type=float, default=None,
                   help="shortest irregularity wavelength [m] (default 3)")
    p.add_argument("--lambda-max-m", type=float, default=None,
                   help="longest irregularity wavelength [m] (default 150)")


def params_from_args(args):
    """ModelParams and an FDA override from the common options."""
    from ..parameters import ModelParams, load_toml, read_toml
    params = ModelParams()
    fda_over = None
    if getattr(args, "params", None):
        data = read_toml(args.params)
        params = load_toml(args.params, data=data)
        fda_over = data.get("fda")
    run = {}
    if args.speed_kmh is not None:
        run["speed"] = args.speed_kmh / 3.6
    if args.duration_s is not None:
        run["duration"] = args.duration_s
    if getattr(args, "seed", None) is not None:
        run["seed"] = args.seed
    track = {}
    if args.lambda_min_m is not None:
        track["lambda_min"] = args.lambda_min_m
    if args.lambda_max_m is not None:
        track["lambda_max"] = args.lambda_max_m
    solver = {"step": args.step_s} if args.step_s is not None else {}
    params = ModelParams.from_dict({"run": run, "track": track, "solver": solver}, params)
    return params, fda_over


def fda_for_case(case: str, fda_over: dict | None):
    from ..fda import FDAParams, preset
    from ..simulate import normalize_case
    case = normalize_case(case)
    if case == "baseline":
        return None
    base = preset(case)
    return FDAParams.from_dict(fda_over, base, "fda.") if fda_over else base


def register(sub) -> None:
    p = sub.add_parser("run", help="one full-car run (baseline or an FDA case)",
                       description=HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--case", default="baseline",
                   help="baseline, or 1..5 for the FDA designs of Table 5.1 (default baseline)")
    p.add_argument("--fda", default="native", choices=("native", "fmu"),
                   help="FDA as native Exudyn element or as FMU (default native)")
    p.add_argument("--fmu", default=None, metavar="PATH",
                   help="an FMU with our variable names (default: ours, built when needed)")
    p.add_argument("--seed", type=int, default=None, help="irregularity seed (default 1)")
    p.add_argument("--python-callbacks", action="store_true",
                   help="Python user functions instead of symbolic (C++) ones: slow, for debugging")
    p.add_argument("--out", default="out/run", metavar="DIR", help="output folder (default out/run)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    add_run_options(p)
    p.set_defaults(func=main)


def main(args) -> int:
    from ..simulate import normalize_case, run_case
    case = normalize_case(args.case)
    params, fda_over = params_from_args(args)
    fda = fda_for_case(case, fda_over)
    if args.fmu is not None and not Path(args.fmu).is_file():
        raise FileNotFoundError(f"--fmu {args.fmu!r} does not exist")
    res = run_case(case, args.fda, params, fda, fmu_path=args.fmu,
                   symbolic=not args.python_callbacks, progress=True)
    out = res.save(args.out, plots=not args.no_plots)
    s = res.summary
    print(f"{case} ({s['fda']}): rms acc z centre {s['rms_acc_z_m_s2']['centre']:.4f} m/s^2 "
          f"(dynamic {s['rms_acc_z_dyn_m_s2']['centre']:.4f}), Wz {s['wz']['centre']:.3f}, "
          f"wheel force {s['min_wheel_force_N'] / 1e3:.1f}..{s['max_wheel_force_N'] / 1e3:.1f} kN, "
          f"wall {s['wall_time_s']:.1f} s -> {out / 'summary.json'}")
    if s["contact_loss"]:
        print(f"warning: wheel-rail contact lost at t = {s['contact_loss_first_t_s']:.3f} s")
    return 0
