"""One full-car run: build, solve, measure, and return a :class:`RunResult`.

The run
-------
1. The track module gives the rail heights under each of the eight wheels on the
   time grid t_k = k h (design geometry plus irregularities). The irregularities
   fade in with a raised-cosine ramp over ``fade_in`` seconds, so that the run
   starts from the static equilibrium without an initial transient; the design
   geometry starts on a straight at zero height and needs no ramp.
2. Exudyn integrates the car with generalized-alpha at a fixed step. Once per
   step a pre-step function writes the eight heights of that step into Exudyn
   symbolic variables, which the contact forces read in C++. With the FDA as FMU,
   the same function also drives the four FMU instances (see
   :mod:`ngt_fullcar.model.fda_fmu_coupling`).
3. The floor accelerations are split into the quasi-static part that the design
   geometry imposes (v^2 times the vertical curvature of the design line, at the
   floor point) and the dynamic rest; comfort indices come from
   :mod:`ngt_fullcar.comfort`, over the evaluation window (the last
   ``eval_fraction`` of the run, the study's "90 % of the running distance").
"""

from __future__ import annotations

import hashlib
import json
import platform
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import __version__
from .fda import FDAParams, preset
from .io import atomic_save_npz, atomic_write_json
from .parameters import ModelParams, ParameterError, check_choice

CASES = ("baseline", "case1", "case2", "case3", "case4", "case5")
FDA_MODES = ("none", "native", "fmu")
POSITIONS = ("front", "centre", "rear")
#: the floor position of the study's Table 5.2; the thesis does not state it
#: (section 5.5 shows the car-body acceleration of the leading car); we use the
#: car-body centre and report all three
TABLE_POSITION = "centre"
#: steps between Jacobian updates signalled by the pre-step function (0.1 s at 1 ms)
JACOBIAN_REFRESH_STEPS = 100


class SimulationError(RuntimeError):
    """The solver failed or produced non-finite values; nothing was written."""


def normalize_case(case: str | int) -> str:
    """'baseline', 'case1'..'case5'; accepts 0..5, '1'..'5'."""
    c = str(case).strip().lower()
    if c in ("0", "base", "none"):
        c = "baseline"
    if c in ("1", "2", "3", "4", "5"):
        c = "case" + c
    check_choice("case", c, CASES)
    return c


def software_versions() -> dict:
    import exudyn
    import scipy
    out = {"ngt_fullcar": __version__, "exudyn": exudyn.__version__, "numpy": np.__version__,
           "scipy": scipy.__version__, "python": platform.python_version(),
           "platform": platform.platform()}
    try:
        import fmpy
        out["fmpy"] = fmpy.__version__
    except Exception:  # pragma: no cover - fmpy is a dependency
        pass
    return out


def raised_cosine(t: np.ndarray, duration: float) -> np.ndarray:
    """0 at t = 0 rising smoothly (C1) to 1 at t = duration."""
    if duration <= 0:
        return np.ones_like(t)
    x = np.clip(t / duration, 0.0, 1.0)
    return 0.5 - 0.5 * np.cos(np.pi * x)


@dataclass
class RunResult:
    """Summary and time series of one run."""

    summary: dict
    series: dict = field(default_factory=dict)

    def save(self, out_dir: str | Path, plots: bool = True) -> Path:
        """Write ``timeseries.npz``, plots, then ``summary.json`` last (all atomic).

        ``summary.json`` exists only for a complete, successful run.
        """
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        atomic_save_npz(out / "timeseries.npz", **self.series)
        if plots:
            from .report import plot_run
            plot_run(self, out)
        atomic_write_json(out / "summary.json", self.summary)
        return out

    @classmethod
    def load(cls, out_dir: str | Path) -> "RunResult":
        out = Path(out_dir)
        summary = json.loads((out / "summary.json").read_text())
        series = {}
        if (out / "timeseries.npz").exists():
            with np.load(out / "timeseries.npz") as z:
                series = {k: z[k] for k in z.files}
        return cls(summary, series)


