"""Sensitivity of the baseline comfort numbers, linear full car in the frequency domain.

    python scenarios/sensitivity_linear.py [--out results]

Writes results/sensitivity_linear.md, results/sensitivity_linear.json and
results/sensitivity/*.png (see ngt_fullcar.studies.sensitivity).
"""

import argparse
import sys

from ngt_fullcar.studies import sensitivity


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="results", metavar="DIR", help="output folder (default results)")
    args = p.parse_args(argv)
    sensitivity.run(args.out, progress=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
