"""Hunting stability of the car in 3-D: the critical speed against the equivalent conicity.

Two methods (docs/studies/stability.md):

* **linear**: the eigenvalues of the linear model over speed
  (``ngt_fullcar.stability.linear_stability``); the critical speed, the hunting
  frequency, the mode (by kinetic energy) and every unstable range;
* **time domain** (``time_domain=True``): Exudyn runs on ideal straight track after a
  lateral disturbance of the wheelsets, at constant speed; the growth rate of the
  wheelsets' lateral motion (a log-linear fit of its peaks) changes sign at the critical
  speed, found by Brent's method on the speed.
"""

from __future__ import annotations

from dataclasses import dataclass

from scipy.optimize import brentq

from ..constants import KMH
from ..errors import ParameterError
from ..paramtools import check_choice
from ..parameters import MAX_SPEED_KMH, VEHICLES, ModelParams
from ..simulate import growth_rate, ideal_track_response, software_versions
from ..stability import linear_stability
from ..vehicle import describe
from .base import Result

#: conicities of a curve (--conicity list) must lie in the validity of the conical model
CONICITY_RANGE = (0.0, 0.6)


@dataclass(frozen=True)
class StabilityConfig:
    """What ``compute`` does.

    Parameters
    ----------
    vehicle : {"ngt", "mb1"}
        The parameter set (``ngt_fullcar.parameters.VEHICLES``).
    conicities : tuple of float
        Equivalent conicities [-], each in (0, 0.6].
    overrides : dict, optional
        Tables of overrides (a ``--params`` file) on the preset; its speed is not used.
    v_min_kmh, v_max_kmh : float
        The speed range of the scan [km/h].
    n_speeds : int
        Scan points of the linear method.
    time_domain : bool
        Also the time-domain method.
    duration_s : float
        Simulated time of each time-domain run [s].
    command : str
    """

    vehicle: str = "ngt"
    conicities: tuple = (0.2,)
    overrides: dict | None = None
    v_min_kmh: float = 20.0
    v_max_kmh: float = MAX_SPEED_KMH
    n_speeds: int = 60
    time_domain: bool = False
    duration_s: float = 8.0
    command: str = "ngt-fullcar stability"

    def validate(self) -> None:
        check_choice("--vehicle", self.vehicle, VEHICLES)
        if not self.conicities:
            raise ParameterError("--conicity: give at least one conicity")
        for c in self.conicities:
            if not (CONICITY_RANGE[0] < c <= CONICITY_RANGE[1]):
                raise ParameterError(f"--conicity = {c:g} is not allowed: must be in (0, 0.6]")
        if not (0 < self.v_min_kmh < self.v_max_kmh <= MAX_SPEED_KMH):
            raise ParameterError(f"the speed range {self.v_min_kmh:g}-{self.v_max_kmh:g} km/h is "
                                 f"not allowed: must be 0 < from < to <= {MAX_SPEED_KMH:g} km/h")
        if not (5 <= self.n_speeds <= 1000):
            raise ParameterError(f"n_speeds = {self.n_speeds} is not allowed: must be in [5, 1000]")
        if not (2.0 <= self.duration_s <= 60.0):
            raise ParameterError(f"--duration-s = {self.duration_s:g} is not allowed: must be in "
                                 "[2, 60] s for the time-domain method")
        vehicle_params(self, self.conicities[0])      # bad overrides: one line, here


def vehicle_params(cfg: StabilityConfig, conicity: float) -> ModelParams:
    """The car in 3-D of the preset (with the overrides) at ``conicity``."""
    vp, lp = VEHICLES[cfg.vehicle]
    base = ModelParams(vehicle=vp, lateral=lp.replace(model="3d"))
    if cfg.overrides:
        base = ModelParams.from_dict(cfg.overrides, base)
    return base.replace(lateral=base.lateral.replace(model="3d"),
                        wheelrail=base.wheelrail.replace(conicity=conicity))


def at_speed(p: ModelParams, speed: float) -> ModelParams:
    """``p`` at ``speed`` [m/s] (a step short enough for its shortest wave)."""
    return p.replace(run=p.run.replace(speed=speed))


def time_domain_growth(p: ModelParams, speed: float, duration: float) -> float:
    """The growth rate [1/s] of the wheelsets' lateral motion on ideal track at ``speed``.

    Parameters
    ----------
    p : ModelParams
        The car in 3-D (``vehicle_params``).
    speed : float
        [m/s].
    duration : float
        Simulated time [s].
    """
    q = at_speed(p, speed)
    t, y = ideal_track_response(describe(q), q, duration)
    return growth_rate(t, y[:, 0])


