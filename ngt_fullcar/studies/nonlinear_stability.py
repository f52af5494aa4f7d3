"""Nonlinear hunting stability: the run-down method and the bifurcation diagram.

The car in 3-D with the real-profile contact (S1002 on 60E1, or a cone through the same
element) on ideal straight track starts at ``v_start`` with every wheelset displaced
sideways by ``y0`` (5 mm: in the tread, short of the flange) and then slows down at a
constant rate (a run whose flange impact does not converge is run again at half the
step). While it hunts, its wheelsets
run a limit cycle; its amplitude (the largest lateral displacement of any wheelset over
the last half second) against the speed is the bifurcation diagram's stable branch. The
nonlinear critical speed is the lowest speed at which the car still sustains the motion:
its amplitude above ``threshold`` and not decaying faster than ``max_decay`` (the
envelope's logarithmic rate, smoothed over a second). Along a stable limit cycle the
amplitude follows the speed slowly; where the branch ends it collapses. For a linear
system the rate is the real part of the least damped eigenvalue, so the run-down then
finds the linear critical speed (less the speed lost while the rate falls to
``max_decay``).

Beside it, with the same data:

* the linear critical speed of Exudyn's own linearization of the same model (the
  eigenvalues of ``ComputeLinearizedSystem`` over a speed scan, the crossing refined by
  Brent's method), the centred position's slopes of the tables;
* the linear model's, with the equivalent cone at ``linear_amplitude`` (EN 15302).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from scipy.optimize import brentq

from ..constants import KMH
from ..errors import ParameterError, SimulationError
from ..model.fullcar import build_vehicle, passive_fda_mode
from ..parameters import MAX_SPEED_KMH, VEHICLES, ModelParams
from ..paramtools import check_choice
from ..profiles.dynamic import cone_tables
from ..simulate import ideal_track_response, software_versions
from ..stability import linear_stability
from ..vehicle import ProfileContact, describe
from .base import Result

#: oscillations above this frequency are not hunting (track and contact modes) [Hz]
MAX_HUNTING_HZ = 20.0


@dataclass(frozen=True)
class NonlinearConfig:
    """The car, its wheel-rail pair and the run-down."""

    vehicle: str = "ngt"
    profile: str = "s1002-60e1"
    creep: str = "polach"
    friction: float = 0.4
    conicity: float = 0.2          # the cone's, for profile "conical"
    v_start_kmh: float = 600.0
    v_end_kmh: float = 100.0
    decel_kmh_s: float = 2.5
    y0: float = 0.005
    threshold: float = 0.5e-3
    max_decay: float = 0.2         # [1/s]
    window_s: float = 0.5
    #: [s]; 0.5 ms resolves the flange impacts of a hunting wheelset on real profiles (the
    #: contact angle rises from 20 to 70 degrees within half a millimetre)
    step: float = 5e-4
    overrides: dict | None = field(default=None)
    command: str = "ngt-fullcar stability --nonlinear"

    def validate(self) -> None:
        check_choice("--vehicle", self.vehicle, VEHICLES)
        check_choice("--profile", self.profile, ("conical", "s1002-60e1"))
        check_choice("--creep", self.creep, ("linear", "polach"))
        if not 0 < self.friction <= 1:
            raise ParameterError(f"--friction = {self.friction:g} is not allowed: must be in (0, 1]")
        if not 0 < self.v_end_kmh < self.v_start_kmh <= MAX_SPEED_KMH:
            raise ParameterError(f"the run-down {self.v_start_kmh:g} -> {self.v_end_kmh:g} km/h is "
                                 f"not allowed: must go down within (0, {MAX_SPEED_KMH:g}] km/h")
        if not 0.5 <= self.decel_kmh_s <= 100:
            raise ParameterError(f"decel_kmh_s = {self.decel_kmh_s:g} is not allowed: must be in "
                                 "[0.5, 100] (km/h)/s")
        if not 0 < self.y0 <= 0.012:
            raise ParameterError(f"y0 = {self.y0:g} m is not allowed: must be in (0, 0.012] m")

    def params(self, speed_kmh: float | None = None) -> ModelParams:
        veh, lat = VEHICLES[self.vehicle]
        d = {"lateral": {"model": "3d"}, "track": {"layout": "straight", "irregularities": False},
             "wheelrail": {"profile": self.profile, "creep": self.creep,
                           "friction": self.friction, "conicity": self.conicity},
             "run": {"speed": (speed_kmh or self.v_start_kmh) / KMH}}
        base = ModelParams().replace(vehicle=veh, lateral=lat)
        p = ModelParams.from_dict(d, base)
        if self.overrides:
            p = ModelParams.from_dict(self.overrides, p)
        return p


def _sliding_max(x: np.ndarray, n: int) -> np.ndarray:
    """The largest value of the last n samples (trailing window)."""
    pad = np.concatenate([np.full(n - 1, x[0]), x])
    return sliding_window_view(pad, n).max(axis=1)


def run_down(cfg: NonlinearConfig) -> dict:
    """The run-down (module docstring): ``critical_speed_kmh`` (None: no limit cycle at or
    below v_start; v_end when it still hunts there), ``limit_cycle`` [[speed km/h,
    amplitude mm]], the time series' length."""
    p = cfg.params()
    veh = _profile_description(p)
    v0, v1, a = cfg.v_start_kmh / KMH, cfg.v_end_kmh / KMH, cfg.decel_kmh_s / KMH
    duration = (v0 - v1) / a + 2.0

    def speed(t):
        return max(v0 - a * t, v1)
    try:
        t, y = ideal_track_response(veh, p, duration, y0=cfg.y0, speed=speed, step=cfg.step)
    except SimulationError:
        # a flange impact that did not converge: once more at half the step
        t, y = ideal_track_response(veh, p, duration, y0=cfg.y0, speed=speed, step=cfg.step / 2)
    dt = float(np.median(np.diff(t)))
    amp = _sliding_max(np.abs(y).max(axis=1), max(1, int(round(cfg.window_s / dt))))
    v = np.array([speed(tk) for tk in t])
    settled = t > 1.5 * cfg.window_s + 0.5
    # the envelope's logarithmic rate, smoothed over 1 s
    n1 = max(1, int(round(1.0 / dt)))
    lnA = np.log(np.maximum(amp, 1e-12))
    rate = np.full_like(lnA, np.nan)
    rate[n1:] = (lnA[n1:] - lnA[:-n1]) / (n1 * dt)
    sustained = settled & (amp > cfg.threshold) & (rate > -cfg.max_decay)
    if not sustained.any():
        crit = None
    else:
        last = int(np.where(sustained)[0][-1])
        crit = float(v[last] * KMH)
    above = sustained
    # the diagram: the amplitude at every 5 km/h of the run-down (after the transient)
    marks = np.arange(math.floor(cfg.v_end_kmh / 5) * 5, cfg.v_start_kmh + 1e-9, 5.0)
    cycle = []
    for vk in marks:
        k = np.where(settled & (np.abs(v * KMH - vk) < 2.5))[0]
        if k.size:
            cycle.append([float(vk), float(amp[k].mean() * 1e3)])
    return {"critical_speed_kmh": crit, "limit_cycle": cycle,
            "method": (f"run-down: {cfg.v_start_kmh:g} -> {cfg.v_end_kmh:g} km/h at "
                       f"{cfg.decel_kmh_s:g} (km/h)/s from a {cfg.y0 * 1e3:g} mm lateral "
                       f"disturbance of every wheelset, ideal straight track; the amplitude the "
                       f"largest wheelset displacement over {cfg.window_s:g} s; critical the "
                       f"lowest speed where it is above {cfg.threshold * 1e3:g} mm and decays "
                       f"slower than {cfg.max_decay:g} 1/s"),
            "hunting_at_end": bool(above[-1]) if above.size else False}


