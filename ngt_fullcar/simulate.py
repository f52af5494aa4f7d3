"""One full-car run: build, solve, measure, and return a ``RunResult``.

The run
-------
1. ``ngt_fullcar.track.rail_inputs`` gives the rail heights under each of the
   eight wheels on the time grid t_k = k h (design geometry plus irregularities,
   the irregularities faded in over the first seconds so that the run starts from
   the static equilibrium).
2. Exudyn integrates the car (``ngt_fullcar.model.fullcar``) with
   generalized-alpha at a fixed step. Once per step an
   ``ngt_fullcar.model._exu.InputFeeder`` writes the heights of that step into
   Exudyn symbolic variables, which the contact forces read in C++. With the FDA as
   FMU, the same pre-step function also drives the four FMU instances
   (``ngt_fullcar.model.fda_fmu_coupling``).
3. The model returns its named series (``FullCarModel.series``); the comfort
   indices come from ``ngt_fullcar.comfort``, over the evaluation window (the
   last ``eval_fraction`` of the run, the study's "90 % of the running distance").
"""

from __future__ import annotations

import math
import os
import platform
import signal
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import exudyn as exu
import fmpy
import numpy as np
import scipy
from tqdm import tqdm

from . import __version__, comfort
from .constants import G_ACC, KMH, POSITIONS, TABLE_POSITION
from .errors import SimulationError, UserError
from .io import atomic_save_npz, atomic_write_json, read_json
from .model._exu import InputFeeder, simulation_settings
from .model.elements.fda import split_groups as split_fda_groups
from .model.fullcar import build_full_car, build_vehicle, passive_fda_mode
from .parameters import ModelParams, output_period
from .spec import RunSpec
from .track import RailInputs

#: steps between Jacobian updates signalled by the pre-step function (0.125 s at 1.25 ms)
JACOBIAN_REFRESH_STEPS = 100
#: memory a run may use for its stored series [MB] unless NGT_MAX_MEMORY_MB says otherwise
DEFAULT_MEMORY_MB = 2000.0
#: the largest share of the evaluation window with a wheel in tension (contact loss) for
#: which the run counts as inside the model's validity: the contact is a linear spring, so
#: a lifted wheel is not modelled; 0.1 % is a few short events at most
MAX_CONTACT_LOSS_SHARE = 1e-3
#: bytes per stored sample and per sensor channel (Exudyn stores time + components as
#: float64; the series and the summary hold about three more copies)
_BYTES_PER_SAMPLE = 8 * 4 * 4
#: version of the summary.json layout; a cached run of another version is recomputed
#: (3: the ``carbody`` entry, rms and Wz along the car; 4: the band-pass filtered
#: instability criterion of the car in 3-D; 5: ``safety`` apart from the model's validity,
#: the real profiles' quantities; 6: ``spec`` without the parameters, which ``params`` holds)
SUMMARY_SCHEMA = 6


class CorruptRun(UserError):
    """A stored run is incomplete or invalid (named in the message)."""


def software_versions() -> dict:
    """Versions of the package, exudyn, numpy, scipy, fmpy, python and the platform."""
    return {"ngt_fullcar": __version__, "exudyn": exu.__version__, "numpy": np.__version__,
            "scipy": scipy.__version__, "fmpy": fmpy.__version__,
            "python": platform.python_version(), "platform": platform.platform()}


@dataclass
class RunResult:
    """Summary and time series of one run.

    ``summary`` is the content of ``summary.json`` (SI values, names with units where
    they cross an interface); ``series`` the named arrays of the model
    (``ngt_fullcar.model.fullcar.FullCarModel.series``).
    """

    summary: dict
    series: dict = field(default_factory=dict)

    def save(self, out_dir: str | Path) -> Path:
        """Write ``timeseries.npz`` (if any series), then ``summary.json`` last (atomic).

        ``summary.json`` is removed first, so that the folder never holds a summary of an
        earlier run beside new series: it exists only for a complete, successful run.
        """
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        (out / "summary.json").unlink(missing_ok=True)
        if self.series:
            atomic_save_npz(out / "timeseries.npz", **self.series)
        atomic_write_json(out / "summary.json", self.summary)
        return out

    @classmethod
    def load(cls, out_dir: str | Path, series: bool = True) -> "RunResult":
        """Read and validate a stored run.

        Raises
        ------
        CorruptRun
            Naming the file, if the summary is missing, not JSON, of another schema,
            lacks a key or holds a non-finite number, or if the series are unreadable.
        """
        out = Path(out_dir)
        path = out / "summary.json"
        summary = read_json(path, CorruptRun)
        validate_summary(summary, path)
        data = {}
        npz = out / "timeseries.npz"
        if series and npz.exists():
            try:
                with np.load(npz) as z:
                    data = {k: z[k] for k in z.files}
            except Exception as exc:  # noqa: BLE001 - any unreadable archive is corrupt
                raise CorruptRun(f"{npz} is unreadable ({type(exc).__name__})") from None
            for k, v in data.items():
                if v.dtype.kind == "f" and not np.all(np.isfinite(v)):
                    raise CorruptRun(f"{npz}: series {k!r} holds non-finite values")
            if "t" not in data:
                raise CorruptRun(f"{npz} has no time series 't'")
        return cls(summary, data)


