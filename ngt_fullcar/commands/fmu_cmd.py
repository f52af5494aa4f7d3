"""``ngt-fullcar fmu``: build and check the FDA FMU (fda_fmu/)."""

from __future__ import annotations

import argparse
import shutil
from pathlib import Path

from fmpy.validation import validate_fmu

from ..errors import UserError
from ..fda import PRESETS
from ..fmu_archive import FmuArchive
from ..io import check_output_file
from ..fmu_build import build_fmu, default_fmu_path, fmu_path, is_stale, read_build_info
from ..model.fda_fmu import STANDARD_HARMONIC, check_fmu, reference_check

HELP = """\
Build the Fluid Dynamic Absorber FMU (FMI 2.0, model exchange and co-simulation)
from the C sources in fda_fmu/, or check an FMU: fmpy's validation of the model
description, its variables, and a standard harmonic test (car point 5 mm, bogie
point 10 mm, 2 Hz) of the study's cases 1-5 in both sign modes against the numpy
reference ngt_fullcar.fda.reference_response.

examples:
  ngt-fullcar fmu build                      build (if stale) into fda_fmu/build/FDA.fmu
  ngt-fullcar fmu build --out my/FDA.fmu --force
  ngt-fullcar fmu check                      check our FMU (built if needed)
  ngt-fullcar fmu check other.fmu --dt 1e-3  check another FMU with the same variable names
"""


def register(subparsers) -> None:
    p = subparsers.add_parser("fmu", help="build and check the FDA FMU",
                              description=HELP, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="fmu_command", metavar="ACTION")
    b = sub.add_parser("build", help="build the FDA FMU from fda_fmu/ (when missing or stale)",
                       description="Build the FDA FMU with gcc from fda_fmu/. Without --force the "
                                   "build is skipped when the FMU is up to date (source hash).")
    b.add_argument("--out", type=Path, default=None, metavar="PATH",
                   help="output .fmu (default fda_fmu/build/FDA.fmu)")
    b.add_argument("--force", action="store_true", help="rebuild even if up to date")
    b.set_defaults(func=run_build)
    c = sub.add_parser("check", help="validate an FMU and compare it with the numpy reference",
                       description="Validate an FDA FMU (fmpy), list its variables and run the "
                                   "standard harmonic test against the numpy reference; exit 1 "
                                   "if validation reports problems or the error exceeds --tol.")
    c.add_argument("path", nargs="?", type=Path, default=None, metavar="PATH",
                   help="the .fmu (default: ours, built if needed)")
    c.add_argument("--dt", type=float, default=1e-4,
                   help="communication step [s] of the test (default 1e-4)")
    c.add_argument("--duration-s", type=float, default=1.0, help="test duration [s] (default 1)")
    c.add_argument("--tol", type=float, default=1e-5,
                   help="largest allowed max relative error (default 1e-5)")
    c.set_defaults(func=run_check)
    p.set_defaults(func=lambda args: (p.print_help(), 0)[1])


def run_build(args) -> int:
    out = args.out
    if out is not None and out.suffix != ".fmu":
        raise UserError(f"--out {str(out)!r} must end in .fmu")
    if out is not None:
        check_output_file(out, "--out")
    if args.force:
        path = build_fmu(out)
        what = "built"
    else:
        stale = is_stale(out if out is not None else default_fmu_path())
        path = fmu_path(out)
        what = "built" if stale else "up to date"
    info = read_build_info(path) or {}
    print(f"{path} ({what})")
    print(f"  source sha256 {info.get('source_sha256', '?')[:16]}..., platform "
          f"{info.get('platform', '?')}, needs {info.get('glibc_needed') or 'unknown glibc'}")
    return 0


#: the bounds of the harmonic test's options: [A] a step from 1 us to 10 ms (the test's
#: 2 Hz motion needs at least 50 points per period), at most 60 s and 2e6 steps (about
#: a minute of FMU calls per FDA), a tolerance in (0, 1]
DT_RANGE = (1e-6, 1e-2)
MAX_DURATION_S = 60.0
MAX_STEPS = 2_000_000


