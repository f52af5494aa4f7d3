"""Reproduce the study's Table 5.2 (same as `ngt-fullcar table52`).

    python scenarios/table_5_2.py [--seeds 10] [--speed-kmh 440] [--duration-s 100] ...

Writes results/table_5_2.md, .csv, .json and results/report/index.html.
"""

import sys

from ngt_fullcar.cli import main

if __name__ == "__main__":
    sys.exit(main(["table52", *sys.argv[1:]]))
