"""``ngt-fullcar comfort``: Sperling Wz and EN 12299 indices of accelerations in a CSV file."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from ..comfort import comfort_summary
from ..errors import ParameterError, UserError
from ..io import atomic_write_json, check_output_file, read_csv_columns, uniform_rate

HELP = """\
Ride comfort of floor accelerations [m/s^2] stored as columns of a CSV file
(header row with column names, one sample per row, uniform time step).

For each column: rms (unweighted, about zero), Sperling-weighted rms a_w and
Wz = 4.42 a_w^0.3 (B_v vertical, B_l = 1.25 B_v lateral), Wz by Sperling's
spectral method (0.5-30 Hz lines), the largest running Wz over 5 s windows,
and EN 12299 with the ISO 8041 weighting of the direction (Wb vertical, Wd
lateral): a_P95 (95th percentile of 5 s rms values), the one-axis mean comfort
6 a_P95 (N_MV with the other axes zero) and the largest continuous comfort Cc.

Needs fs >= 160 Hz and at least 5 s of data; weighting in the frequency domain
(exact analog gain, zero phase).

examples:
  ngt-fullcar comfort accel.csv --time-column t --columns az
  ngt-fullcar comfort accel.csv --columns az_front,az_centre --json comfort.json
  ngt-fullcar comfort accel.csv --columns ay --direction lateral
"""

TABLE = (("rms_m_s2", "rms [m/s2]", "%.4f"), ("a_w_rms_m_s2", "a_w [m/s2]", "%.4f"),
         ("wz", "Wz", "%.3f"), ("wz_spectral", "Wz spec", "%.3f"),
         ("wz_running_max", "Wz 5s max", "%.3f"), ("a_p95_m_s2", "a_P95 [m/s2]", "%.4f"),
         ("n_mv_1axis", "N_MV 1-axis", "%.3f"), ("cc_max_m_s2", "Cc max [m/s2]", "%.4f"))


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "comfort", help="Sperling Wz and EN 12299 comfort of accelerations in a CSV file",
        description=HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("file", type=Path, metavar="FILE.csv", help="CSV file with a header row")
    p.add_argument("--time-column", default="t",
                   help="name of the time column [s] (default 't'); sets the sampling rate")
    p.add_argument("--columns", default=None,
                   help="comma-separated acceleration columns [m/s^2] (default: every column "
                        "except the time column)")
    p.add_argument("--direction", choices=("vertical", "lateral"), default="vertical",
                   help="weighting: vertical = Sperling B_v and ISO Wb, lateral = B_l and Wd "
                        "(default vertical)")
    p.add_argument("--json", type=Path, default=None, metavar="OUT.json",
                   help="also write {column: {rms_m_s2, a_w_rms_m_s2, wz, ...}} as JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    cols = None
    if args.columns is not None:
        cols = [c.strip() for c in args.columns.split(",") if c.strip()]
        if not cols:
            raise UserError("--columns is empty")
    if args.json is not None:   # checked before the file is read
        check_output_file(args.json, "--json")
    t, data = read_csv_columns(args.file, args.time_column, cols)
    fs = uniform_rate(t, args.time_column)
    results = {}
    for name, a in data.items():
        try:
            with np.errstate(all="ignore"):
                results[name] = comfort_summary(a, fs, args.direction)
        except ParameterError as exc:
            raise UserError(f"column {name!r}: {exc}") from None
        bad = [k for k, v in results[name].items()
               if isinstance(v, (int, float)) and not np.isfinite(v)]
        if bad:
            raise UserError(f"column {name!r}: the comfort indices {', '.join(bad)} are not finite "
                            f"(largest |value| {np.max(np.abs(a)):.3g} m/s^2: are the values "
                            "accelerations in m/s^2?)")

    print(f"{args.file}: {t.size} samples at {fs:g} Hz ({t.size / fs:g} s), "
          f"direction {args.direction}, EN 12299 weighting "
          f"{'Wb' if args.direction == 'vertical' else 'Wd'}")
    width = max(8, *(len(n) for n in results))
    print(f"{'column':<{width}} " + " ".join(f"{h:>13}" for _, h, _ in TABLE))
    for name, r in results.items():
        print(f"{name:<{width}} " + " ".join(f"{fmt % r[k]:>13}" for k, _, fmt in TABLE))
    if args.json is not None:
        atomic_write_json(args.json, results)
        print(f"wrote {args.json}")
    return 0
