"""``ngt-fullcar quarter``: one quarter-car run, or the study's quarter-car tables."""

from __future__ import annotations

import argparse
import os
import sys
from dataclasses import replace
from pathlib import Path

from ..errors import UserError
from ..io import atomic_write_json, check_output_file
from ..model.quarter_car import CARS, resolve_fda
from ..paramtools import check_choice
from ..render import quarter_car as render
from ..runner import Runner, check_writable
from ..studies import quarter_car as study
from .common import command_line

HELP = """\
Simulate one Exudyn quarter car (road car of Table 3.1, Manchester benchmark 1 of
Table 4.3, NGT quarter car of Table 4.10) with or without an FDA and print the rms
car-body acceleration and the rms wheel-rail (tyre) force; or, with the action
"tables", run the study's quarter-car scenario (Tables 4.7, 4.8, 4.12, 4.13 and
section 3.4) and write results/quarter_car_tables.md and .json.

Excitation (--excitation): "matched" (default) - the study's spectrum shape (rail:
German high-speed, 3-150 m; road: Table C.1 bad unfortified road, 0.5-100 m) with the
level scaled so the linear conventional car has the study's rms; "published-short" -
German "low" as published, 3-25 m (road: as printed); "published-long" - German
"low", 3-150 m. Road 54 km/h, rail 120 km/h, 50 s, evaluation from 10 s.

examples:
  ngt-fullcar quarter --car ngt --preset ngt-quarter --compare
  ngt-fullcar quarter --car mb1 --preset mb1-alpha100 --seed 3 --out out/mb1
  ngt-fullcar quarter --car road --preset none --excitation published-short
  ngt-fullcar quarter tables --seeds 10 --jobs 2

The spellings --fda PRESET, --workers, --out-dir and --json FILE of earlier versions
still work for this release, with a warning.
"""


def register(sub) -> None:
    p = sub.add_parser("quarter", help="quarter-car run (road, mb1, ngt) or the study's quarter-car tables",
                       description=HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("action", nargs="?", default="run", choices=("run", "tables"),
                   help="run: one simulation (default); tables: the full scenario")
    p.add_argument("--car", default="ngt", help="road, mb1 or ngt (default ngt)")
    p.add_argument("--preset", default="default", metavar="PRESET",
                   help="none, default (the study's FDA of that car: road-car, mb1-alpha50, "
                        "ngt-quarter) or any preset of ngt_fullcar.fda.PRESETS (default: default)")
    p.add_argument("--fda", dest="preset", action=_Deprecated, new="--preset",
                   help=argparse.SUPPRESS)
    p.add_argument("--duration-s", type=float, default=50.0, help="simulated time [s] (default 50)")
    p.add_argument("--seed", type=int, default=1, help="irregularity seed (default 1)")
    p.add_argument("--step-s", type=float, default=1e-3, help="time step [s] (default 1e-3)")
    p.add_argument("--eval-start-s", type=float, default=10.0,
                   help="start of the evaluation window [s] (default 10)")
    p.add_argument("--excitation", default="matched",
                   help="matched, published-short or published-long (default matched)")
    p.add_argument("--contact", default="rigid", help="rail cars: rigid or spring (default rigid)")
    p.add_argument("--compare", action="store_true",
                   help="also run the conventional car (same seed) and print the change")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="run: write DIR/quarter.json (atomic); tables: the output folder "
                        "(default results)")
    p.add_argument("--json", dest="json", default=None, action=_Deprecated, new="--out DIR",
                   help=argparse.SUPPRESS)
    p.add_argument("--python-callbacks", action="store_true",
                   help="Python user functions instead of symbolic (C++) ones: slow, for debugging")
    p.add_argument("--seeds", type=int, default=10, help="tables: number of seeds 1..N (default 10)")
    p.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1),
                   help="tables: parallel processes (default: 2, or 1 on one core)")
    p.add_argument("--workers", dest="jobs", type=int, action=_Deprecated, new="--jobs",
                   help=argparse.SUPPRESS)
    p.add_argument("--out-dir", dest="out", action=_Deprecated, new="--out",
                   help=argparse.SUPPRESS)
    p.set_defaults(func=main)