def time_domain_critical_speed(p: ModelParams, v_guess: float | None, v_max: float,
                               duration: float, rtol: float = 2e-3) -> dict:
    """The speed where the time-domain growth rate changes sign [m/s].

    Brackets around ``v_guess`` (the linear critical speed; None: checks that the car is
    stable at ``v_max``), then Brent's method. Returns ``{"critical_speed_kmh",
    "growth_rates"}``; ``critical_speed_kmh`` is None when the car is stable up to
    ``v_max`` (``stable_to_kmh`` then says so).

    Parameters
    ----------
    p : ModelParams
        The car in 3-D (``vehicle_params``).
    v_guess : float or None
        The linear critical speed [m/s]; None: the car is linearly stable to ``v_max``.
    v_max : float
        The top of the speed range [m/s].
    duration : float
        Simulated time of each run [s].
    rtol : float
        Relative tolerance of the critical speed (Brent's method).
    """
    seen: dict = {}

    def g(v):
        if v not in seen:
            seen[v] = time_domain_growth(p, v, duration)
        return seen[v]
    if v_guess is None:
        return {"critical_speed_kmh": None, "stable_to_kmh": v_max * KMH if g(v_max) < 0 else None,
                "growth_rates": _rates(seen)}
    lo, hi = 0.93 * v_guess, min(1.07 * v_guess, v_max)
    for _ in range(6):
        if g(lo) < 0:
            break
        lo *= 0.9
    for _ in range(6):
        if g(hi) > 0 or hi >= v_max:
            break
        hi = min(hi * 1.1, v_max)
    if not (g(lo) < 0 < g(hi)):
        return {"critical_speed_kmh": None, "stable_to_kmh": None, "growth_rates": _rates(seen),
                "note": "no sign change of the growth rate in the bracket"}
    vc = brentq(g, lo, hi, rtol=rtol)
    return {"critical_speed_kmh": vc * KMH, "growth_rates": _rates(seen)}


def _rates(seen: dict) -> list:
    return [[v * KMH, s] for v, s in sorted(seen.items())]


def stability_parameters(p: ModelParams) -> dict:
    """The car's data by the names of the stability literature (SI, heights above the rail)."""
    v, lt, wr = p.vehicle, p.lateral, p.wheelrail
    zp = lt.z_primary_lateral if lt.z_primary_lateral is not None else v.wheel_radius
    out = {
        "m_c": v.m_carbody, "I_cx": v.i_carbody_roll,
        "I_cz": lt.i_carbody_yaw if lt.i_carbody_yaw is not None else v.i_carbody_pitch,
        "m_b": v.m_bogie, "I_bx": v.i_bogie_roll, "I_bz": lt.i_bogie_yaw,
        "m_w": v.m_wheelset, "I_wz": lt.i_wheelset_yaw,
        "a": v.bogie_semi_distance, "b": v.wheelbase_semi, "r0": v.wheel_radius,
        "b0": v.contact_semi_width, "d_p": v.primary_semi_width, "d_s": v.secondary_semi_width,
        "d_yd": lt.yaw_damper_semi_width, "z_c": lt.z_carbody, "z_b": lt.z_bogie, "z_p": zp,
        "z_s": lt.z_secondary_lateral, "z_s_top": lt.z_secondary_top,
        "z_s_bot": lt.z_secondary_bottom, "z_pz": lt.z_primary_top, "z_floor": lt.z_floor,
        "k_px": lt.k_px, "k_py": lt.k_py, "k_pz": v.k_primary, "c_px": lt.c_px, "c_py": lt.c_py,
        "c_pz": v.c_primary, "k_sx": lt.k_sx, "k_sy": lt.k_sy, "k_sz": v.k_secondary,
        "c_sx": lt.c_sx, "c_sy": lt.c_sy, "c_sz": v.c_secondary, "k_arb": lt.k_arb,
        "c_yd": lt.c_yd, "k_yd": lt.k_yd if lt.k_yd > 0 else None, "n_yd": lt.n_yd,
        "lam": wr.conicity, "E": wr.E, "nu": wr.nu, "R_ry": wr.rail_crown_radius,
        "spin": wr.spin, "yaw_damper": lt.yaw_damper, "lateral_damper": lt.lateral_damper}
    if not lt.has_conventional_yaw_damper:
        out.update(c_yd=0.0, k_yd=None)
    if lt.has_yaw_fda:
        out.update(yaw_fda_linearization(p.yaw_fda, lt, "yd",
                                         lt.c_yd if lt.has_conventional_yaw_damper else 0.0))
    if lt.has_lateral_fda:
        out.update(yaw_fda_linearization(p.lateral_fda, lt, "ld",
                                         lt.c_sy if lt.lateral_damper != "fda" else 0.0))
    return out