#: keys every summary must have, with the kind of value
_REQUIRED = {"case": str, "fda": str, "seed": int, "speed_kmh": float, "duration_s": float,
             "rms_acc_z_m_s2": dict, "rms_acc_z_dyn_m_s2": dict, "wz": dict,
             "max_wheel_force_N": float, "min_wheel_force_N": float, "params": dict,
             "spec": dict, "schema": int, "carbody": dict}


def validate_summary(summary, where) -> None:
    """Raise ``CorruptRun`` unless ``summary`` has the layout of this version."""
    if not isinstance(summary, dict):
        raise CorruptRun(f"{where}: not a JSON object")
    if summary.get("schema") != SUMMARY_SCHEMA:
        raise CorruptRun(f"{where}: summary schema {summary.get('schema')!r}, this version "
                         f"writes {SUMMARY_SCHEMA}")
    for key, kind in _REQUIRED.items():
        v = summary.get(key)
        ok = isinstance(v, (int, float)) and not isinstance(v, bool) if kind is float else \
            isinstance(v, kind) and not (kind is int and isinstance(v, bool))
        if not ok:
            raise CorruptRun(f"{where}: {key!r} is missing or not a {kind.__name__}")
    for key in ("rms_acc_z_m_s2", "rms_acc_z_dyn_m_s2", "wz"):
        for p in POSITIONS:
            v = summary[key].get(p)
            if not (isinstance(v, (int, float)) and math.isfinite(v)):
                raise CorruptRun(f"{where}: {key}.{p} = {v!r} is not a finite number")
    _check_finite_json(summary, where, "")


def _check_finite_json(obj, where, path: str) -> None:
    if isinstance(obj, float) and not math.isfinite(obj):
        raise CorruptRun(f"{where}: {path or 'value'} = {obj!r} is not finite")
    if isinstance(obj, dict):
        for k, v in obj.items():
            _check_finite_json(v, where, f"{path}.{k}" if path else str(k))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            _check_finite_json(v, where, f"{path}[{i}]")


def memory_budget_mb() -> float:
    """The memory a run may use for its series [MB] (``NGT_MAX_MEMORY_MB``, default 2000)."""
    raw = os.environ.get("NGT_MAX_MEMORY_MB", "")
    if not raw.strip():
        return DEFAULT_MEMORY_MB
    try:
        v = float(raw)
    except ValueError:
        v = math.nan
    if not (math.isfinite(v) and v > 0):
        raise UserError(f"NGT_MAX_MEMORY_MB = {raw!r} is not allowed: must be a finite number "
                        "of MB > 0")
    return v


def memory_parts_mb(params: ModelParams, channels: int = 40) -> dict:
    """The memory of a run's parts [MB], each with the parameters that set it.

    Returns ``{part: (MB, "the parameters")}``: the stored series (samples x channels,
    with three channels per car-body floor point), the synthesized track (from the
    layout's start to the run's end, 12 arrays of 8 bytes per point) and, for the
    flexible car body, the beam's matrices (four dense (2n)^2 arrays of n elements).
    """
    r, cb = params.run, params.carbody
    samples = r.duration / output_period(r.output_rate, params.solver.step)
    ch = channels + 3 * cb.n_floor_points
    parts = {"series": (samples * ch * _BYTES_PER_SAMPLE / 2 ** 20,
                        f"run.duration = {r.duration:g} s at run.output_rate = {r.output_rate:g} Hz"
                        f" ({cb.n_floor_points} floor points)")}
    track_points = (params.track.start_x + r.speed * r.duration
                    + 2 * params.vehicle.carbody_length) / params.track.dx
    parts["track"] = (track_points * 12 * 8 / 2 ** 20,
                      f"track.dx = {params.track.dx:.3g} m over track.start_x = "
                      f"{params.track.start_x:.3g} m + the run's {r.speed * r.duration:.3g} m")
    if cb.flexible:
        n = params.vehicle.carbody_length / cb.element_length
        parts["beam"] = (4 * (2 * n) ** 2 * 8 / 2 ** 20,
                         f"carbody.element_length = {cb.element_length:.3g} m ({n:.3g} elements)")
    return parts


def estimate_memory_mb(params: ModelParams, channels: int = 40) -> float:
    """Memory of a run [MB]: the sum of ``memory_parts_mb``.

    ``channels`` counts the scalar components of all sensors (about 40 with four FDAs).
    """
    return sum(mb for mb, _ in memory_parts_mb(params, channels).values())


def check_resources(spec: RunSpec) -> None:
    """Refuse a run whose memory would exceed the budget, before anything is computed.

    Raises
    ------
    UserError
        Naming the parameters of the largest part (``memory_parts_mb``), the estimate and
        the limit, and how to raise it.
    """
    parts = memory_parts_mb(spec.params)
    need = sum(mb for mb, _ in parts.values())
    budget = memory_budget_mb()
    if need > budget:
        part, (mb, names) = max(parts.items(), key=lambda kv: kv[1][0])
        hint = {"series": "shorten the run or lower run.output_rate (>= 200 Hz)",
                "track": "raise track.dx or lower track.start_x",
                "beam": "raise carbody.element_length"}[part]
        raise UserError(f"{names} needs about {_mb(mb)} for its {part}; the run needs "
                        f"{_mb(need)} and the limit is {budget:.0f} MB ({hint}, or raise "
                        "NGT_MAX_MEMORY_MB)")


