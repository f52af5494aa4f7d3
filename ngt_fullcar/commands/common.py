"""Options and spec building shared by the commands that run the full car.

A spec is built in three layers (``ngt_fullcar.spec.build_spec``): the defaults,
then ``--params FILE.toml``, then the flags given on the command line. A flag that is
not given does not override the TOML file.
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
from pathlib import Path

import numpy as np

from ..constants import KMH
from ..errors import ParameterError
from ..errors import FMUError
from ..fda import PRESETS, preset
from ..io import atomic_write_json, user_cache_dir
from ..model.fda_fmu import check_fmu, reference_check
from ..parameters import (CREEP_LAWS, LATERAL_DAMPERS, PROFILES, VEHICLES, YAW_DAMPERS,
                          ModelParams)
from ..paramtools import read_toml
from ..spec import RunSpec, build_spec, file_digest, normalize_case

#: flag -> (section, field, factor to SI)
RUN_FLAGS = {"speed_kmh": ("run", "speed", 1 / KMH), "duration_s": ("run", "duration", 1.0),
             "seed": ("run", "seed", None), "step_s": ("solver", "step", 1.0),
             "lambda_min_m": ("track", "lambda_min", 1.0),
             "lambda_max_m": ("track", "lambda_max", 1.0),
             "variant": ("fda", "variant", None), "controller": ("fda", "controller", None),
             "orifice_d_mm": ("fda", "orifice_d", 1e-3),
             "carbody": ("carbody", "model", None), "bending_hz": ("carbody", "bending_hz", 1.0),
             "model": ("lateral", "model", None), "profile": ("wheelrail", "profile", None),
             "conicity": ("wheelrail", "conicity", None), "creep": ("wheelrail", "creep", None),
             "friction": ("wheelrail", "friction", None),
             "yaw_damper": ("lateral", "yaw_damper", None),
             "lateral_damper": ("lateral", "lateral_damper", None)}
#: the flags that only the car in 3-D takes
THREE_D_FLAGS = ("profile", "conicity", "creep", "friction", "yaw_damper", "lateral_damper")
#: parameter path -> the flag that sets it, to name the flag in error messages
FLAG_OF = {f"{sec}.{field}": "--" + flag.replace("_", "-")
           for flag, (sec, field, _) in RUN_FLAGS.items()}


def command_line(args=None) -> str:
    """The command as the user typed it (``ngt-fullcar ...``), for the outputs' headers.

    Parameters
    ----------
    args : argparse.Namespace, optional
        The parsed arguments: ``ngt_fullcar.cli.main`` keeps the list it was called with
        in ``args._argv`` (a scenario script passes its own list, and ``sys.argv`` is then
        the script's); without it, ``sys.argv``.
    """
    argv = getattr(args, "_argv", None)
    argv = sys.argv[1:] if argv is None else argv
    return "ngt-fullcar " + " ".join(shlex.quote(a) for a in argv) if argv else "ngt-fullcar"


def add_run_options(p: argparse.ArgumentParser, seed: bool = True) -> None:
    """The options of run, table52 and sweep that set run parameters."""
    p.add_argument("--params", metavar="FILE.toml", default=None,
                   help="parameter overrides: tables [vehicle], [track_model], [contact], "
                        "[track], [solver], [run], [fda]; flags given here win over the file")
    p.add_argument("--speed-kmh", type=float, default=None,
                   help="running speed [km/h] (default 440, the study's 1.1 x 400 km/h; "
                        "valid up to 600)")
    p.add_argument("--duration-s", type=float, default=None, help="simulated time [s] (default 100)")
    if seed:
        p.add_argument("--seed", type=int, default=None, help="irregularity seed (default 1)")
    p.add_argument("--step-s", type=float, default=None, help="time step [s] (default 1.25e-3)")
    p.add_argument("--lambda-min-m", type=float, default=None,
                   help="shortest irregularity wavelength [m] (default 3)")
    p.add_argument("--lambda-max-m", type=float, default=None,
                   help="longest irregularity wavelength [m] (default 150)")
    c = p.add_argument_group("car body (docs/model/carbody.md; also [carbody] in TOML)")
    c.add_argument("--carbody", choices=("rigid", "flexible"), default=None,
                   help="rigid (default) or flexible: a free-free beam with its first vertical "
                        "bending mode (2 %% modal damping)")
    c.add_argument("--bending-hz", type=float, default=None,
                   help="first vertical bending frequency of the flexible car body [Hz] "
                        "(default 10; must lie above the rigid modes)")
    m = p.add_argument_group("the car in 3-D (docs/model/lateral.md; also [lateral], [wheelrail])")
    m.add_argument("--model", choices=("vertical", "3d"), default=None,
                   help="vertical: the study's model (default); 3d: lateral, yaw and roll "
                        "freedom, wheel-rail creep, curves")
    m.add_argument("--vehicle", choices=tuple(VEHICLES), default=None,
                   help="the parameter set: ngt (the study's car, default) or mb1 (the "
                        "Manchester benchmark vehicle 1)")
    m.add_argument("--profile", choices=PROFILES, default=None,
                   help="wheel/rail profiles of --model 3d (default conical)")
    m.add_argument("--conicity", type=float, default=None,
                   help="equivalent conicity of the conical profile, in (0, 0.6] (default 0.2)")
    m.add_argument("--creep", choices=CREEP_LAWS, default=None,
                   help="creep law of --model 3d (default linear: Kalker)")
    m.add_argument("--friction", type=float, default=None,
                   help="coefficient of friction, in (0, 1] (default 0.4 dry; 0.2 wet)")
    add_damper_options(m)
    g = p.add_argument_group("FDA variants (docs/model/fda_variants.md; also [fda] in TOML)")
    g.add_argument("--variant", choices=("passive", "orifice", "active"), default=None,
                   help="passive: the study's FDA (default); orifice: with an orifice of "
                        "--orifice-d-mm in the channel; active: controlled cross-section")
    g.add_argument("--controller", choices=("passive", "skyhook", "adaptive", "scheduled"),
                   default=None,
                   help="controller of --variant active: passive (alpha fixed), skyhook (on-off "
                        "between alpha_min and alpha_max), adaptive (alpha from the running "
                        "stroke amplitude), scheduled (alpha_low or alpha_high from the "
                        "wavelength content; sched_* in [fda], docs/model/scheduled_fda.md)")
    g.add_argument("--orifice-d-mm", type=float, default=None,
                   help="orifice diameter [mm] of --variant orifice (at most the channel's)")


def add_damper_options(p) -> None:
    """``--yaw-damper`` and ``--lateral-damper`` (the car in 3-D)."""
    p.add_argument("--yaw-damper", choices=YAW_DAMPERS, default=None,
                   help="the yaw damper per side: conventional (default), fda (the yaw FDA of "
                        "[yaw_fda] in its place) or fda+conventional (both); "
                        "docs/model/yaw_fda.md")
    p.add_argument("--lateral-damper", choices=LATERAL_DAMPERS, default=None,
                   help="the lateral secondary damper per side: conventional (default), fda "
                        "([lateral_fda]) or fda+conventional")


def flags_from_args(args) -> dict:
    """The nested SI overrides of the flags that were given."""
    flags: dict = {}
    for name, (sec, field, factor) in RUN_FLAGS.items():
        v = getattr(args, name, None)
        if v is None:
            continue
        flags.setdefault(sec, {})[field] = v if factor is None else v * factor
    return flags


def toml_from_args(args) -> dict | None:
    return read_toml(args.params) if getattr(args, "params", None) else None


def name_flags(exc: ParameterError) -> ParameterError:
    """The same error with the parameter named as the flag that sets it (if one does)."""
    msg = str(exc)
    for path, flag in FLAG_OF.items():
        if msg.startswith(path + " "):
            if path == "fda.orifice_d":
                import re
                m = re.match(r"fda\.orifice_d = ([-+0-9.eE]+|nan|inf) is not allowed: must be in "
                             r"\(0, ([0-9.eE+-]+)\] m(.*)", msg)
                if m:
                    return ParameterError(f"{flag} = {float(m.group(1)) * 1e3:g} is not allowed: "
                                          f"must be in (0, {float(m.group(2)) * 1e3:.4g}] mm"
                                          f"{m.group(3)}")
            if path == "run.speed":
                try:
                    v = float(msg.split(" = ", 1)[1].split(" ", 1)[0]) * KMH
                    rest = msg.split(" is not allowed", 1)[1]
                    return ParameterError(f"{flag} = {v:g} is not allowed{rest}")
                except (IndexError, ValueError):
                    pass
            return ParameterError(f"{flag} ({path}){msg[len(path):]}")
    return exc


def _default_orifice(case, toml: dict | None, flags: dict) -> None:
    """``--variant orifice`` without a diameter (neither ``--orifice-d-mm`` nor
    ``fda.orifice_d`` in the file): the channel's own diameter, the orifice that changes
    nothing of the bore and adds only the plate's loss (in place)."""
    f = flags.get("fda", {})
    tf = (toml or {}).get("fda", {})
    if (f.get("variant", tf.get("variant")) != "orifice" or "orifice_d" in f or "orifice_d" in tf
            or normalize_case(case) == "baseline"):
        return
    geo = {k: v for k, v in tf.items() if k in ("alpha", "R")}
    flags.setdefault("fda", {})["orifice_d"] = preset(normalize_case(case)).replace(
        **geo).channel_diameter


def spec_from_args(args, case="baseline", fda_mode: str = "native", fmu=None,
                   toml: dict | None = None) -> RunSpec:
    """defaults (or the ``--vehicle`` preset) -> ``--params`` (or ``toml``, tables already
    read) -> flags, for one case; a 3-D-only flag with the vertical model is refused.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line (``--vehicle``, ``--params`` and the parameter flags).
    case : str or int
        ``baseline`` or 1..5: the FDA defaults to that case's Table 5.1 preset.
    fda_mode : {"native", "fmu"}
        How the FDA is modelled; ignored for the baseline.
    fmu : str or Path, optional
        FMU file for ``fda_mode="fmu"``.
    toml : dict, optional
        Tables already read from a parameter file; None: read from ``--params``.
    """
    base = None
    if getattr(args, "vehicle", None):
        vp, lp = VEHICLES[args.vehicle]
        base = ModelParams(vehicle=vp, lateral=lp)
    toml = toml if toml is not None else toml_from_args(args)
    flags = flags_from_args(args)
    try:
        _default_orifice(case, toml, flags)
        spec = build_spec(case, fda_mode, toml=toml, flags=flags, fmu=fmu, base=base)
    except ParameterError as exc:
        raise name_flags(exc) from None
    if not spec.params.lateral.three_d:
        given = [f for f in THREE_D_FLAGS if getattr(args, f, None) is not None]
        if given:
            raise ParameterError(f"--{given[0]} applies to the car in 3-D only: add --model 3d "
                                 "(or lateral.model = '3d' in --params)")
    return spec


#: the first-use check of a user's FMU: the harmonic test of ``fmu check`` on case 5,
#: shortened, and the largest relative error it accepts. [A] 1 %: a swapped value
#: reference, a wrong sign or unit gives errors of order 1; a correct FMU with another
#: integrator stays far below (ours: 1e-6 at this step)
FIRST_USE_CHECK = {"duration": 0.5, "dt": 2e-4, "tol": 0.01}


def fmu_check_cache() -> Path:
    """Where passed first-use checks are remembered, by the FMU's digest:
    ``$NGT_CACHE_DIR/fmu_checks`` or ``~/.cache/ngt_fullcar/fmu_checks``."""
    return user_cache_dir("fmu_checks")


def first_use_check(path) -> dict:
    """The harmonic check of an FMU against the reference equations, once per FMU file
    (cached by its digest); a one-line FMUError if it fails.

    Parameters
    ----------
    path : path
        The FMU (already through ``check_fmu``).

    Returns
    -------
    dict
        ``{"digest", "max_relative_error", "tolerance", "cached"}``.
    """
    digest = file_digest(path)
    mark = fmu_check_cache() / f"{digest}.json"
    try:
        rec = json.loads(mark.read_text())
        if rec.get("digest") == digest and rec.get("max_relative_error", 1.0) <= rec.get("tolerance", 0):
            return {**rec, "cached": True}
    except (OSError, ValueError, AttributeError):
        pass
    c = FIRST_USE_CHECK
    try:
        err = float(np.max(reference_check(path, [PRESETS["case5"]], duration=c["duration"],
                                           dt=c["dt"])))
    except FMUError:
        raise
    except Exception as exc:  # noqa: BLE001 - any failure of a foreign binary: one line
        raise FMUError(f"FMU {str(path)!r} failed its first-use check (the harmonic test of "
                       f"'ngt-fullcar fmu check'): {type(exc).__name__}: "
                       f"{str(exc).splitlines()[0] if str(exc) else ''}") from None
    if not (err <= c["tol"]):
        raise FMUError(f"FMU {str(path)!r} failed its first-use check: its forces differ from the "
                       f"FDA equations by {err:.3g} (relative, allowed {c['tol']:g}) in the harmonic "
                       "test; see 'ngt-fullcar fmu check', or give --skip-fmu-check to run it anyway")
    rec = {"digest": digest, "max_relative_error": err, "tolerance": c["tol"]}
    try:
        mark.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_json(mark, rec)
    except OSError:
        pass           # an unwritable cache: the check runs again next time
    return {**rec, "cached": False}


def checked_fmu(path, skip_check: bool = False) -> str | None:
    """The ``--fmu`` file, checked before any computing (None: ours): its archive and
    description, then on first use the harmonic check (unless ``skip_check``)."""
    if path is None:
        return None
    check_fmu(path)
    if not skip_check:
        first_use_check(path)
    # absolute: a worker (a Dask worker in another working folder) finds the same file
    return str(Path(path).resolve())


def add_fmu_options(p) -> None:
    """``--fmu`` and ``--skip-fmu-check``."""
    p.add_argument("--fmu", default=None, metavar="PATH",
                   help="FMU to use with --fda fmu (default: ours); checked against the FDA "
                        "equations on its first use")
    p.add_argument("--skip-fmu-check", action="store_true",
                   help="run --fmu without its first-use harmonic check (at your own risk: a "
                        "wrong FMU then gives wrong numbers)")
