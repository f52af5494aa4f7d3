"""``ngt-fullcar bench``: the speed benchmark (issue 7)."""

from __future__ import annotations

import argparse

HELP = """\
Time 100 s simulated on Test Track 3 at 440 km/h for three setups at the same step:
no FDA (baseline), four native FDAs (case 2) and four FDA FMUs (case 2), each in a
fresh process (so the peak memory is per run); print the real-time factor
(simulated s per wall s), the peak resident memory and the split into build, track
synthesis, solve and post-processing; then time a straightforward
scipy.integrate.solve_ivp (BDF) implementation of the linear baseline car with the
same rail inputs and report the ratio.

examples:
  ngt-fullcar bench                                   all setups, 100 s each
  ngt-fullcar bench --repeat 3 --out results/bench.json
  ngt-fullcar bench --duration-s 20 --setups native --profile
  ngt-fullcar bench --table52                         also time Table 5.2 (1 seed, 2 workers)
"""


def register(sub) -> None:
    from ..bench import add_options
    p = sub.add_parser("bench", help="speed benchmark: real-time factor and peak memory",
                       description=HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_options(p)
    p.set_defaults(func=main)


def main(args) -> int:
    from ..bench import main_args
    return main_args(args)