def _mb(mb: float) -> str:
    return f"{mb:.0f} MB" if mb < 1e6 else f"{mb:.2g} MB"


class _Interrupt:
    """SIGINT/SIGTERM during a run: the pre-step stops the solver cleanly, the run raises
    KeyboardInterrupt after it (Exudyn would turn an exception inside a callback into a
    solver failure)."""

    def __init__(self):
        self.flag = [False]
        self._old = {}

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                self._old[sig] = signal.getsignal(sig)
                signal.signal(sig, self._handle)
        return self

    def _handle(self, signum, frame):
        self.flag[0] = True

    def __exit__(self, *exc):
        for sig, h in self._old.items():
            signal.signal(sig, h)
        return False


def fade_in_time(params: ModelParams) -> float:
    """Irregularity ramp [s]: 2 s, but at most half the discarded lead-in of the run."""
    run = params.run
    return min(2.0, 0.5 * (1 - run.eval_fraction) * run.duration) if run.eval_fraction < 1 else 0.0


def evaluation_mask(t: np.ndarray, duration: float, eval_fraction: float) -> np.ndarray:
    """The last ``eval_fraction`` of the run.

    Parameters
    ----------
    t : array
        The output times [s].
    duration : float
        The simulated time [s].
    eval_fraction : float
        The evaluated share of the run, at its end [-].
    """
    return t >= (1.0 - eval_fraction) * duration - 1e-12


def _progress_bar(total: float, desc: str):
    return tqdm(total=total, unit="s", desc=desc, leave=False,
                bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.0f}/{total:.0f} s simulated "
                           "[{elapsed}<{remaining}]")


def run(spec: RunSpec, *, progress: bool = False, keep_series: bool = True,
        symbolic: bool = True) -> RunResult:
    """Simulate one run.

    Parameters
    ----------
    spec : RunSpec
        The run (``RunSpec.for_case`` or ``ngt_fullcar.spec.build_spec``).
    progress : bool
        Show a progress bar over the simulated time.
    keep_series : bool
        Keep the time series in the result (False: summary only).
    symbolic : bool
        Symbolic (C++) user functions; False uses Python callbacks (slow; debugging;
        bit-identical results).

    Returns
    -------
    RunResult

    Raises
    ------
    SimulationError
        If the solver fails or produces non-finite values (naming the simulated time).
    KeyboardInterrupt
        Passed through (the command line reports "interrupted", exit 130).
    """
    params = spec.params
    run_s, sol = params.run, params.solver
    h = sol.step
    n_steps = int(round(run_s.duration / h))
    check_resources(spec)
    wall0 = time.perf_counter()

    model = build_full_car(params, spec.fda_mode, symbolic=symbolic)
    # the pre-step function refers back to the system that holds it: free the system on
    # every way out, or each run leaves it (with its stored output) behind
    try:
        mbs = model.mbs
        fade = fade_in_time(params)
        wall1 = time.perf_counter()
        inputs = RailInputs(params.track, model.wheel_x, run_s.speed, run_s.duration, run_s.seed,
                             n_steps, h, fade, params.vehicle.contact_semi_width,
                             lateral=model.three_d, curve_x=[x for _, x in model.curve_vars])
        exc = inputs.exc
        names = model.input_names()
        with_rates = any(n is not None for n in model.rate_names)
        wall2 = time.perf_counter()
        # the step work of the model's elements (the FMU coupling, a controller)
        tasks = model.tasks(spec.fmu, h, n_steps, symbolic)
        stepping = any(task.has_step for task in tasks)
        bar = _progress_bar(run_s.duration, spec.label) if progress else None

        def advance(k):
            bar.n = k * h
            bar.refresh()
        # the car rolls with the cant (up to 0.05 rad, roll stiffness ~ cos^2): the pre-step
        # keeps the modified-Newton Jacobian current (one refresh every 0.1 s)
        interrupt = _Interrupt()
        feeder = InputFeeder(names, lambda k0, k1: inputs.block(k0, k1, with_rates), n_steps, h,
                             symbolic,
                             hook=_no_step if stepping else None,
                             jacobian_every=JACOBIAN_REFRESH_STEPS,
                             progress=advance if bar is not None else None, stop=interrupt.flag)
        for task in tasks:
            if hasattr(task, "bind_inputs"):
                task.bind_inputs(feeder)
        feeder.install(mbs)
        mbs.Assemble()
        try:
            for task in tasks:
                task.initialize()
            steps = [f for f in (task.step_function() for task in tasks) if f is not None]
            if steps:
                feeder.set_hook(steps[0] if len(steps) == 1 else _chain(steps))
            ss = simulation_settings(h, n_steps * h, sol.spectral_radius, sol.newton_rel_tol,
                                     sol.modified_newton,
                                     output_period=output_period(run_s.output_rate, h))
            if any(task.changes_mass for task in tasks):
                # M_f(alpha) changes every step: the solver must not keep "constant" mass matrices
                ss.timeIntegration.reuseConstantMassMatrix = False
            ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
            try:
                with interrupt:
                    ok = mbs.SolveDynamic(ss)
                if interrupt.flag[0]:
                    raise KeyboardInterrupt
            except KeyboardInterrupt:
                raise
            except Exception as exc_:  # Exudyn raises SolverError on Newton failure
                t_fail = float(mbs.systemData.GetTime())
                first = str(exc_).strip().splitlines()[0] if str(exc_).strip() else type(exc_).__name__
                raise SimulationError(f"the solver failed at t = {t_fail:.4f} s simulated ({first}); "
                                      "check the parameters (a stiffness or damping far out of range "
                                      "makes the run diverge) or reduce solver.step") from None
            finally:
                if bar is not None:
                    bar.close()
        finally:
            for task in tasks:
                task.close()
        if ok is False:
            t_stop = float(mbs.systemData.GetTime())
            raise SimulationError(f"the solver did not succeed (stopped at t = {t_stop:.4f} s "
                                  "simulated)")
        wall3 = time.perf_counter()
        series = model.series(exc, inputs)
        for task in tasks:
            series.update(task.series(series["t"]))
        split_fda_groups(series, model)
        check_finite(series)
        it = mbs.sys["dynamicSolver"].it
        steps = max(1, it.currentStepIndex - 1)
        summary = summarize(series, spec, wall3 - wall0, fade,
                            model.flex.fe.describe() if model.flex is not None else None)
        summary["solver"] = {"steps": steps, "newton_iterations": it.newtonStepsCount,
                             "jacobians": it.newtonJacobiCount,
                             "newton_per_step": it.newtonStepsCount / steps}
        summary["timing_s"] = {"build": wall1 - wall0, "inputs": wall2 - wall1,
                               "solve": wall3 - wall2, "post": time.perf_counter() - wall3}
        for task in tasks:
            summary.update(task.summary())
        return RunResult(summary, series if keep_series else {})
    finally:
        model.release()