def resolve_fda(case: str, fda_mode: str, fda: FDAParams | None) -> tuple[str, FDAParams | None]:
    """The FDA of a case: the preset of Table 5.1 unless ``fda`` overrides it."""
    case = normalize_case(case)
    check_choice("fda", fda_mode, FDA_MODES)
    if case == "baseline":
        return "none", None
    if fda_mode == "none":
        raise ParameterError(f"case {case!r} has an FDA: --fda must be native or fmu, not none")
    return fda_mode, fda if fda is not None else preset(case)


def settings_hash(case: str, fda_mode: str, params: ModelParams, fda: FDAParams | None,
                  fmu_path: str | None = None) -> str:
    """Hash of everything that determines a run's numbers (and the code version)."""
    key = {"case": case, "fda_mode": fda_mode, "params": params.to_dict(),
           "fda": fda.to_dict() if fda else None, "version": __version__,
           "fmu": _file_digest(fmu_path) if fmu_path else None}
    return hashlib.sha256(json.dumps(key, sort_keys=True, default=str).encode()).hexdigest()[:16]


def _file_digest(path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:16]


def rail_inputs(params: ModelParams, wheel_x, n_steps: int, step: float, fade_in: float,
                semi_width: float):
    """Rail heights under the 8 contacts on t_k = k h, k = 0..n_steps.

    Returns
    -------
    t : (n+1,) array
    heights : (n+1, 8) array, columns wheelset-major, left then right [m]
    rates : (n+1, 8) array [m/s]
    exc : the excitation (geometry and irregularities as switched on)
    """
    from .track import build_excitation
    run, tr = params.run, params.track
    t = np.arange(n_steps + 1) * step
    exc = build_excitation(tr, wheel_x, run.speed, run.duration, run.seed, semi_width=semi_width)
    zl, zr = exc.heights(t)
    dl, dr = exc.rates(t)
    if tr.irregularities and fade_in > 0:
        geo = build_excitation(tr.replace(irregularities=False), wheel_x, run.speed,
                               run.duration, run.seed, semi_width=semi_width)
        gl, gr = geo.heights(t)
        gdl, gdr = geo.rates(t)
        ramp = raised_cosine(t, fade_in)[:, None]
        dramp = np.gradient(ramp[:, 0], t)[:, None]
        dl = gdl + ramp * (dl - gdl) + dramp * (zl - gl)
        dr = gdr + ramp * (dr - gdr) + dramp * (zr - gr)
        zl = gl + ramp * (zl - gl)
        zr = gr + ramp * (zr - gr)
    heights = np.empty((t.size, 8))
    rates = np.empty((t.size, 8))
    heights[:, 0::2], heights[:, 1::2] = zl, zr
    rates[:, 0::2], rates[:, 1::2] = dl, dr
    return t, heights, rates, exc


def fade_in_time(params: ModelParams) -> float:
    """Irregularity ramp: 2 s, but at most half the discarded lead-in of the run."""
    run = params.run
    return min(2.0, 0.5 * (1 - run.eval_fraction) * run.duration) if run.eval_fraction < 1 else 0.0


