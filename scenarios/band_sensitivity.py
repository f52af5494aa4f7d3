"""Table 5.2 in other wavelength bands: the nonlinear time-domain check of the band sensitivity.

    python scenarios/band_sensitivity.py [--seeds 3] [--jobs N]

Runs the Table 5.2 study (native FDA) with lambda_max = 25 m and 70 m (lambda_min
3 m) and writes results/band_sensitivity.md with the baseline level, Wz and the
reductions beside the default 150 m band (from results/table_5_2.json) and the study.
"""

import argparse
import json
from pathlib import Path

from ngt_fullcar.io import atomic_write_text
from ngt_fullcar.parameters import ModelParams
from ngt_fullcar.studies.table52 import CASES, STUDY, run_table52


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--jobs", type=int, default=None)
    ap.add_argument("--out", default="results")
    a = ap.parse_args()
    out = Path(a.out)
    bands = {}
    for lmax in (25.0, 70.0):
        p = ModelParams.from_dict({"track": {"lambda_max": lmax}})
        bands[lmax] = run_table52(out / "band_sensitivity" / f"lambda_max_{lmax:g}m", seeds=a.seeds,
                                  modes=("native",), jobs=a.jobs, params=p, report=False)
    ref = json.loads((out / "table_5_2.json").read_text())
    bands[150.0] = ref
    lines = ["# Table 5.2 against the wavelength band (time domain, native FDA)", "",
             "Written by `scenarios/band_sensitivity.py`; do not edit by hand. Centre floor; "
             f"mean reduction over the seeds with its 95 % CI (150 m: results/table_5_2.md, "
             f"{len(ref['seeds'])} seeds; others {a.seeds} seeds).", "",
             "| band [m] | baseline rms [m/s^2] | baseline Wz | " + " | ".join(
                 f"{c} reduction [%]" for c in CASES[1:]) + " | " + " | ".join(
                 f"{c} Wz" for c in CASES[1:]) + " |",
             "|---|---|---|" + "---|" * 10]
    for lmax in sorted(bands):
        an = bands[lmax]
        st = an["stats"]
        cells = []
        for c in CASES[1:]:
            s = st[f"{c}/native"]
            ci = s.get("reduction_ci95_pct")
            cells.append(f"{s['reduction_mean_pct']:.2f}" + ("" if ci is None or ci != ci else f" +- {ci:.2f}"))
        wz = [f"{st[f'{c}/native']['wz_mean']:.2f}" for c in CASES[1:]]
        b = st["baseline/none"]
        lines.append(f"| 3-{lmax:g} | {b['rms_mean']:.4f} | {b['wz_mean']:.2f} | " + " | ".join(cells)
                     + " | " + " | ".join(wz) + " |")
    lines.append("| study | 0.1778 | 1.72 | " + " | ".join(f"{STUDY[c][2]:.2f}" for c in CASES[1:])
                 + " | " + " | ".join(f"{STUDY[c][1]:.2f}" for c in CASES[1:]) + " |")
    lines.append("")
    atomic_write_text(out / "band_sensitivity.md", "\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
