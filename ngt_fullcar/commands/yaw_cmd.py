"""``ngt-fullcar yaw-study``: the FDA as a yaw damper against the conventional one."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..render import yaw_fda as render
from ..runner import Runner, check_writable
from ..studies import yaw_fda as Y
from .common import command_line
from .table52_cmd import add_runner_options

HELP = """\
The FDA as a yaw damper (docs/studies/yaw_fda.md): three designs per side of each bogie,
the conventional yaw damper, the yaw FDA matched to its damping in its place, and case 5's
FDA in parallel with it, compared by

* the critical speed against the equivalent conicity (0.05-0.4 on the cone): the linear
  model at the stated stroke amplitude and at vanishing amplitude, and the run-down with
  the FDA's quadratic loss itself (Polach's creep);
* lateral comfort and running safety on Test Track 3 at 400 and 440 km/h (S1002 on 60E1,
  --seeds seeds): Wz lateral, N_MV, ΣY, the angle of attack, the yaw FDA's stroke and force;
* curving in the R 600 m curve at 100 km/h: the angle of attack, ΣY, the wear number.

Writes OUT/yaw_fda.json, OUT/yaw_fda.md and OUT/yaw_fda/critical_speed.png. The time-domain
runs come from the run cache, so an interrupted study resumes.

examples:
  ngt-fullcar yaw-study --quick                  a check of the whole chain (a few minutes)
  ngt-fullcar yaw-study --jobs 2 --out out/yaw   the full study (about half an hour)
"""


def register(sub) -> None:
    p = sub.add_parser("yaw-study", help="the FDA as a yaw damper (stability, comfort, curving)",
                       description=HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--seeds", type=int, default=10,
                   help="seeds of the ride cases, in [1, 100] (default 10)")
    p.add_argument("--friction", type=float, default=0.4,
                   help="Polach's friction coefficient, in (0, 1] (default 0.4)")
    p.add_argument("--quick", action="store_true",
                   help="conicities 0.05 and 0.4 (run-down at 0.4 only), one 20 s ride run per "
                        "design at 400 km/h, no curve")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="output folder (default out/yaw-study, out/yaw-study-quick with --quick)")
    add_runner_options(p)
    p.set_defaults(func=main)


def main(args) -> int:
    out = Path(args.out or ("out/yaw-study-quick" if args.quick else "out/yaw-study"))
    cmd = command_line(args)
    if args.quick:
        cfg = Y.quick_config(cmd)
    else:
        cfg = Y.YawStudyConfig(seeds=args.seeds, friction=args.friction, command=cmd)
    cfg.validate()
    check_writable(out, "--out")
    runner = Runner(args.cache, args.jobs, args.scheduler)
    runner.check()
    res = Y.compute(cfg, runner)
    files = render.write(res, out)
    for name, d in res["designs"].items():
        cs = ", ".join(f"{r['conicity']:g}: "
                       + ("stable" if r["linear"]["critical_speed_kmh"] is None
                          else f"{r['linear']['critical_speed_kmh']:.0f}") for r in
                       d["critical_speed"])
        print(f"{name}: linear critical speed [km/h] at conicity {cs}")
    print(f"wrote {len(files)} files under {out}")
    return 0
