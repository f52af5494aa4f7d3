"""``ngt-fullcar design``: tune the FDA plunger spring k_pi by the study's method (Fig. 4.4)."""

from __future__ import annotations

import argparse

from .. import design as D
from .. import linear as L
from ..errors import ParameterError
from ..paramtools import check_positive
from ..render import design_method as render
from ..runner import check_writable
from ..studies import design_method as DM
from .common import command_line

HELP = """\
Tune the plunger spring k_pi of the FDA on a rail quarter car so that the car-body
transfer function |z_c/z_0| has two equal peaks (Den Hartog), with the
linearized FDA damping c_fda(w) = 8/(3 pi) C_q w X for a given amplitude X of
z_pi - z_c (the study's design method, Fig. 4.4). FDA geometry of the study's
Table 4.5: stroke 0.732 m, R 0.071 m, beta 0.72, m_pi 0.2 kg, rho 880 kg/m^3.

Study values: Manchester benchmark 1 (Table 4.6) alpha 10/20/50/100 ->
2320/4200/10300/21500 N/m; NGT (Table 4.11) alpha 50 -> 6700 N/m; both with
X = 1.5 mm (section 4.3.2).

--scenario runs the whole design-method scenario instead (tuned k_pi vs the
study, alpha iteration, transfer functions, nonlinear k_pi sweep) and writes
OUT/design_method.md, .json and OUT/design/*.png (a few minutes).

examples:
  ngt-fullcar design                              NGT, alpha 50, X 1.5 mm
  ngt-fullcar design --car mb1 --alpha 10 20 50 100
  ngt-fullcar design --car ngt --alpha 50 --amplitude-mm 3 --kind acceleration
  ngt-fullcar design --car mb1 --iterate          the alpha iteration (10 .. 200)
  ngt-fullcar design --scenario --out results
"""

DEFAULT_ALPHAS = {"mb1": [10.0, 20.0, 50.0, 100.0], "ngt": [50.0]}


def register(sub) -> None:
    p = sub.add_parser("design", help="tune the FDA's k_pi (equal peaks) on a quarter car",
                       description=HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--car", default="ngt", choices=("ngt", "mb1"),
                   help="quarter car: ngt (Table 4.10) or mb1 (Manchester benchmark 1, "
                        "Table 4.3); default ngt")
    p.add_argument("--alpha", type=float, nargs="+", default=None, metavar="ALPHA",
                   help="area ratio(s) A/a > 1 (default: the study's, mb1 10 20 50 100, ngt 50)")
    p.add_argument("--amplitude-mm", type=float, default=1.5,
                   help="amplitude X of z_pi - z_c [mm] for the equivalent damping "
                        "(default 1.5, the study's)")
    p.add_argument("--kind", default="displacement", choices=("displacement", "acceleration"),
                   help="tune |z_c/z_0| (default, as the study) or the car-body acceleration")
    p.add_argument("--iterate", action="store_true",
                   help="also run the alpha iteration (alpha 10, 20, 50, 100, 200; accept at "
                        "valley/peak >= 0.9)")
    p.add_argument("--scenario", action="store_true",
                   help="run the full design-method scenario and write results")
    p.add_argument("--out", default="results", metavar="DIR",
                   help="output folder of --scenario (default results)")
    p.add_argument("--quasi-linear-only", action="store_true",
                   help="--scenario without Exudyn time simulations")
    p.set_defaults(func=main)


def main(args) -> int:
    if args.scenario:
        out = check_writable(args.out, "--out")
        cfg = DM.DesignMethodConfig(nonlinear=False if args.quasi_linear_only else None)
        result = DM.compute(cfg, progress=True, command=command_line(args))
        render.write(result, out)
        for r in result["tuned_k_pi"]:
            st = r["k_pi_study_N_m"]
            print(f"{r['car']} alpha {r['alpha']:g}: k_pi {r['k_pi_X_study_N_m']:.0f} N/m "
                  f"(X 1.5 mm)" + (f"; study {st:.0f} N/m" if st else ""))
        return 0

    check_positive("amplitude_mm", args.amplitude_mm)
    alphas = args.alpha or DEFAULT_ALPHAS[args.car]
    for al in alphas:
        if not al > 1:
            raise ParameterError(f"alpha = {al!r} is not allowed: must be a finite number > 1 "
                                 "(area ratio A/a of wide to narrow section)")
    X = args.amplitude_mm * 1e-3
    car = L.quarter_car_data(args.car)
    print(f"{car.name}, track model B, X = {args.amplitude_mm:g} mm, tuned on "
          f"{'|z_c/z_0|' if args.kind == 'displacement' else '|z_c_ddot/z_0|'}")
    for al in alphas:
        res = D.tune_k_pi(car, DM.base_fda(args.car, al), X, kind=args.kind)
        st = DM.STUDY_K_PI.get((args.car, int(al))) if float(al).is_integer() else None
        ref = f", study {st:.0f} N/m ({100 * (res.k_pi / st - 1):+.1f} %)" if st else ""
        print(f"  alpha {al:g}: k_pi = {res.k_pi:.0f} N/m{ref}; peaks "
              + ", ".join(f"{p.freq_hz:.3f} Hz" for p in res.peaks)
              + f" at {res.peak_height:.3f} (conventional {res.conventional_peak.height:.3f}); "
              f"valley/peak {res.valley_ratio:.3f}{' (merged)' if res.merged else ''}")
    if args.iterate:
        d = D.design_fda(car, DM.base_fda(args.car, 50), X, kind=args.kind)
        chosen = d.chosen.fda.alpha if d.chosen else None
        print(f"alpha iteration ({d.criterion}): "
              + ", ".join(f"{s.fda.alpha:g} -> {s.valley_ratio:.3f}" for s in d.steps)
              + f"; accepted alpha = {chosen if chosen is None else format(chosen, 'g')}")
    return 0
