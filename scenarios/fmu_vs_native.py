"""FMU versus native FDA on the quarter car and the full car (writes results/fmu_vs_native.md).

    python scenarios/fmu_vs_native.py [--jobs N]

The full-car pairs are the Table 5.2 runs of the table seed; run after
`ngt-fullcar table52` they come from its cache.
"""

import argparse
import sys

from ngt_fullcar.studies.fmu_vs_native import run_fmu_vs_native

if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--jobs", type=int, default=None)
    ap.add_argument("--out", default="results")
    ap.add_argument("--cache", default=".ngt_cache/runs")
    a = ap.parse_args()
    doc = run_fmu_vs_native(a.out, cache_dir=a.cache, jobs=a.jobs)
    print(open(f"{a.out}/fmu_vs_native.md").read())
    sys.exit(0 if doc["all_pass"] else 1)