def yaw_fda_linearization(fda, lt, suffix: str, c_parallel: float) -> dict:
    """A yaw (``suffix`` yd) or lateral (ld) FDA as the linear model takes it, per side:
    the inertance b (kg) between frame and plunger, the equivalent damping c of the
    quadratic loss and its series stiffness k, and where the loss was linearized. With a
    conventional damper in parallel (``c_parallel``), c is the sum and ``c_fda_<suffix>``
    the FDA's share. M_f is b [[1, -1], [-1, 1]] plus the masses ``m_<suffix>`` on the
    plunger (m_pi + m_F alpha (1 + 2 beta)) and ``m_car_<suffix>`` on the frame
    (m_F (1 - alpha), negative: the fluid's lever).

    Parameters
    ----------
    fda : FDAParams
        The yaw or lateral FDA.
    lt : LateralParams
        The lateral data (where and how the loss is linearized).
    suffix : str
        "yd" (yaw) or "ld" (lateral): the suffix of the keys.
    c_parallel : float
        Damping of a conventional damper in parallel [N s/m] (0: none).
    """
    c_fda = lt.fda_linear_damping(fda)
    return {f"b_{suffix}": fda.inerter_constant, f"c_{suffix}": c_fda + c_parallel,
            f"c_fda_{suffix}": c_fda, f"k_{suffix}": fda.k_pi,
            f"m_{suffix}": fda.plunger_effective_mass - fda.inerter_constant,
            f"m_car_{suffix}": fda.m_F * (1.0 - fda.alpha),
            f"{suffix}_linearization": {"stroke_amplitude_m": lt.fda_linear_amplitude,
                                        "frequency_hz": lt.fda_linear_frequency,
                                        "law": "c = 8/(3 pi) C_q omega X"}}


def compute(cfg: StabilityConfig) -> Result:
    """The stability of ``cfg.vehicle`` at each of ``cfg.conicities``.

    Returns
    -------
    Result
        kind ``stability``: ``vehicle``, ``conicity`` (the first), ``linear`` and (with the
        time-domain method) ``time_domain`` of the first conicity, ``curve`` (one entry per
        conicity with both), ``creep`` (per wheel), ``parameters``, ``scan`` (speeds and the
        largest real part, per conicity, for the plot).
    """
    cfg.validate()
    curve, scans = [], []
    v_min, v_max = cfg.v_min_kmh / KMH, cfg.v_max_kmh / KMH
    for lam in cfg.conicities:
        p = vehicle_params(cfg, lam)
        veh = describe(at_speed(p, v_max))
        lin = linear_stability(veh, v_max, v_min, n=cfg.n_speeds)
        entry = {"conicity": lam, "linear": lin.to_dict()}
        if cfg.time_domain:
            entry["time_domain"] = time_domain_critical_speed(p, lin.critical_speed, v_max,
                                                              cfg.duration_s)
        curve.append(entry)
        scans.append({"conicity": lam, "speed_kmh": [float(s * KMH) for s in lin.speeds],
                      "max_real": [float(x) for x in lin.max_real],
                      "least_damped": {k: [[float(z.real), float(z.imag)] for z in v]
                                       for k, v in lin.least_damped.items()}})
    p0 = vehicle_params(cfg, cfg.conicities[0])
    creep = describe(at_speed(p0, v_max)).meta["creep"].to_dict()
    data = {"vehicle": cfg.vehicle, "vehicle_name": p0.vehicle.name,
            "conicity": cfg.conicities[0], "linear": curve[0]["linear"],
            "creep": [dict(creep, wheel=f"{i + 1}{s}") for i in range(4) for s in "lr"],
            "parameters": stability_parameters(p0), "curve": curve, "scan": scans}
    if cfg.time_domain:
        data["time_domain"] = curve[0]["time_domain"]
    meta = {"command": cfg.command, "v_min_kmh": cfg.v_min_kmh, "v_max_kmh": cfg.v_max_kmh,
            "n_speeds": cfg.n_speeds, "time_domain": cfg.time_domain,
            "duration_s": cfg.duration_s, "software": software_versions()}
    return Result("stability", data, meta)
