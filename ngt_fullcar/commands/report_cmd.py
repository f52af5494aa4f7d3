"""``ngt-fullcar report``: rebuild a study's files (markdown, plots, HTML) from its stored result."""

from __future__ import annotations

import argparse

from ..results import rebuild

HELP = """\
Rebuild a study's files from its stored result (RESULT) without simulating anything:

  table52       (table_5_2.json): table_5_2.md, .csv and the comfort report
                report/index.html with its PNGs; the time series come from the run
                cache (--cache), and a run missing there is left out and named
  fda_variants  (fda_variants.json): fda_variants.md and fda_variants/ (PNG, index.html)
  optimization  (optimization/optimization.json): optimization/ (markdown, CSV, PNG,
                verified.json, index.html)
  active_robust (active_robust/active_robust.json): active_robust/ (markdown, PNG,
                verified.json, index.html)

Use it after a change of the rendering (tables, plots, the HTML template); a change
of the model needs the study itself (ngt-fullcar results --only STEP).

examples:
  ngt-fullcar report results/table_5_2.json --out results
  ngt-fullcar report results/fda_variants.json
  ngt-fullcar report results/optimization/optimization.json
"""

def register(sub) -> None:
    p = sub.add_parser("report", help="rebuild a study's markdown, plots and HTML from its result",
                       description=HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("result", metavar="RESULT", nargs="?", default="results/table_5_2.json",
                   help="a stored result: table_5_2.json, fda_variants.json or "
                        "optimization/optimization.json or active_robust/active_robust.json (default "
                        "results/table_5_2.json)")
    p.add_argument("--cache", default=".ngt_cache/runs", metavar="DIR",
                   help="run cache with the time series, for table52 (default .ngt_cache/runs)")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="the results folder to write into (default: the one RESULT is in)")
    p.set_defaults(func=main)


def main(args) -> int:
    files, missing = rebuild(args.result, args.out, args.cache)
    if missing:
        print(f"warning: {len(missing)} run(s) not in {args.cache} (left out): {', '.join(missing)}")
    print(f"wrote {len(files)} files: " + ", ".join(str(f) for f in files[-3:]))
    return 0
