"""The study's FDA design method on the quarter cars (same as `ngt-fullcar design --scenario`).

    python scenarios/design_method.py [--out results] [--quasi-linear-only]

Writes results/design_method.md, results/design_method.json and results/design/*.png:
the tuned k_pi beside Tables 4.6 and 4.11, the alpha iteration, the transfer
functions (Fig. 4.10-4.13) and the k_pi sweep (Fig. 4.19), nonlinear if the Exudyn
quarter car is usable.
"""

import sys

from ngt_fullcar.cli import main

if __name__ == "__main__":
    sys.exit(main(["design", "--scenario", *sys.argv[1:]]))
