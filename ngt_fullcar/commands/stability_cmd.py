"""``ngt-fullcar stability``: the hunting stability of the car in 3-D (critical speed)."""

from __future__ import annotations

import argparse

from ..errors import ParameterError
from ..parameters import CREEP_LAWS, MAX_SPEED_KMH, PROFILES, VEHICLES
from ..render import stability as r_stab
from ..runner import check_writable
from ..studies import nonlinear_stability, stability
from .common import add_damper_options, command_line, toml_from_args

HELP = """\
The hunting stability of the car in 3-D: its linear critical speed from the eigenvalues
of the linear model over speed (the hunting frequency, the mode by its kinetic energy,
every unstable range), and with --time-domain also from Exudyn runs on ideal straight
track after a lateral disturbance (the growth rate's sign change). Writes
DIR/stability.json, DIR/stability.md and plots in DIR/stability/.

Several conicities (--conicity 0.05 0.1 0.2 0.3) give the critical speed against
conicity. The car: --vehicle ngt (the study's car, lateral data from a sourced
composite: docs/model/lateral.md) or mb1 (the Manchester benchmark vehicle 1);
--params FILE.toml overrides any table, [lateral] and [wheelrail] too.
--yaw-damper fda puts the yaw FDA ([yaw_fda]) in the yaw damper's place: the linear model
takes its quadratic loss as an equivalent damping at a stated stroke amplitude (written
into stability.json parameters as b_yd, c_yd, k_yd); --nonlinear has the loss itself.

examples:
  ngt-fullcar stability --vehicle mb1 --conicity 0.2 --time-domain --out out/stab
  ngt-fullcar stability --conicity 0.05 0.1 0.2 0.3 0.4 --out out/ngt
  ngt-fullcar stability --yaw-damper fda --conicity 0.05 0.2 0.4 --out out/yaw
"""


def register(sub) -> None:
    p = sub.add_parser("stability", help="critical speed of the car in 3-D (hunting)",
                       description=HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--vehicle", choices=tuple(VEHICLES), default="ngt",
                   help="the parameter set (default ngt)")
    p.add_argument("--profile", choices=PROFILES, default="conical",
                   help="wheel/rail profiles (default conical: knife-edge rails); "
                        "s1002-60e1 needs --nonlinear")
    p.add_argument("--conicity", type=float, nargs="+", default=[0.2], metavar="LAMBDA",
                   help="equivalent conicity, in (0, 0.6]; several give a curve (default 0.2)")
    p.add_argument("--creep", choices=CREEP_LAWS, default=None,
                   help="creep law: linear (Kalker, the default of the linear methods) or "
                        "polach (saturating; the default of --nonlinear)")
    p.add_argument("--friction", type=float, default=0.4,
                   help="friction coefficient of Polach's creep, in (0, 1] (default 0.4 dry; "
                        "0.2 wet)")
    p.add_argument("--nonlinear", action="store_true",
                   help="the nonlinear critical speed by the run-down method (a bifurcation "
                        "diagram): from --v-max-kmh down to 100 km/h at 2.5 (km/h)/s, the "
                        "car on real profiles or the cone, about a minute of computing")
    p.add_argument("--time-domain", action="store_true",
                   help="also the time-domain method (Exudyn runs, about 1-2 s each)")
    p.add_argument("--v-max-kmh", type=float, default=MAX_SPEED_KMH,
                   help=f"top of the speed scan [km/h] (default {MAX_SPEED_KMH:g})")
    add_damper_options(p)
    p.add_argument("--params", metavar="FILE.toml", default=None,
                   help="parameter overrides (any table, e.g. [yaw_fda]; the vehicle preset "
                        "comes first)")
    p.add_argument("--out", default="out/stability", metavar="DIR",
                   help="output folder (default out/stability)")
    p.set_defaults(func=main)


def main(args) -> int:
    toml = toml_from_args(args)
    dampers = {k: v for k, v in (("yaw_damper", args.yaw_damper),
                                 ("lateral_damper", args.lateral_damper)) if v is not None}
    if dampers:
        toml = dict(toml or {})
        toml["lateral"] = {**toml.get("lateral", {}), **dampers}
    if args.nonlinear:
        return _nonlinear(args, toml)
    if args.profile != "conical":
        raise ParameterError("--profile s1002-60e1 needs --nonlinear (the linear methods take "
                             "conical wheels: give --profile conical, or add --nonlinear)")
    if args.creep not in (None, "linear"):
        raise ParameterError("--creep polach needs --nonlinear (the linear methods take "
                             "Kalker's linear creep)")
    cfg = stability.StabilityConfig(vehicle=args.vehicle, conicities=tuple(args.conicity),
                                    overrides=toml, v_max_kmh=args.v_max_kmh,
                                    time_domain=args.time_domain, command=command_line(args))
    cfg.validate()
    out = check_writable(args.out, "--out")
    res = stability.compute(cfg)
    files = r_stab.write(res, out)
    for c in res["curve"]:
        lin = c["linear"]
        v = lin["critical_speed_kmh"]
        line = (f"conicity {c['conicity']:g}: linear critical speed "
                f"{'above ' + format(cfg.v_max_kmh, 'g') if v is None else format(v, '.1f')} km/h")
        if v is not None:
            line += f" ({lin['mode']} mode, {lin['hunting_frequency_hz']:.2f} Hz)"
        if "time_domain" in c:
            td = c["time_domain"]["critical_speed_kmh"]
            line += f"; time domain {'-' if td is None else format(td, '.1f')} km/h"
        print(line)
    print(f"wrote {files[1]}")
    return 0


def _nonlinear(args, toml) -> int:
    if len(args.conicity) != 1:
        raise ParameterError("--nonlinear takes one --conicity (the cone's, for --profile conical)")
    cfg = nonlinear_stability.NonlinearConfig(
        vehicle=args.vehicle, profile=args.profile, creep=args.creep or "polach",
        friction=args.friction, conicity=args.conicity[0], v_start_kmh=args.v_max_kmh,
        overrides=toml, command=command_line(args))
    cfg.validate()
    out = check_writable(args.out, "--out")
    res = nonlinear_stability.compute(cfg)
    files = r_stab.write_nonlinear(res, out)
    nl, ex, lc = (res["nonlinear"], res["linear_exudyn"], res["linear_equivalent_cone"])

    def f(v):
        return "-" if v is None else f"{v:.1f}"
    print(f"nonlinear critical speed {f(nl['critical_speed_kmh'])} km/h (run-down); linear "
          f"{f(ex['critical_speed_kmh'])} km/h (Exudyn's linearization), "
          f"{f(lc['critical_speed_kmh'])} km/h (equivalent cone)")
    print(f"wrote {files[1]}")
    return 0
