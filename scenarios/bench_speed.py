"""Speed benchmark (issue 7), the same as `ngt-fullcar bench`.

    python scenarios/bench_speed.py [--duration-s 100] [--repeat 3] [--out results/bench.json]

Times 100 s on Test Track 3 at 440 km/h without FDA, with four native FDAs and with
four FDA FMUs (case 2), each in a fresh process, plus a scipy solve_ivp version of the
linear baseline car; prints real-time factors, peak memory and the time split.
"""

import sys

from ngt_fullcar.cli import main

if __name__ == "__main__":
    sys.exit(main(["bench", *sys.argv[1:]]))