def _profile_description(p: ModelParams):
    """The description with the profile element (for the cone with linear creep too: the
    run-down needs the element's speed in every step)."""
    veh = describe(p)
    if any(type(e).__name__ == "ProfileContact" for e in veh.elements):
        return veh
    # conical wheels with Kalker's linear creep: the cone's tables through the element
    wr = p.wheelrail
    els = []
    tab = None
    for e in veh.elements:
        if type(e).__name__ == "WheelsetContact":
            if tab is None:
                tab = cone_tables(e.lam, e.r0, e.b0, wr.rail_crown_radius, wr.E, wr.nu, e.load)
            els.append(ProfileContact(e.name, e.wheelset, e.track, e.inputs, e.lateral, tab, e.r0,
                                      e.b0, e.k, e.c, e.load, wr.friction, wr.E / (2 * (1 + wr.nu)),
                                      wr.nu, "linear", e.spin, e.lam, e.f11, e.f22, e.f23, e.f33))
        else:
            els.append(e)
    return dataclasses.replace(veh, elements=tuple(els))


def exudyn_linear(p: ModelParams, v_lo: float, v_hi: float, n: int = 12, tol: float = 1e-3):
    """The linear critical speed of Exudyn's linearization of the profile model [m/s] (None:
    stable over the range), from the largest real part of its eigenvalues below
    ``MAX_HUNTING_HZ`` over ``n`` speeds from v_lo to v_hi, refined by Brent's method.

    Parameters
    ----------
    p : ModelParams
        The car in 3-D with its wheel-rail model.
    v_lo, v_hi : float
        The speed range [m/s].
    n : int
        Scan points.
    tol : float
        Relative tolerance of the critical speed (Brent's method).
    """
    veh = _profile_description(p)
    model = build_vehicle(veh, p, passive_fda_mode(veh))
    try:
        bank = model.contact_bank

        def max_real(v):
            bank.set_speed(float(v))
            lam = model.damped_eigenvalues(max_hz=MAX_HUNTING_HZ)
            return float(lam.real.max())
        speeds = np.linspace(v_lo, v_hi, n)
        mr = [max_real(v) for v in speeds]
        for k in range(n - 1):
            if mr[k] < 0 <= mr[k + 1]:
                return brentq(max_real, speeds[k], speeds[k + 1], rtol=tol, xtol=1e-3)
        return None if mr[0] < 0 else float(v_lo)
    finally:
        model.release()