def run_case(case: str | int = "baseline", fda_mode: str = "native",
             params: ModelParams | None = None, fda: FDAParams | None = None,
             fmu_path: str | Path | None = None, symbolic: bool = True,
             progress: bool = False, keep_series: bool = True) -> RunResult:
    """Simulate one case of Table 5.2.

    Parameters
    ----------
    case : str or int
        "baseline" or "case1".."case5" (Table 5.1).
    fda_mode : {"native", "fmu"}
        How the FDA enters (ignored for the baseline).
    params : ModelParams, optional
        Defaults to the embedded defaults (440 km/h, 100 s, seed 1).
    fda : FDAParams, optional
        Overrides the case's preset.
    fmu_path : path, optional
        FMU for ``fda_mode="fmu"`` (default: ours, built when missing or stale).
    symbolic : bool
        Symbolic (C++) user functions; False uses Python callbacks (slow; debugging).
    progress : bool
        Show a progress bar.

    Returns
    -------
    RunResult
    """
    import exudyn as exu

    from .model._exu import ESYM, simulation_settings
    from .model.vehicle import build_full_car

    params = params or ModelParams()
    case = normalize_case(case)
    fda_mode, fda = resolve_fda(case, fda_mode, fda)
    run, sol = params.run, params.solver
    h = sol.step
    n_steps = int(round(run.duration / h))
    if n_steps < 10:
        raise ParameterError(f"duration = {run.duration} is too short for step = {h}: "
                             "need at least 10 steps")
    wall0 = time.perf_counter()

    model = build_full_car(params, fda, fda_mode, symbolic=symbolic)
    mbs = model.mbs
    fade = fade_in_time(params)
    t_grid, heights, rates, exc = rail_inputs(params, model.wheel_x, n_steps, h, fade,
                                              params.vehicle.contact_semi_width)
    if not np.all(np.isfinite(heights)):
        raise SimulationError("the track excitation contains non-finite values")
    rows = heights.tolist()
    rate_rows = rates.tolist() if any(n is not None for n in model.rate_names) else None
    names = model.var_names
    rate_names = [n for n in model.rate_names if n is not None]
    # bound setters of the symbolic variables: no name lookup per step
    setters = [ESYM.variables.Get(n).SetValue for n in names]
    rate_setters = [ESYM.variables.Get(n).SetValue for n in rate_names]
    inv_h = 1.0 / h
    bar = _progress(progress, run.duration, f"{case}/{fda_mode}")
    coupling = None
    if fda_mode == "fmu":
        from .model.fda_fmu_coupling import FmuCoupling
        coupling = FmuCoupling.for_full_car(model, fda, fmu_path, h)

    state = {"k_done": 0}

    def pre_step(mbs_, t):
        k = int(t * inv_h + 0.5)  # t is the end time of the step being solved
        if k > n_steps:
            k = n_steps
        row = rows[k]
        for setter, val in zip(setters, row):
            setter(val)
        if rate_setters:
            for setter, val in zip(rate_setters, rate_rows[k]):
                setter(val)
        if not symbolic:
            for name, val in zip(names, row):
                mbs_.variables[name] = val
            if rate_names:
                for name, val in zip(rate_names, rate_rows[k]):
                    mbs_.variables[name] = val
        if coupling is not None:
            coupling.pre_step(t)
        if k % JACOBIAN_REFRESH_STEPS == 0:
            # the car rolls with the cant (up to 0.05 rad, roll stiffness ~ cos^2): keep the
            # modified-Newton Jacobian current (2.0 instead of 3.7 Newton iterations per step)
            mbs_.solverSignalJacobianUpdate = True
        if bar is not None and k - state["k_done"] >= 1000:
            bar.update((k - state["k_done"]) * h)
            state["k_done"] = k
        return True

    mbs.SetPreStepUserFunction(pre_step)
    mbs.Assemble()
    if coupling is not None:
        coupling.initialize()
    ss = simulation_settings(h, n_steps * h, sol.spectral_radius, sol.newton_rel_tol,
                             sol.modified_newton, output_period=_output_period(run.output_rate, h))
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    try:
        ok = mbs.SolveDynamic(ss)
    except Exception as exc_:  # Exudyn raises SolverError on Newton failure
        try:
            t_fail = float(mbs.systemData.GetTime())
        except Exception:  # pragma: no cover - older Exudyn
            t_fail = float("nan")
        raise SimulationError(f"solver failed at t = {t_fail:.4f} s ({exc_})") from None
    finally:
        if bar is not None:
            bar.close()
        if coupling is not None:
            coupling.close()
    if ok is False:
        raise SimulationError("solver did not succeed")
    solve_wall = time.perf_counter() - wall0

    series = collect_series(model, exc, fda_mode, coupling)
    _check_finite(series)
    summary = summarize(series, params, case, fda_mode, fda, solve_wall, fade)
    summary["settings_hash"] = settings_hash(case, fda_mode, params, fda,
                                             str(fmu_path) if fmu_path else None)
    if coupling is not None:
        summary["fmu"] = coupling.describe()
    return RunResult(summary, series if keep_series else {})