class _Deprecated(argparse.Action):
    """An earlier spelling of an option: it still sets the option, with a warning."""

    def __init__(self, option_strings, dest, new: str, **kw):
        self.new = new
        super().__init__(option_strings, dest, **kw)

    def __call__(self, parser, namespace, values, option_string=None):
        print(f"ngt-fullcar quarter: warning: {option_string} is deprecated, use {self.new}",
              file=sys.stderr)
        setattr(namespace, self.dest, values)


def main(args) -> int:
    if args.action == "tables":
        if args.seeds < 1:
            raise UserError(f"--seeds {args.seeds} is not allowed: must be >= 1")
        if args.jobs < 1:
            raise UserError(f"--jobs {args.jobs} is not allowed: must be >= 1")
        out_dir = args.out or "results"
        out = check_writable(out_dir, "--out")
        result = study.compute(seeds=tuple(range(1, args.seeds + 1)), duration=args.duration_s,
                               step=args.step_s, contact=args.contact, runner=Runner(jobs=args.jobs),
                               command=command_line(args))
        render.write(result, out)
        doc = result.to_dict()
        for car, block in doc["cars"].items():
            for r in block["rows"]:
                ch = r.get("change_acc_pct")
                print(f"{car:5s} {r['variant']:13s} rms acc {r['rms_acc_m_s2']:.4f} m/s^2"
                      + (f" ({ch:+.2f} %, study {r['study_change_acc_pct']:+.1f} %)" if ch is not None else "")
                      + f", rms force {r['rms_force_N']:.1f} N")
        print(f"-> {out_dir}/quarter_car_tables.md, .json ({result.meta['wall_time_s']:.0f} s)")
        return 0

    car = str(args.car).strip().lower()
    check_choice("car", car, CARS)
    fda = resolve_fda(car, args.preset)
    exc = study.excitation(car, args.excitation)
    # the output is checked before the run: a folder that cannot take it fails at once
    json_out = check_output_file(args.json, "--json") if args.json else (
        check_output_file(Path(args.out) / "quarter.json", "--out") if args.out else None)
    fda_name = None if fda is None else (args.preset if args.preset != "default"
                                         else study.VARIANTS[car][0])
    run = study.QuarterRun(car, fda_name, args.duration_s, args.seed, args.step_s,
                           eval_start=args.eval_start_s, contact=args.contact,
                           symbolic=not args.python_callbacks, excitation=exc)
    res = study.run_quarter(run)
    out = {"run": res}
    print(f"{car} / {fda_name or 'no FDA'}: {exc.describe()}, seed {args.seed}, {args.duration_s:g} s")
    print(f"  rms car-body acceleration {res['rms_acc_m_s2']:.5f} m/s^2, rms wheel-rail force "
          f"{res['rms_force_N']:.1f} N (dynamic std {res['std_force_N']:.1f} N, static "
          f"{res['static_force_N']:.1f} N), wall {res['wall_time_s']:.2f} s")
    if fda is not None:
        print(f"  FDA stroke max {1e3 * res['fda_max_s_rel_m']:.2f} mm (margin "
              f"{1e3 * res['fda_stroke_margin_m']:.0f} mm)")
    if res["contact_loss_fraction"] > 0:
        print(f"  warning: the linear contact is in tension {100 * res['contact_loss_fraction']:.1f} % "
              "of the time (contact loss)")
    if args.compare and fda is not None:
        base = study.run_quarter(replace(run, fda=None))
        ch = 100 * (res["rms_acc_m_s2"] / base["rms_acc_m_s2"] - 1)
        print(f"  conventional: rms acc {base['rms_acc_m_s2']:.5f} m/s^2 -> change {ch:+.2f} %; "
              f"rms force {base['rms_force_N']:.1f} N (std {base['std_force_N']:.1f} N)")
        out["baseline"] = base
        out["change_acc_pct"] = ch
    if json_out is not None:
        atomic_write_json(json_out, out)
        print(f"  -> {json_out}")
    return 0