def compute(cfg: NonlinearConfig) -> Result:
    """The run-down and both linear critical speeds (module docstring)."""
    cfg.validate()
    p = cfg.params()
    nl = run_down(cfg)
    v_lo, v_hi = 20.0 / KMH, cfg.v_start_kmh / KMH
    ex = exudyn_linear(p, v_lo, v_hi)
    lin_model = linear_stability(describe(p), v_hi, v_lo, n=40)
    veh = describe(p)
    data = {"vehicle": cfg.vehicle, "profile": cfg.profile, "creep": cfg.creep,
            "friction": cfg.friction,
            "equivalent_conicity": veh.meta.get("equivalent_conicity", cfg.conicity),
            "nonlinear": nl,
            "linear_exudyn": {"critical_speed_kmh": None if ex is None else ex * KMH,
                              "method": "Exudyn's linearization of the same model at the centred "
                                        "position, eigenvalues below 20 Hz over speed"},
            "linear_equivalent_cone": {**lin_model.to_dict(),
                                       "method": "the linear model with the equivalent cone "
                                                 "(EN 15302, at linear_amplitude)"}}
    meta = {"command": cfg.command, "software": software_versions(),
            "v_start_kmh": cfg.v_start_kmh, "v_end_kmh": cfg.v_end_kmh}
    return Result("nonlinear_stability", data, meta)