def _output_period(rate: float, h: float) -> float:
    # an integer number of steps, at least one
    return max(1, int(round(1.0 / (rate * h)))) * h


def _progress(enabled: bool, total: float, desc: str):
    if not enabled:
        return None
    from tqdm import tqdm
    return tqdm(total=total, unit="s", desc=desc, leave=False,
                bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.0f}/{total:.0f} s simulated [{elapsed}<{remaining}]")


def _check_finite(series: dict) -> None:
    for k, v in series.items():
        if v.dtype.kind == "f" and not np.all(np.isfinite(v)):
            bad = np.where(~np.isfinite(v))[0]
            t = series["t"][bad[0] % len(series["t"])] if len(bad) else float("nan")
            raise SimulationError(f"non-finite values in {k} from t = {t:.4f} s")


def collect_series(model, exc, fda_mode: str, coupling=None) -> dict:
    """Sensor data as named arrays over the output times (SI units)."""
    b = model.builder
    acc = {p: b.stored(f"acc_{p}") for p in POSITIONS}
    t = acc["centre"][:, 0]
    s = {"t": t}
    for p in POSITIONS:
        s[f"acc_z_{p}"] = acc[p][:, 3]
        qs = exc.design_vertical_acceleration(t, model.floor_x[p])
        s[f"acc_z_qs_{p}"] = np.asarray(qs, dtype=float)
        s[f"acc_z_dyn_{p}"] = s[f"acc_z_{p}"] - s[f"acc_z_qs_{p}"]
    cb = b.stored("carbody_coords")
    s["carbody_bounce"], s["carbody_roll"], s["carbody_pitch"] = cb[:, 3], cb[:, 4], cb[:, 5]
    # what a floor accelerometer (normal to the floor) reads, less 1 g: the car body rolls
    # with the cant, and in a curve the quasi-static centripetal v^2 kappa (lateral
    # motion is held, so its design value) has a component along the floor normal
    phi = s["carbody_roll"]
    g = 9.81
    for p in POSITIONS:
        s_track = exc.s(t, model.floor_x[p])
        a_y = model.params.run.speed ** 2 * np.asarray(exc.layout.curvature(s_track), dtype=float)
        if not model.params.track.geometry:
            a_y = np.zeros_like(t)
        s[f"acc_z_body_{p}"] = s[f"acc_z_{p}"] * np.cos(phi) - a_y * np.sin(phi) - g * (1 - np.cos(phi))
    s["sec_stroke"] = np.stack([b.stored(f"sec_{j}{sd}_disp")[:, 3] for j in (0, 1) for sd in "lr"], 1)
    s["sec_stroke"] -= s["sec_stroke"][0]
    s["prim_stroke"] = np.stack([b.stored(f"prim_{i}{sd}_disp")[:, 3] for i in range(4) for sd in "lr"], 1)
    s["prim_stroke"] -= s["prim_stroke"][0]
    # compression positive: the wheel load on the rail
    s["wheel_force"] = np.stack([-b.stored(f"contact_{i}{sd}")[:, 3] for i in range(4) for sd in "lr"], 1)
    s["sleeper_z"] = np.stack([b.stored(f"sleeper{i}_coords")[:, 3] for i in range(4)], 1)
    s["sleeper_roll"] = np.stack([b.stored(f"sleeper{i}_coords")[:, 4] for i in range(4)], 1)
    s["ballast_z"] = np.stack([b.stored(f"ballast_{i}{sd}")[:, 1] for i in range(4) for sd in "lr"], 1)
    s["bogie_z"] = np.stack([b.stored(f"bogie{j}_coords")[:, 3] for j in (0, 1)], 1)
    s["wheelset_z"] = np.stack([b.stored(f"wheelset{i}_coords")[:, 3] for i in range(4)], 1)
    if fda_mode == "native":
        s["fda_s_rel"] = np.stack([b.stored(f"fda{k}_damper_disp")[:, 3] for k in range(4)], 1)
        s["fda_damper_force"] = np.stack([b.stored(f"fda{k}_damper_force")[:, 3] for k in range(4)], 1)
        # force of the plunger spring on the bogie frame (marker 0 of the spring), + up
        s["fda_plunger_force"] = np.stack([b.stored(f"fda{k}_spring_force")[:, 3] for k in range(4)], 1)
    elif fda_mode == "fmu":
        s.update(coupling.series(t))
    return s


