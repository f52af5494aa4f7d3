"""``ngt-fullcar contact``: the contact geometry and equivalent conicity of a wheel-rail pair."""

from __future__ import annotations

import argparse

from ..errors import ParameterError
from ..parameters import PROFILE_PAIRS, VEHICLES, WheelRailParams
from ..render import contact as r_contact
from ..runner import check_writable
from ..studies import contact_geometry
from .common import command_line

HELP = """\
The contact geometry of a wheelset on its rails, as functions of its lateral shift:
rolling radii, contact angles and positions on wheel and rail, the wheelset's roll, and
where the flange takes over (rigid contact, one point per wheel; two-point contact is
flagged). From the rolling-radius difference: the equivalent conicity against the
amplitude, 0.5-8 mm (EN 15302: harmonic linearization, and the kinematic wavelength).
Writes DIR/contact.json, DIR/contact.md, DIR/contact_functions.csv and plots in
DIR/contact/.

The pair: --profile s1002-60e1 (the S1002 wheel of EN 13715 on the 60E1 rail of
EN 13674-1), or profiles of one's own: --wheel-csv and --rail-csv, two columns in mm
(docs/model/profiles.md: the wheel from its taping line, the rail from its axis).

examples:
  ngt-fullcar contact --out out/contact
  ngt-fullcar contact --inclination 1:20 --gauge-mm 1437 --out out/c20
  ngt-fullcar contact --wheel-csv worn.csv --out out/worn
"""


def inclination(text: str) -> float:
    """``1:40``, ``1:20`` or a number (the tan of the angle, e.g. 0.025) -> the number."""
    t = str(text).strip().replace(" ", "")
    if t in ("1:40", "1:20"):
        return 1.0 / float(t.split(":")[1])
    try:
        return float(t)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not allowed: give 1:40, 1:20 or a number "
                                         "such as 0.025 (the tan of the angle)") from None


def register(sub) -> None:
    p = sub.add_parser("contact", help="contact geometry and equivalent conicity of a wheel-rail pair",
                       description=HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--profile", choices=PROFILE_PAIRS, default="s1002-60e1",
                   help="the standard pair (default s1002-60e1)")
    p.add_argument("--wheel-csv", default=None, metavar="FILE",
                   help="a wheel profile of one's own instead of the pair's (CSV, mm)")
    p.add_argument("--rail-csv", default=None, metavar="FILE",
                   help="a rail profile of one's own instead of the pair's (CSV, mm)")
    p.add_argument("--inclination", type=inclination, default=None, metavar="1:N",
                   help="rail inclination, 1:40 (default), 1:20 or a number in [0, 0.1]")
    p.add_argument("--gauge-mm", type=float, default=None,
                   help="track gauge, 14 mm below the top of the rails [mm] (default 1435)")
    p.add_argument("--flange-back-mm", type=float, default=None,
                   help="the wheelset's flange-back distance [mm] (default 1360)")
    p.add_argument("--vehicle", choices=tuple(VEHICLES), default="ngt",
                   help="whose wheel radius (default ngt: 0.46 m)")
    p.add_argument("--out", default="out/contact", metavar="DIR",
                   help="output folder (default out/contact)")
    p.set_defaults(func=main)


def main(args) -> int:
    d = {}
    if args.inclination is not None:
        d["rail_inclination"] = args.inclination
    if args.gauge_mm is not None:
        d["gauge"] = args.gauge_mm / 1000.0
    if args.flange_back_mm is not None:
        d["flange_back"] = args.flange_back_mm / 1000.0
    if args.wheel_csv:
        d["wheel_csv"] = args.wheel_csv
    if args.rail_csv:
        d["rail_csv"] = args.rail_csv
    names = {"rail_inclination": "--inclination", "gauge": "--gauge-mm",
             "flange_back": "--flange-back-mm"}
    try:
        wr = WheelRailParams.from_dict(d)
    except ParameterError as exc:
        msg = str(exc)
        for k, flag in names.items():
            msg = msg.replace(f"wheelrail.{k}", flag).replace(k, flag) if k in msg else msg
        raise ParameterError(msg) from None
    cfg = contact_geometry.ContactConfig(args.profile, wr, args.vehicle, command=command_line(args))
    cfg.validate()
    g = cfg.geometry()            # reads the profile files: their errors come before the work
    out = check_writable(args.out, "--out")
    res = contact_geometry.compute(cfg)
    files = r_contact.write(res, out)
    c3 = dict(res["equivalent_conicity"]).get(3.0)
    fl = res["flange_contact_shift_mm"]
    print(f"{g.wheel.name} on {g.rail.name}: equivalent conicity {c3:.3f} at 3 mm, flange "
          f"contact from {fl:.2f} mm" if fl is not None else
          f"{g.wheel.name} on {g.rail.name}: equivalent conicity {c3:.3f} at 3 mm")
    print(f"wrote {len(files)} files -> {out / 'contact.md'}")
    return 0