#: the Nadal limit of Y/Q (EN 14363, flange angle 70 degrees, friction 0.36)
NADAL_LIMIT = 0.8
#: the sliding window of the guiding force sum Sum Y (EN 14363) [m]
SUM_Y_WINDOW_M = 2.0
#: contact angles above this are flange contact [rad] (profiles.geometry.FLANGE_ANGLE)
FLANGE_ANGLE = float(np.radians(30.0))
#: the window of the instability criterion (EN 14363: rms of Sum Y over 100 m) [m]
HUNTING_WINDOW_M = 100.0
#: EN 14363: the instability signal is band-pass filtered at f0 +- 2 Hz [Hz]
HUNTING_HALF_BAND_HZ = 2.0
#: where the instability frequency f0 is sought [Hz]; assumption: hunting lies above
#: the car-body sway (below 1 Hz) and below 15 Hz (the linear model's hunting
#: frequencies of the NGT and MB1 cars: 2.7-6.5 Hz, results/lateral/stability_*.md)
HUNTING_BAND_HZ = (0.5, 15.0)


def prudhomme_limit_kn(axle_load_n: float) -> float:
    """Prud'homme's limit of the guiding force sum per axle, 10 + P/3 [kN], P in kN."""
    return 10.0 + axle_load_n / 1000.0 / 3.0