def evaluation_mask(t: np.ndarray, duration: float, eval_fraction: float) -> np.ndarray:
    """The last ``eval_fraction`` of the run."""
    return t >= (1.0 - eval_fraction) * duration - 1e-12


def summarize(series: dict, params: ModelParams, case: str, fda_mode: str,
              fda: FDAParams | None, wall: float, fade: float) -> dict:
    """The summary.json content of a run."""
    from . import comfort

    run = params.run
    t = series["t"]
    mask = evaluation_mask(t, run.duration, run.eval_fraction)
    fs = 1.0 / np.median(np.diff(t))
    out = {"case": case, "fda": fda_mode, "speed_kmh": run.speed * 3.6,
           "duration_s": run.duration, "seed": run.seed, "step_s": params.solver.step,
           "output_rate_hz": fs,
           "evaluation_window_s": [float(t[mask][0]), float(t[mask][-1])],
           "fade_in_s": fade, "table_position": TABLE_POSITION}
    for key, sig in (("rms_acc_z_m_s2", "acc_z"), ("rms_acc_z_dyn_m_s2", "acc_z_dyn"),
                     ("rms_acc_z_qs_m_s2", "acc_z_qs"), ("rms_acc_z_body_m_s2", "acc_z_body")):
        out[key] = {p: float(np.sqrt(np.mean(series[f"{sig}_{p}"][mask] ** 2))) for p in POSITIONS}
    out["wz"], out["a_w_rms_m_s2"], out["n_mv_vertical"] = {}, {}, {}
    for p in POSITIONS:
        c = comfort.comfort_summary(series[f"acc_z_{p}"][mask], fs, "vertical")
        out["wz"][p] = float(c["wz"])
        out["a_w_rms_m_s2"][p] = float(c["a_w_rms_m_s2"])
        out["n_mv_vertical"][p] = float(c["n_mv_1axis"])
    wf = series["wheel_force"][mask]
    out["max_wheel_force_N"] = float(wf.max())
    out["min_wheel_force_N"] = float(wf.min())
    out["rms_dyn_wheel_force_N"] = float(np.sqrt(np.mean((wf - wf.mean(0)) ** 2)))
    full = series["wheel_force"]
    lost = np.where(full.min(1) <= 0)[0]
    out["contact_loss"] = bool(lost.size)
    out["contact_loss_first_t_s"] = float(t[lost[0]]) if lost.size else None
    out["max_sec_stroke_m"] = float(np.abs(series["sec_stroke"][mask]).max())
    if "fda_s_rel" in series:
        s_rel = series["fda_s_rel"][mask]
        out["fda_max_s_rel_m"] = float(np.abs(s_rel).max())
        out["fda_rms_s_rel_m"] = float(np.sqrt(np.mean(s_rel ** 2)))
        out["fda_max_plunger_force_N"] = float(np.abs(series["fda_plunger_force"][mask]).max())
        if fda is not None:
            out["fda_stroke_margin_m"] = float(fda.stroke / 2 - out["fda_max_s_rel_m"])
    out["fda_params"] = fda.to_dict() if fda else None
    out["wall_time_s"] = wall
    out["wall_time_per_simulated_s"] = wall / run.duration
    out["software"] = software_versions()
    out["params"] = params.to_dict()
    return out
