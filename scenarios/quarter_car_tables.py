"""Reproduce the study's quarter-car results (same as `ngt-fullcar quarter tables`).

    python scenarios/quarter_car_tables.py [--seeds 10] [--jobs 2] [--out results]

Road car (section 3.4, Table 3.1), Manchester benchmark 1 (Tables 4.7, 4.8) and
NGT quarter car (Tables 4.12, 4.13), without and with the FDA, plus a Monte Carlo
over seeds and the NGT k_pi sensitivity. Writes results/quarter_car_tables.md and
results/quarter_car_tables.json (atomic).
"""

import sys

from ngt_fullcar.cli import main

if __name__ == "__main__":
    sys.exit(main(["quarter", "tables", *sys.argv[1:]]))