def sliding_mean(x: np.ndarray, n: int) -> np.ndarray:
    """Centred moving average of ``x`` (n, ...) over ``n`` samples (shorter at the ends)."""
    n = max(1, int(n))
    c = np.cumsum(np.concatenate([np.zeros((1,) + x.shape[1:]), x]), axis=0)
    lo = np.clip(np.arange(len(x)) - n // 2, 0, len(x))
    hi = np.clip(lo + n, 0, len(x))
    return (c[hi] - c[lo]) / (hi - lo).reshape((-1,) + (1,) * (x.ndim - 1))


def instability_frequency(sum_y: np.ndarray, fs: float) -> float:
    """The frequency of the largest peak of the spectrum of ``sum_y`` (n, axles) [Hz].

    Welch's estimate (8 s Hann segments, half overlapping, the axles' spectra summed)
    between ``HUNTING_BAND_HZ``; EN 14363 centres its band-pass filter on this
    frequency when the instability frequency is not known beforehand.
    """
    x = np.asarray(sum_y, dtype=float)
    x = x.reshape(len(x), -1) - x.reshape(len(x), -1).mean(0)
    n = max(16, min(len(x), int(8.0 * fs)))
    hop = max(1, n // 2)
    win = np.hanning(n)[:, None]
    p = np.zeros(n // 2 + 1)
    for k0 in range(0, len(x) - n + 1, hop):
        p += (np.abs(np.fft.rfft(x[k0:k0 + n] * win, axis=0)) ** 2).sum(1)
    f = np.fft.rfftfreq(n, 1.0 / fs)
    band = (f >= HUNTING_BAND_HZ[0]) & (f <= HUNTING_BAND_HZ[1])
    return float(f[band][np.argmax(p[band])])


def band_rms(x: np.ndarray, fs: float, f0: float, n_window: int) -> np.ndarray:
    """EN 14363's instability signal: ``x`` band-pass filtered at ``f0`` +- 2 Hz, then its
    rms over sliding ``n_window`` samples.

    The filter is a 4th order Butterworth band-pass applied forward and backward (zero
    phase), applied as its gain |H(f)|^2 = 1 / (1 + ((f^2 - fl fh) / (f (fh - fl)))^8)
    on the Fourier transform of the (mean-free, zero-padded) signal.

    Parameters
    ----------
    x : array
        The signal, (n, channels).
    fs : float
        Its sampling rate [Hz].
    f0 : float
        The band's centre frequency [Hz].
    n_window : int
        Samples of the sliding rms.
    """
    x = np.asarray(x, dtype=float)
    lo = max(f0 - HUNTING_HALF_BAND_HZ, 0.1)
    hi = min(f0 + HUNTING_HALF_BAND_HZ, 0.45 * fs)
    n = len(x)
    nfft = 1 << int(np.ceil(np.log2(2 * n)))          # zero padding: no wrap-around
    X = np.fft.rfft(x - x.mean(0), n=nfft, axis=0)
    f = np.fft.rfftfreq(nfft, 1.0 / fs)
    with np.errstate(divide="ignore"):
        u = (f ** 2 - lo * hi) / (f * (hi - lo))
    gain = np.where(f > 0, 1.0 / (1.0 + np.nan_to_num(u, posinf=1e30, neginf=-1e30) ** 8), 0.0)
    y = np.fft.irfft(X * gain.reshape((-1,) + (1,) * (x.ndim - 1)), n=nfft, axis=0)[:n]
    return np.sqrt(sliding_mean(y ** 2, n_window))


def hunting(series: dict, speed: float, axle_load_n: float, t0: float) -> dict:
    """A sustained lateral oscillation of the wheelsets (EN 14363's instability criterion).

    Each axle's guiding force sum Sum Y, band-pass filtered at the instability frequency
    f0 +- 2 Hz (f0: the peak of its spectrum, ``instability_frequency``), its rms over
    a sliding 100 m, against half of Prud'homme's limit; from ``t0`` [s] on.
    Returns ``{"detected", "first_t_s", "max_rms_sum_y_kN", "limit_kN", "f0_hz"}``.

    Parameters
    ----------
    series : dict
        The run's series: ``t`` [s] and ``Y_N`` (n, 2 per axle), the wheels' guiding forces [N].
    speed : float
        The running speed [m/s] (turns the 100 m into samples).
    axle_load_n : float
        The static axle load [N] of Prud'homme's limit.
    t0 : float
        The time from which the criterion applies [s].
    """
    t = series["t"]
    Y = series["Y_N"]
    sum_y = Y[:, 0::2] + Y[:, 1::2]
    fs = 1.0 / np.median(np.diff(t))
    after = t >= t0
    if after.sum() < 16:
        raise ValueError("hunting: the run is too short for the instability criterion")
    f0 = instability_frequency(sum_y[after], fs)
    n = int(round(HUNTING_WINDOW_M / speed * fs))
    rms = band_rms(sum_y, fs, f0, n)
    limit = 0.5 * prudhomme_limit_kn(axle_load_n) * 1e3
    bad = np.where(after & (rms.max(1) > limit))[0]
    return {"detected": bool(bad.size), "first_t_s": float(t[bad[0]]) if bad.size else None,
            "max_rms_sum_y_kN": float(rms[after].max() / 1e3),
            "limit_kN": limit / 1e3, "f0_hz": f0}


def summarize_3d(out: dict, series: dict, spec: RunSpec, mask: np.ndarray, fs: float) -> list:
    """The summary entries of the car in 3-D (added to ``out``); returns validity notes.

    The limits of EN 14363 that the car exceeds (Nadal, Prud'homme, a lifting wheel of real
    profiles) go to ``out["safety"]`` (``ok``, ``notes``): they judge the car, not the model.

    ``rms_acc_y_m_s2`` and ``rms_acc_y_dyn_m_s2`` (the floor accelerometers in the
    car-body frame, with g sin(roll); the second less the design's uncompensated lateral
    acceleration), ``wz_lateral``, ``n_mv`` (EN 12299 standard method with the lateral and
    vertical channels; the longitudinal one is zero: the car runs at constant speed),
    ``max_y_over_q`` (Nadal; of the 2 m sliding means of Y and Q), ``max_sum_y_kN`` per
    axle (2 m sliding mean),
    ``prudhomme_limit_kN``, ``max_wheelset_lateral_mm`` and ``hunting``.

    Parameters
    ----------
    out : dict
        The run's summary, completed in place.
    series : dict
        The run's series (those of the car in 3-D: ``Y_N``, ``Q_N``, ``acc_y_body_*``, ...).
    spec : RunSpec
        The run.
    mask : array of bool
        The evaluation window over ``series["t"]``.
    fs : float
        The output rate [Hz].
    """
    params = spec.params
    positions = [p for p in POSITIONS if f"acc_y_body_{p}" in series]
    out["rms_acc_y_m_s2"] = {p: float(np.sqrt(np.mean(series[f"acc_y_body_{p}"][mask] ** 2)))
                             for p in positions}
    out["rms_acc_y_dyn_m_s2"] = {p: float(np.sqrt(np.mean(series[f"acc_y_dyn_{p}"][mask] ** 2)))
                                 for p in positions}
    out["wz_lateral"] = {p: float(comfort.wz(series[f"acc_y_body_{p}"][mask], fs, "lateral"))
                         for p in positions}
    out["n_mv"] = {p: float(comfort.en12299_nmv(None, series[f"acc_y_body_{p}"][mask],
                                                series[f"acc_z_body_{p}"][mask], fs))
                   for p in positions}
    speed = params.run.speed
    n2 = int(round(SUM_Y_WINDOW_M / speed * fs))
    # EN 14363: Y/Q of the 2 m sliding means (a momentary unloading is no derailment)
    Y, Q = sliding_mean(series["Y_N"], n2)[mask], sliding_mean(series["Q_N"], n2)[mask]
    out["max_y_over_q"] = float(np.max(np.abs(Y) / np.maximum(Q, 1.0)))
    out["y_over_q_limit"] = NADAL_LIMIT
    sum_y = sliding_mean(series["Y_N"][:, 0::2] + series["Y_N"][:, 1::2], n2)[mask]
    out["max_sum_y_kN"] = {str(i + 1): float(np.abs(sum_y[:, i]).max() / 1e3)
                           for i in range(sum_y.shape[1])}
    v = params.vehicle
    axle_load = v.total_mass * G_ACC / 4
    out["prudhomme_limit_kN"] = prudhomme_limit_kn(axle_load)
    out["max_wheelset_lateral_mm"] = float(np.abs(series["wheelset_y_m"][mask]).max() * 1e3)
    out["hunting"] = hunting(series, speed, axle_load, fade_in_time(params))
    notes = []
    if out["hunting"]["detected"]:
        notes.append(f"the car hunts from t = {out['hunting']['first_t_s']:.2f} s (rms of a "
                     f"guiding force sum over {HUNTING_WINDOW_M:g} m above half of Prud'homme's "
                     "limit): its comfort values are not valid")
    # running safety (EN 14363): limits the car exceeds, not limits of the model
    safety = []
    if out["max_y_over_q"] > NADAL_LIMIT:
        safety.append(f"Y/Q reaches {out['max_y_over_q']:.2f} > {NADAL_LIMIT:g} (Nadal)")
    if max(out["max_sum_y_kN"].values()) > out["prudhomme_limit_kN"]:
        safety.append(f"a guiding force sum reaches {max(out['max_sum_y_kN'].values()):.1f} kN > "
                      f"{out['prudhomme_limit_kN']:.1f} kN (Prud'homme)")
    if "contact_angle_rad" in series:
        # real profiles: the running-safety quantities of the flange and the wear
        ang = series["contact_angle_rad"][mask]
        out["flange_contact_share"] = float(np.mean(np.any(ang > FLANGE_ANGLE, axis=1)))
        out["wheel_lift_share"] = float(np.mean(np.any(series["wheel_lifted"][mask] > 0.5, axis=1)))
        out["max_angle_of_attack_mrad"] = float(np.abs(series["angle_of_attack_rad"][mask]).max() * 1e3)
        tgam = series["t_gamma_N"][mask]
        out["t_gamma_N"] = {"mean": float(tgam.mean()), "max": float(tgam.max())}
        if out["wheel_lift_share"] > 0:
            safety.append(f"a wheel lifts ({100 * out['wheel_lift_share']:.2f} % of the "
                          "evaluation window)")
    out["safety"] = {"ok": not safety, "notes": safety}
    wr = params.wheelrail
    out["flange_clearance_mm"] = wr.flange_clearance * 1e3
    if wr.profile == "conical" and out["max_wheelset_lateral_mm"] > out["flange_clearance_mm"]:
        notes.append(f"a wheelset moves {out['max_wheelset_lateral_mm']:.1f} mm sideways, beyond "
                     f"the flange clearance {out['flange_clearance_mm']:g} mm: the conical "
                     "profile has no flange contact there")
    return notes


def _no_step(t_next: float) -> None:
    """The hook until the tasks' step functions are known (replaced before the solve)."""


def _chain(functions):
    """One pre-step hook that calls several step functions in order."""
    def step(t_next):
        for f in functions:
            f(t_next)
    return step


def ideal_track_response(veh, params: ModelParams, duration: float, y0: float = 2e-3,
                         step: float | None = None, speed=None) -> tuple[np.ndarray, np.ndarray]:
    """The free response of a car in 3-D on ideal straight track after a lateral disturbance.

    The car of the description ``veh`` (built as in a run, at ``params.run.speed``) starts
    with every wheelset displaced laterally by ``y0`` [m] from its centred position and at
    rest; the rails are ideal (no irregularity, no geometry).

    Parameters
    ----------
    veh : Vehicle
        A description of the car in 3-D (it may be a single wheelset).
    params : ModelParams
        The speed and the solver settings.
    duration : float
        Simulated time [s].
    y0 : float
        The initial lateral displacement of the wheelsets [m].
    step : float, optional
        The time step [s] (default ``params.solver.step``).
    speed : callable, optional
        ``speed(t)`` [m/s]: a speed that varies over the run (a run-down). Only the
        real-profile contact (``ngt_fullcar.vehicle.ProfileContact``) takes the speed
        in every step; a description without one is refused.

    Returns
    -------
    t : (n,) array [s]
    y : (n, n_wheelsets) array: the wheelsets' lateral displacements [m]
    """
    sol = params.solver
    h = step or sol.step
    n_steps = int(round(duration / h))
    model = build_vehicle(veh, params, passive_fda_mode(veh))
    try:
        mbs = model.mbs
        names = model.input_names()
        zeros = np.zeros((1, len(names)))
        hook = None
        if speed is not None:
            bank = model.contact_bank
            if bank is None:
                raise ValueError("a speed that varies needs the real-profile contact "
                                 "(wheelrail.profile s1002-60e1, or creep polach)")
            bank.set_speed(float(speed(0.0)))
            hook = _speed_hook(bank, speed)
        feeder = InputFeeder(names, lambda k0, k1: np.zeros((k1 - k0, len(names))) + zeros[0],
                             n_steps, h, True, hook=hook)
        # no step tasks: the inputs are zero (a real-profile contact's input buffer too)
        feeder.install(mbs)
        mbs.Assemble()
        q0 = np.array(mbs.systemData.GetODE2Coordinates(exu.ConfigurationType.Initial))
        wheelsets = [bd.name for bd in veh.bodies if bd.kind == "wheelset"]
        for w in wheelsets:
            q0[mbs.GetNodeODE2Index(model.nodes[w]) + 1] = y0
        mbs.systemData.SetODE2Coordinates(q0.tolist(), exu.ConfigurationType.Initial)
        ss = simulation_settings(h, n_steps * h, sol.spectral_radius, sol.newton_rel_tol,
                                 sol.modified_newton, output_period=h)
        ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
        try:
            mbs.SolveDynamic(ss)
        except Exception as exc_:  # noqa: BLE001 - Exudyn's SolverError
            raise SimulationError(f"the solver failed at t = {mbs.systemData.GetTime():.4f} s "
                                  f"simulated ({str(exc_).strip().splitlines()[0]})") from None
        ys = [model.builder.stored(f"{w}_coords") for w in wheelsets]
        return ys[0][:, 0], np.stack([y[:, 2] for y in ys], 1)
    finally:
        model.release()


def _speed_hook(bank, speed):
    """The pre-step hook of a run-down: the contact law's speed at the next step."""
    def hook(t_next):
        bank.set_speed(float(speed(t_next)))
    return hook


def growth_rate(t: np.ndarray, y: np.ndarray, skip: float = 0.3) -> float:
    """The exponential growth rate [1/s] of an oscillation from its peaks (log-linear fit).

    Peaks of |y| after the first ``skip`` share of the record (the other modes decay
    first); positive: growing (unstable), negative: decaying.

    Parameters
    ----------
    t : array
        The times [s].
    y : array
        The oscillation, over ``t``.
    skip : float
        The share of the record at its start that is left out [-].
    """
    a = np.abs(np.asarray(y, dtype=float))
    t = np.asarray(t, dtype=float)
    idx = np.where((a[1:-1] > a[:-2]) & (a[1:-1] >= a[2:]))[0] + 1
    idx = idx[t[idx] >= t[0] + skip * (t[-1] - t[0])]
    if len(idx) < 4 or np.any(a[idx] <= 0):
        return float("nan")
    return float(np.polyfit(t[idx], np.log(a[idx]), 1)[0])


def check_finite(series: dict) -> None:
    """Raise SimulationError naming the series and the first time of a non-finite value."""
    t = series["t"]
    for k, v in series.items():
        if v.dtype.kind == "f" and not np.all(np.isfinite(v)):
            bad = np.where(~np.isfinite(v))[0]
            t0 = t[bad[0] % len(t)] if len(bad) else float("nan")
            raise SimulationError(f"the run diverged: non-finite values in {k} from t = "
                                  f"{t0:.4f} s simulated")


def summarize(series: dict, spec: RunSpec, wall: float, fade: float,
              carbody: dict | None = None) -> dict:
    """The summary.json content of a run (SI; units in the key names).

    For a flexible car body the summary's ``carbody`` entry adds the floor points along
    the car with their rms and Wz (``floor_x_m``, ``rms_acc_z_along_m_s2``, ``wz_along``).

    Parameters
    ----------
    series : dict
        The run's series, ``t`` [s] first.
    spec : RunSpec
        The run.
    wall : float
        The run's wall-clock time [s].
    fade : float
        The irregularities' fade-in [s].
    carbody : dict, optional
        A flexible car body's description (``ngt_fullcar.carbody.CarbodyFE.describe``);
        None: the rigid car body.
    """
    params = spec.params
    fda = params.fda
    run_s = params.run
    t = series["t"]
    mask = evaluation_mask(t, run_s.duration, run_s.eval_fraction)
    fs = 1.0 / np.median(np.diff(t))
    out = {"schema": SUMMARY_SCHEMA, "case": spec.case, "fda": spec.fda_mode,
           "speed_kmh": run_s.speed * KMH, "duration_s": run_s.duration, "seed": run_s.seed,
           # the rate and the fade-in to 1e-9 (they are set values, seen through the
           # round-off of a time grid and of a sum)
           "step_s": params.solver.step, "output_rate_hz": round(float(fs), 9),
           "evaluation_window_s": [float(t[mask][0]), float(t[mask][-1])],
           "fade_in_s": round(float(fade), 9), "table_position": TABLE_POSITION}
    for key, sig in (("rms_acc_z_m_s2", "acc_z"), ("rms_acc_z_dyn_m_s2", "acc_z_dyn"),
                     ("rms_acc_z_qs_m_s2", "acc_z_qs"), ("rms_acc_z_body_m_s2", "acc_z_body")):
        out[key] = {p: float(np.sqrt(np.mean(series[f"{sig}_{p}"][mask] ** 2))) for p in POSITIONS}
    out["wz"], out["a_w_rms_m_s2"], out["n_mv_vertical"] = {}, {}, {}
    for p in POSITIONS:
        c = comfort.comfort_summary(series[f"acc_z_{p}"][mask], fs, "vertical")
        out["wz"][p] = float(c["wz"])
        out["a_w_rms_m_s2"][p] = float(c["a_w_rms_m_s2"])
        out["n_mv_vertical"][p] = float(c["n_mv_1axis"])
    cb = dict(carbody) if carbody is not None else {"model": "rigid", "free_modes_hz": [],
                                                      "mode_names": [], "damping_ratio": None}
    if "acc_z_along" in series:
        along = series["acc_z_along"][mask]
        cb["floor_x_m"] = [float(x) for x in series["floor_x_along"]]
        cb["rms_acc_z_along_m_s2"] = [float(np.sqrt(np.mean(a ** 2))) for a in along.T]
        cb["wz_along"] = [float(comfort.wz(a, fs, "vertical")) for a in along.T]
    out["carbody"] = cb
    wf = series["wheel_force"][mask]
    out["max_wheel_force_N"] = float(wf.max())
    out["min_wheel_force_N"] = float(wf.min())
    out["rms_dyn_wheel_force_N"] = float(np.sqrt(np.mean((wf - wf.mean(0)) ** 2)))
    full = series["wheel_force"]
    lost = np.where(full.min(1) <= 0)[0]
    out["contact_loss"] = bool(lost.size)
    out["contact_loss_first_t_s"] = float(t[lost[0]]) if lost.size else None
    share = float(np.mean(wf.min(1) <= 0))
    out["contact_loss_share"] = share
    notes = []
    if "Y_N" in series:
        notes += summarize_3d(out, series, spec, mask, fs)
    if share > MAX_CONTACT_LOSS_SHARE and "wheel_lifted" not in series:
        # (real profiles model a lifting wheel: their summary has wheel_lift_share)
        notes.append(f"a wheel is in tension {100 * share:.2f} % of the evaluation window "
                     f"(> {100 * MAX_CONTACT_LOSS_SHARE:g} %): the linear contact does not model "
                     "lifting wheels, the results are outside the model's validity")
    out["operating_range"] = {"valid": not notes, "notes": notes}
    out["max_sec_stroke_m"] = float(np.abs(series["sec_stroke"][mask]).max())
    if "fda_s_rel" in series:
        s_rel = series["fda_s_rel"][mask]
        out["fda_max_s_rel_m"] = float(np.abs(s_rel).max())
        out["fda_rms_s_rel_m"] = float(np.sqrt(np.mean(s_rel ** 2)))
        out["fda_max_plunger_force_N"] = float(np.abs(series["fda_plunger_force"][mask]).max())
        if fda is not None:
            out["fda_stroke_margin_m"] = float(fda.stroke / 2 - out["fda_max_s_rel_m"])
    if fda is not None:
        out["fda_variant"] = fda.variant
        out["fda_controller"] = fda.controller if fda.variant == "active" else None
    if fda is not None and "fda_alpha" in series:
        al, pw = series["fda_alpha"][mask], series["fda_actuator_power"][mask]
        span = fda.alpha_max - fda.alpha_min
        tol = 1e-6 * span
        out["fda_alpha"] = {"mean": float(al.mean()), "min": float(al.min()),
                            "max": float(al.max()), "std": float(al.std()),
                            "share_at_min": float(np.mean(al <= fda.alpha_min + tol)),
                            "share_at_max": float(np.mean(al >= fda.alpha_max - tol))}
        # per FDA: mean positive power the actuator delivers and the mean |power|
        out["fda_actuator_power_W"] = {"mean_abs_per_fda": float(np.mean(np.abs(pw))),
                                       "mean_positive_per_fda": float(np.mean(np.maximum(pw, 0))),
                                       "mean_net_per_fda": float(np.mean(pw)),
                                       "peak_abs": float(np.abs(pw).max())}
    out["fda_params"] = fda.to_dict() if fda else None
    for grp in ("yaw", "lateral"):
        if f"{grp}_fda_s_rel" in series:
            f_ = getattr(params, f"{grp}_fda")
            s_rel = series[f"{grp}_fda_s_rel"][mask]
            force = series[f"{grp}_fda_plunger_force"][mask]
            out[f"{grp}_fda"] = {"max_s_rel_m": float(np.abs(s_rel).max()),
                                 "rms_s_rel_m": float(np.sqrt(np.mean(s_rel ** 2))),
                                 "max_plunger_force_N": float(np.abs(force).max()),
                                 "stroke_margin_m": float(f_.stroke / 2 - np.abs(s_rel).max()),
                                 "params": f_.to_dict()}
    out["wall_time_s"] = wall
    out["wall_time_per_simulated_s"] = wall / run_s.duration
    out["software"] = software_versions()
    out["params"] = params.to_dict()
    # the spec without its parameters (they are "params" above): RunSpec.from_dict of
    # {**spec, "params": params} is the run, and its key is "key"
    out["spec"] = {k: v for k, v in spec.to_dict().items() if k != "params"}
    out["key"] = spec.key()
    out["provenance"] = {"pid": os.getpid(), "host": platform.node(),
                         "finished_unix_s": time.time()}
    return out
