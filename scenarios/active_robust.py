"""Writes results/active_robust/ (active_robust.md/.json, verified.json, front.png,
reductions.png, mixed_track.png, index.html): the scheduled active FDA, searched with
NSGA-II in the nonlinear time domain over the nine scenarios of the robust set, verified
with 10 seeds per scenario against the robust passive FDA, with the oracle bound (the best
fixed alpha per scenario) and a mixed track.

    python scenarios/active_robust.py [--jobs N] [--quick] [--out DIR]

The same as `ngt-fullcar results --only active` (and `ngt-fullcar active-robust`).
"""

import sys

from ngt_fullcar.cli import main

if __name__ == "__main__":
    sys.exit(main(["results", "--only", "active", *sys.argv[1:]]))