def check_test_range(dt: float, duration: float, tol: float) -> None:
    """One line naming the option, before any FMU is loaded.

    Parameters
    ----------
    dt : float
        Step of the harmonic test (``--dt``) [s], in ``DT_RANGE``.
    duration : float
        Length of the test (``--duration-s``) [s], in (0, ``MAX_DURATION_S``], with
        2 to ``MAX_STEPS`` steps.
    tol : float
        Largest accepted relative error (``--tol``) [-], in (0, 1].
    """
    if not (DT_RANGE[0] <= dt <= DT_RANGE[1]):
        raise UserError(f"--dt = {dt:g} is not allowed: must be in [{DT_RANGE[0]:g}, "
                        f"{DT_RANGE[1]:g}] s")
    if not (0 < duration <= MAX_DURATION_S):
        raise UserError(f"--duration-s = {duration:g} is not allowed: must be in (0, "
                        f"{MAX_DURATION_S:g}] s")
    if not (2 <= duration / dt <= MAX_STEPS):
        raise UserError(f"--duration-s / --dt = {duration / dt:.3g} steps is not allowed: "
                        f"must be in [2, {MAX_STEPS:.0e}]")
    if not (0 < tol <= 1):
        raise UserError(f"--tol = {tol:g} is not allowed: must be in (0, 1]")


def run_check(args) -> int:
    check_test_range(args.dt, args.duration_s, args.tol)
    if args.path is None:
        path = fmu_path()
    else:
        path = args.path
    md = check_fmu(path)
    # FMPy validates the extracted description (our hardened reader extracted it)
    unz = FmuArchive(path).extract(md.coSimulation.modelIdentifier)
    try:
        problems = validate_fmu(str(unz))
    finally:
        shutil.rmtree(unz, ignore_errors=True)
    print(f"{path}")
    print(f"validation: {'no problems' if not problems else f'{len(problems)} problem(s)'}")
    for pr in problems:
        print(f"  - {pr}")
    print(f"\n{'variable':<16} {'causality':<20} {'variability':<11} {'unit':<8} start")
    for v in md.modelVariables:
        unit = v.unit or (v.declaredType.unit if v.declaredType is not None else "") or ""
        print(f"{v.name:<16} {v.causality:<20} {v.variability:<11} {unit:<8} "
              f"{'' if v.start is None else v.start}")
    names = [f"case{i}" for i in range(1, 6)]
    fdas = [PRESETS[n].replace(sign_mode=m) for m in ("exact", "atan") for n in names]
    labels = [f"{n}/{m}" for m in ("exact", "atan") for n in names]
    has_variants = all(v in {x.name for x in md.modelVariables}
                       for v in ("orifice_d", "controller", "alpha_out"))
    if has_variants:   # the variants of docs/model/fda_variants.md, on case 5
        c5 = PRESETS["case5"]
        fdas += [c5.replace(variant="orifice", orifice_d=0.6 * c5.channel_diameter)]
        fdas += [c5.replace(variant="active", controller=c, adaptive_x0=0.003)
                 for c in ("skyhook", "adaptive")]
        labels += ["orifice", "skyhook", "adaptive"]
    err = reference_check(path, fdas, duration=args.duration_s, dt=args.dt)
    h = STANDARD_HARMONIC
    print(f"\nharmonic test: z_c {h['amp_c']} m, z_b {h['amp_b']} m at {h['freq']} Hz "
          f"(phase {h['phase_b']} rad), {args.duration_s} s, dt {args.dt} s; "
          "max |FMU - reference| / max |reference|")
    print(f"{'case/sign':<12} {'F_car':>9} {'F_bogie':>9} {'z_pi':>9} {'s_rel':>9} {'dp':>9}")
    if not has_variants:
        print("(this FMU has no variant variables: only the passive FDA is checked)")
    for lab, e in zip(labels, err):
        print(f"{lab:<12} " + " ".join(f"{x:9.2e}" for x in e))
    worst = float(err.max())
    ok = worst <= args.tol and not problems
    print(f"max relative error {worst:.3e} (tolerance {args.tol:g}): {'OK' if ok else 'FAILED'}")
    return 0 if ok else 1
