"""Fluid Dynamic Absorber (FDA): geometry, derived quantities, equations (plain numpy).

Equations from docs/study.md sections 1 and 2 (the study's Eq. 2.9-2.30):

* geometry: A = pi R^2, a = A / alpha, l = S / (1 + 2 beta), L = beta l,
  m_F = rho a l, sum_zeta = 0.44 + (1 - 1/alpha)^2;
* fluid kinetic energy T_f = 1/2 z'^T M_f z' over z = [z_c, z_pi] with
  M_f = m_F [[(1-alpha)^2, alpha - alpha^2], [alpha - alpha^2, alpha^2 + 2 alpha beta]];
* pressure-loss force F_d = C_q v |v| on v = z_pi' - z_c', C_q = 1/2 rho alpha^2 sum_zeta A;
* generalized forces: on the car-body point Q_c = -(M_f z'')_c + F_d, on the plunger
  Q_pi = -(M_f z'')_pi - F_d - k_pi (z_pi - z_b), on the bogie point Q_b = k_pi (z_pi - z_b).

Gravity on the fluid and the plunger is neglected, as in the study: M_f is an
apparent (lever) mass of a fluid that weighs well under 1 kg, and the plunger spring
carries no static preload.

Variants (the study's section 6.3; docs/model/fda_variants.md derives them):

* ``orifice``: a sharp-edged orifice of diameter d_o, thickness t_o and discharge
  coefficient C_d in the narrow channel adds the loss K_o = (a / (C_d a_o) - 1)^2
  (Borda-Carnot expansion of the vena contracta, referred to the channel velocity) to
  sum_zeta in C_q, and lengthens the channel's inertia by t_o (a / a_o - 1);
* ``active``: a wedge sets the channel area, alpha(t) in [alpha_min, alpha_max],
  through a first-order actuator with a rate limit. With T = 1/2 z'^T M_f(alpha) z'
  Lagrange gives M_f z'' + (dM_f/dt) z' = Q, dM_f/dt = alpha' dM_f/dalpha, and the
  power balance d(T + V)/dt = P_ext - F_d v_rel + P_act with the actuator power
  P_act = -1/2 alpha' z'^T (dM_f/dalpha) z'.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.integrate import solve_ivp

from . import reference
from .errors import ParameterError
from .paramtools import Params, check_choice, check_nonnegative, check_positive

SIGN_MODES = ("exact", "atan")
#: the FDA variants: the study's device, with an orifice, with a controlled cross-section
VARIANTS = ("passive", "orifice", "active")
#: the largest area ratio accepted [-]; [A] 1e5: a 1 mm channel under a 0.3 m plunger,
#: far beyond any design (Table 5.1 up to 200, the yaw FDA about 2000); above it the
#: fluid's inertance (alpha^2 m_F) overflows long before it means anything
ALPHA_MAX = 1e5

#: controllers of the active variant (docs/model/fda_variants.md): alpha fixed, on-off
#: skyhook, stroke-adaptive, alpha commanded from outside (the FMU's alpha_cmd_in), or
#: scheduled on the excitation's wavelength content (docs/model/scheduled_fda.md)
CONTROLLERS = ("passive", "skyhook", "adaptive", "external", "scheduled")
#: bounds of the scheduled controller's parameters: (low, high, what the bound is)
SCHEDULE_BOUNDS = {
    # [A] 0.2 s is a few periods of the slowest short-wave content (5 Hz); 60 s is a
    # whole scenario: the estimate would then no longer follow the track
    "sched_window": (0.2, 60.0, "s"),
    # [A] the split between car-body (0.7-2 Hz) and bogie/short-wave content lies in
    # 0.3-10 Hz for every band and speed of the study
    "sched_split_hz": (0.3, 10.0, "Hz"),
    "sched_threshold": (0.0, 1.0, "(a share of the stroke-rate energy)"),
    "sched_hysteresis": (0.0, 0.5, "(a share of the stroke-rate energy)"),
}


@dataclass(frozen=True)
class FDAParams(Params):
    """Geometry and material of one FDA (SI units).

    Validation: alpha > 1; R, stroke, beta, rho, k_pi > 0; m_pi >= 0; atf > 0.
    """

    #: area ratio A / a [-], > 1
    alpha: float = 50.0
    #: radius of the wide section [m]
    R: float = 0.071
    #: stroke length S = 2 L + l [m]
    stroke: float = 0.37
    #: length ratio L / l [-]
    beta: float = 0.72
    #: fluid density [kg/m^3]; 880 (damper oil, docs/study.md)
    rho: float = 880.0
    #: plunger mass [kg]; 0.2 in the study
    m_pi: float = 0.2
    #: plunger spring (plunger to bogie frame) [N/m]
    k_pi: float = 40e3
    #: "exact" sign(v) in v|v|, or "atan": v^2 (2/pi) atan(atf v) as in Appendix D
    sign_mode: str = "exact"
    #: smoothing factor of the "atan" mode [s/m]; Appendix D uses >= 100
    atf: float = 1000.0
    #: "passive" (the study's FDA), "orifice" or "active" (section 6.3, Fig. 6.1)
    variant: str = "passive"
    #: orifice diameter d_o [m] (variant "orifice"): 0 < d_o <= channel diameter
    orifice_d: float = 0.0
    #: orifice plate thickness t_o [m]; [A] 2 mm, a thin plate (t_o / d_o < 0.5)
    orifice_t: float = 0.002
    #: discharge coefficient of the orifice [-]; 0.61, the sharp-edged plate value
    #: (Idelchik, Handbook of hydraulic resistance, diagram 4-10; ISO 5167-2)
    c_d: float = 0.61
    #: lower and upper limit of alpha for the "active" variant [-]; [A] 10 and 200,
    #: the range of the study's design iteration (section 4.3.2)
    alpha_min: float = 10.0
    alpha_max: float = 200.0
    #: actuator bandwidth [Hz] (first-order lag); the issue's 10 Hz
    actuator_hz: float = 10.0
    #: actuator rate limit [1/s] on d(alpha)/dt; [A] 1000/s: the full 10-200 range in 0.19 s
    alpha_rate: float = 1000.0
    #: controller of the active variant (see CONTROLLERS)
    controller: str = "passive"
    #: time constant of the adaptive law's running mean square of the stroke [s]; [A] 1 s,
    #: several periods of the 0.8-2 Hz car-body modes
    adaptive_tau: float = 1.0
    #: stroke amplitude at which the adaptive law commands alpha itself [m]; [A] 2 mm
    adaptive_x0: float = 0.002
    #: gain g of the adaptive law alpha_cmd = alpha (1 + g (X / x0 - 1)) [-]; [A] 1:
    #: alpha in proportion to the stroke amplitude
    adaptive_gain: float = 1.0
    #: scheduled controller (docs/model/scheduled_fda.md): the running window of its
    #: energy estimate [s]; [A] 3 s, a few periods of the car-body modes (0.7-2 Hz)
    sched_window: float = 3.0
    #: where the estimate splits low (car-body) from high (short-wave) content [Hz];
    #: [A] 2 Hz, the issue's "below about 2 Hz" (car-body bounce and pitch)
    sched_split_hz: float = 2.0
    #: low-frequency share of the stroke-rate energy above which alpha goes high [-]; [A] 0.5
    sched_threshold: float = 0.5
    #: width of the switching band around the threshold [-]; [A] 0.1: the share must
    #: cross threshold +- 0.05 to switch
    sched_hysteresis: float = 0.1
    #: alpha of the short-wave regime and of the long-wave regime [-]; [A] the robust
    #: optimization's two ends at one geometry: pareto1 (11.8) and pareto0 (199)
    alpha_low: float = 11.8
    alpha_high: float = 199.0

    def validate(self) -> None:
        a = self.alpha
        if not (isinstance(a, (int, float)) and math.isfinite(a) and 1 < a <= ALPHA_MAX):
            raise ParameterError(f"alpha = {a!r} is not allowed: must be a number in (1, "
                                 f"{ALPHA_MAX:g}] (area ratio A/a of wide to narrow section)")
        for name in ("R", "stroke", "beta", "rho", "k_pi", "atf", "actuator_hz", "alpha_rate",
                     "adaptive_tau", "adaptive_x0"):
            check_positive(name, getattr(self, name))
        check_nonnegative("m_pi", self.m_pi)
        check_choice("sign_mode", self.sign_mode, SIGN_MODES)
        check_choice("variant", self.variant, VARIANTS)
        check_choice("controller", self.controller, CONTROLLERS)
        if not (math.isfinite(self.adaptive_gain) and abs(self.adaptive_gain) <= 4):
            raise ParameterError(f"adaptive_gain = {self.adaptive_gain!r} is not allowed: "
                                 "must be in [-4, 4]")
        if not (math.isfinite(self.alpha_min) and 1 < self.alpha_min <= self.alpha_max
                <= ALPHA_MAX):
            raise ParameterError(f"alpha_min = {self.alpha_min!r}, alpha_max = {self.alpha_max!r} "
                                 f"are not allowed: must be 1 < alpha_min <= alpha_max <= "
                                 f"{ALPHA_MAX:g}")
        if self.variant == "active" and not (self.alpha_min <= a <= self.alpha_max):
            raise ParameterError(f"alpha = {a!r} is not allowed for the active variant: must be in "
                                 f"[alpha_min, alpha_max] = [{self.alpha_min}, {self.alpha_max}]")
        if self.controller != "passive" and self.variant != "active":
            raise ParameterError(f"controller = {self.controller!r} is not allowed for variant "
                                 f"{self.variant!r}: controllers need variant = 'active'")
        if not (math.isfinite(self.c_d) and 0 < self.c_d <= 1):
            raise ParameterError(f"c_d = {self.c_d!r} is not allowed: must be in (0, 1]")
        check_nonnegative("orifice_t", self.orifice_t)
        if self.controller == "scheduled":
            self._validate_schedule()
        if self.variant == "orifice":
            d = self.channel_diameter
            if not (math.isfinite(self.orifice_d) and 0 < self.orifice_d <= d * (1 + 1e-12)):
                raise ParameterError(f"orifice_d = {self.orifice_d!r} is not allowed: must be in "
                                     f"(0, {d:.6g}] m (the channel diameter, 2 sqrt(a/pi))")
            if self.orifice_t >= self.l:
                raise ParameterError(f"orifice_t = {self.orifice_t!r} is not allowed: must be < "
                                     f"the channel length l = {self.l:.6g} m")

    def _validate_schedule(self) -> None:
        for name, (lo, hi, unit) in SCHEDULE_BOUNDS.items():
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and lo <= v <= hi):
                raise ParameterError(f"{name} = {v!r} is not allowed: must be in [{lo:g}, {hi:g}] "
                                     f"{unit}")
        lo, hi = (self.sched_threshold - self.sched_hysteresis / 2,
                  self.sched_threshold + self.sched_hysteresis / 2)
        if not (0.0 < lo and hi < 1.0):
            raise ParameterError(f"sched_threshold = {self.sched_threshold!r} with sched_hysteresis "
                                 f"= {self.sched_hysteresis!r} is not allowed: threshold -+ "
                                 "hysteresis/2 must lie inside (0, 1), or alpha never switches")
        if not (math.isfinite(self.alpha_low) and math.isfinite(self.alpha_high)
                and self.alpha_min <= self.alpha_low <= self.alpha_high <= self.alpha_max):
            raise ParameterError(f"alpha_low = {self.alpha_low!r}, alpha_high = {self.alpha_high!r} "
                                 "are not allowed: must be alpha_min <= alpha_low <= alpha_high <= "
                                 f"alpha_max = [{self.alpha_min:g}, {self.alpha_max:g}]")

    # geometry --------------------------------------------------------------
    @property
    def A(self) -> float:
        """Area of the wide section [m^2]."""
        return math.pi * self.R ** 2

    @property
    def a(self) -> float:
        """Area of the narrow section [m^2]."""
        return self.A / self.alpha

    @property
    def l(self) -> float:  # noqa: E743 - the study's symbol
        """Length of the narrow section [m]."""
        return self.stroke / (1 + 2 * self.beta)

    @property
    def L(self) -> float:
        """Length of each wide section [m]."""
        return self.beta * self.l

    @property
    def channel_diameter(self) -> float:
        """Diameter of the narrow channel 2 sqrt(a / pi) [m]."""
        return 2.0 * math.sqrt(self.a / math.pi)

    @property
    def orifice_area(self) -> float:
        """Orifice area a_o = pi d_o^2 / 4 [m^2]; the channel area a without an orifice."""
        return math.pi * self.orifice_d ** 2 / 4 if self.variant == "orifice" else self.a

    @property
    def orifice_loss(self) -> float:
        """K_o = (a / (C_d a_o) - 1)^2 [-], referred to the channel velocity; 0 without orifice."""
        if self.variant != "orifice":
            return 0.0
        return (self.a / (self.c_d * self.orifice_area) - 1.0) ** 2

    @property
    def l_inertia(self) -> float:
        """Inertia length of the channel l + t_o (a / a_o - 1) [m] (l without orifice)."""
        if self.variant != "orifice":
            return self.l
        return self.l + self.orifice_t * (self.a / self.orifice_area - 1.0)

    @property
    def m_F(self) -> float:
        """Fluid mass of the narrow section rho a l (with an orifice: rho a l_inertia) [kg]."""
        return self.rho * self.a * self.l_inertia

    @property
    def sum_zeta(self) -> float:
        """Loss factor, contraction plus expansion [-] (without the orifice's K_o)."""
        return 0.44 + (1 - 1 / self.alpha) ** 2

    @property
    def C_q(self) -> float:
        """Quadratic damping constant 1/2 rho alpha^2 (sum_zeta + K_o) A [N s^2/m^2]."""
        return 0.5 * self.rho * self.alpha ** 2 * (self.sum_zeta + self.orifice_loss) * self.A

    # the active variant: quantities as functions of alpha (numpy, vectorized) ---------
    @property
    def rho_A_l(self) -> float:
        """rho A l [kg]: with the wedge, m_F(alpha) = rho A l / alpha."""
        return self.rho * self.A * self.l

    def C_q_of(self, alpha):
        """C_q at area ratio ``alpha`` (fixed A, l; no orifice) [N s^2/m^2]."""
        alpha = np.asarray(alpha, dtype=float)
        return 0.5 * self.rho * alpha ** 2 * (0.44 + (1 - 1 / alpha) ** 2) * self.A

    def M_f_of(self, alpha) -> np.ndarray:
        """M_f(alpha) over (z_c, z_pi) [kg], shape (2, 2) (or (..., 2, 2))."""
        al = np.asarray(alpha, dtype=float)
        r = self.rho_A_l
        return np.stack([np.stack([r * (1 - al) ** 2 / al, r * (1 - al)], -1),
                         np.stack([r * (1 - al), r * (al + 2 * self.beta)], -1)], -2)

    def dM_f_dalpha(self, alpha) -> np.ndarray:
        """dM_f/dalpha over (z_c, z_pi) [kg]: rho A l [[1 - 1/alpha^2, -1], [-1, 1]]."""
        al = np.asarray(alpha, dtype=float)
        r = self.rho_A_l
        one = np.ones_like(al)
        return np.stack([np.stack([r * (1 - 1 / al ** 2), -r * one], -1),
                         np.stack([-r * one, r * one], -1)], -2)

    @property
    def M_f(self) -> np.ndarray:
        """Fluid mass matrix over (z_c, z_pi), in kg (without the plunger)."""
        al, mf = self.alpha, self.m_F
        return mf * np.array([[(1 - al) ** 2, al - al ** 2],
                              [al - al ** 2, al ** 2 + 2 * al * self.beta]])

    @property
    def M_total(self) -> np.ndarray:
        """M_f plus the plunger mass on the z_pi diagonal [kg]."""
        m = self.M_f.copy()
        m[1, 1] += self.m_pi
        return m

    @property
    def plunger_effective_mass(self) -> float:
        """m_pi + m_F (alpha^2 + 2 alpha beta) [kg]: the plunger's total inertia."""
        return float(self.M_total[1, 1])

    @property
    def inerter_constant(self) -> float:
        """b = m_F alpha (alpha - 1) [kg] of the equivalent inerter between plunger and frame."""
        return self.m_F * self.alpha * (self.alpha - 1)

    @property
    def car_added_mass(self) -> float:
        """Effective mass the FDA adds to the car body when the plunger is free [kg].

        m_F (1-alpha)^2 (m_pi + 2 m_F alpha beta) / (m_pi + m_F (alpha^2 + 2 alpha beta)).
        """
        m = self.M_total
        return float(m[0, 0] - m[0, 1] ** 2 / m[1, 1])

    @property
    def tuning_frequency(self) -> float:
        """sqrt(k_pi / plunger effective mass) / (2 pi) [Hz], the absorber's own frequency."""
        return math.sqrt(self.k_pi / self.plunger_effective_mass) / (2 * math.pi)

    def derived(self) -> dict:
        """All derived quantities in a flat dict (SI units), for reports."""
        return {"A_m2": self.A, "a_m2": self.a, "l_m": self.l, "L_m": self.L,
                "m_F_kg": self.m_F, "sum_zeta": self.sum_zeta, "C_q_Ns2_m2": self.C_q,
                "plunger_effective_mass_kg": self.plunger_effective_mass,
                "inerter_constant_kg": self.inerter_constant,
                "car_added_mass_kg": self.car_added_mass,
                "orifice_loss": self.orifice_loss, "l_inertia_m": self.l_inertia,
                "tuning_frequency_Hz": self.tuning_frequency}

    # forces ------------------------------------------------------------------
    def sign_factor(self, v):
        """sign(v), or its atan smoothing (2/pi) atan(atf v)."""
        if self.sign_mode == "exact":
            return np.sign(v)
        return (2 / np.pi) * np.arctan(self.atf * v)

    def damping_force(self, v_rel):
        """F_d = C_q v^2 sign(v) [N] for v_rel = z_pi' - z_c' [m/s]."""
        v_rel = np.asarray(v_rel, dtype=float)
        return self.C_q * v_rel * v_rel * self.sign_factor(v_rel)

    def equivalent_damping(self, omega, amplitude):
        """Equivalent viscous damping c = 8/(3 pi) C_q omega X [N s/m] (Eq. 2.43)."""
        return 8.0 / (3.0 * np.pi) * self.C_q * np.asarray(omega) * np.asarray(amplitude)


def _table_5_1(case: str) -> FDAParams:
    row = reference.TABLE_5_1[case]
    return FDAParams(alpha=row["alpha"], R=row["R"], stroke=row["stroke"], beta=row["beta"],
                     k_pi=row["k_pi"], rho=reference.RHO, m_pi=reference.M_PI)


def _quarter(alpha: float, k_pi: float) -> FDAParams:
    g = reference.QUARTER_FDA_GEOMETRY
    return FDAParams(alpha=alpha, R=g["R"], stroke=g["stroke"], beta=g["beta"], k_pi=k_pi,
                     rho=reference.RHO, m_pi=reference.M_PI)


def _road() -> FDAParams:
    # Table 3.1 gives l and L: S = 2 L + l = 0.399 m, beta = L / l = 0.876 (the table
    # rounds it to 0.88)
    r = reference.ROAD_FDA
    return FDAParams(alpha=r["alpha"], R=r["R"], stroke=2 * r["L"] + r["l"], beta=r["L"] / r["l"],
                     k_pi=r["k_pi"], rho=reference.RHO, m_pi=reference.M_PI)


#: named FDA designs: Table 5.1 (full car) and the quarter cars' (Tables 4.6, 4.11, 3.1)
PRESETS: dict[str, FDAParams] = {
    **{c: _table_5_1(c) for c in reference.TABLE_5_1},
    "mb1-alpha50": _quarter(50.0, reference.TUNED_K_PI[("mb1", 50)]),
    "mb1-alpha100": _quarter(100.0, reference.TUNED_K_PI[("mb1", 100)]),
    "ngt-quarter": _quarter(50.0, reference.TUNED_K_PI[("ngt", 50)]),
    "road-car": _road(),
}


def alpha_for_damping(fda: FDAParams, c_target: float, omega: float, amplitude: float) -> float:
    """The area ratio at which the FDA's equivalent damping is ``c_target``.

    Solves 8/(3 pi) C_q(alpha) omega X = c_target (Eq. 2.43) for alpha at the FDA's wide
    section A (the design method's "raise alpha until the damping suffices", with a
    target damping instead of the equal-peak criterion). C_q grows as alpha^2, so the
    root is unique.

    Parameters
    ----------
    fda : FDAParams
        The geometry (R, rho) whose alpha is sought (its own alpha is not used).
    c_target : float
        The equivalent viscous damping to reach [N s/m], > 0.
    omega : float
        Angular frequency of the harmonic stroke [rad/s], > 0.
    amplitude : float
        Stroke amplitude X of z_pi - z_c [m], > 0.

    Returns
    -------
    float
        alpha [-], > 1.
    """
    for name, val in (("c_target", c_target), ("omega", omega), ("amplitude", amplitude)):
        check_positive(name, val)
    cq_target = c_target / (8.0 / (3.0 * math.pi) * omega * amplitude)
    a_ = 0.5 * fda.rho * fda.A
    # C_q(alpha) = a_ alpha^2 (0.44 + (1 - 1/alpha)^2) = a_ (1.44 alpha^2 - 2 alpha + 1)
    disc = 4.0 - 4.0 * 1.44 * (1.0 - cq_target / a_)
    alpha = (2.0 + math.sqrt(max(disc, 0.0))) / (2.0 * 1.44)
    return max(alpha, 1.0 + 1e-9)


def yaw_presets(k_series: float, m_moving: float, c_target: float, omega: float,
                amplitude: float) -> dict[str, FDAParams]:
    """The yaw FDA designs (docs/model/yaw_fda.md), from the Table 5.1 geometry of case 5.

    * ``yaw-case5``: case 5's FDA as it is (alpha 100, R 71 mm, S 0.73 m), its plunger
      spring the yaw damper's rubber-joint stiffness ``k_series`` and its plunger the
      damper's moving mass ``m_moving``: mostly an inerter (b = m_F alpha (alpha - 1)).
    * ``yaw-matched``: the same, with alpha raised until the equivalent damping at the
      stroke ``amplitude`` and ``omega`` equals the conventional damper's ``c_target``
      (``alpha_for_damping``).

    Parameters
    ----------
    k_series, m_moving, c_target : float
        The conventional yaw damper's series stiffness [N/m], moving mass [kg] and
        damping [N s/m] per side.
    omega, amplitude : float
        Where the quadratic loss is linearized [rad/s], [m].
    """
    base = _table_5_1("case5").replace(k_pi=k_series, m_pi=m_moving)
    return {"yaw-case5": base,
            "yaw-matched": base.replace(alpha=alpha_for_damping(base, c_target, omega,
                                                                amplitude))}


def preset(name: str) -> FDAParams:
    """A named preset: ``case1`` .. ``case5`` (Table 5.1), or a quarter-car set."""
    check_choice("fda preset", name, PRESETS)
    return PRESETS[name]


# --------------------------------------------------------------------------
# reference equations of motion for prescribed attachment-point motion
# --------------------------------------------------------------------------

Motion = Callable[[float], tuple[float, float, float, float, float]]
"""t -> (z_c, z_c', z_c'', z_b, z_b') of the car-side and bogie-side points."""


def damping_force_at(fda: FDAParams, v_rel, alpha=None):
    """F_d = C_q(alpha) v|v| [N]; ``alpha=None``: the FDA's own C_q (any variant).

    Parameters
    ----------
    fda : FDAParams
        The FDA.
    v_rel : float or array
        Plunger velocity relative to the car-side point, z_pi' - z_c' [m/s].
    alpha : float or array, optional
        Area ratio of the active variant's channel (no orifice); None: ``fda.C_q``.
    """
    v_rel = np.asarray(v_rel, dtype=float)
    cq = fda.C_q if alpha is None else fda.C_q_of(alpha)
    return cq * v_rel * v_rel * fda.sign_factor(v_rel)


def plunger_acceleration(fda: FDAParams, z_pi, v_pi, z_c, v_c, a_c, z_b, alpha=None,
                         alpha_dot=0.0):
    """z_pi'' from the plunger equation, for the given car-side acceleration.

    (m_pi + M22) z_pi'' = -M21 z_c'' - F_d(v_pi - v_c) - k_pi (z_pi - z_b), and with a
    moving cross-section (``alpha``, ``alpha_dot`` given) the term -(dM_f/dt z')_pi =
    -alpha' rho A l v_rel on the right.

    Parameters
    ----------
    fda : FDAParams
        The FDA.
    z_pi, v_pi : float or array
        Plunger position [m] and velocity [m/s].
    z_c, v_c, a_c : float or array
        Car-side point's position [m] (the equation does not use it), velocity [m/s]
        and acceleration [m/s^2].
    z_b : float or array
        Bogie-side point's position [m].
    alpha : float or array, optional
        Area ratio of the moving cross-section; None: the FDA's fixed one.
    alpha_dot : float or array
        Its rate d(alpha)/dt [1/s] (with ``alpha`` given).
    """
    if alpha is None:
        m = fda.M_total
        return (-m[1, 0] * a_c - fda.damping_force(v_pi - v_c) - fda.k_pi * (z_pi - z_b)) / m[1, 1]
    al = np.asarray(alpha, dtype=float)
    r = fda.rho_A_l
    m22 = r * (al + 2 * fda.beta) + fda.m_pi
    m21 = r * (1 - al)
    v_rel = v_pi - v_c
    return (-m21 * a_c - alpha_dot * r * v_rel - damping_force_at(fda, v_rel, al)
            - fda.k_pi * (z_pi - z_b)) / m22


def outputs(fda: FDAParams, z_pi, v_pi, z_c, v_c, a_c, z_b, alpha=None, alpha_dot=0.0) -> dict:
    """Forces and internal quantities for the state (z_pi, v_pi) and the inputs.

    ``alpha``/``alpha_dot``: the cross-section of the active variant (None: fixed).

    Parameters
    ----------
    fda : FDAParams
        The FDA.
    z_pi, v_pi : float or array
        Plunger position [m] and velocity [m/s].
    z_c, v_c, a_c : float or array
        Car-side point's position [m], velocity [m/s] and acceleration [m/s^2].
    z_b : float or array
        Bogie-side point's position [m].
    alpha : float or array, optional
        Area ratio of the moving cross-section; None: the FDA's fixed one.
    alpha_dot : float or array
        Its rate d(alpha)/dt [1/s] (with ``alpha`` given).

    Returns
    -------
    dict with ``force_car`` (on the car body, + up) [N], ``force_bogie``
    (on the bogie frame, + up) [N], ``z_pi`` [m], ``s_rel`` = z_pi - z_c [m],
    ``v_rel`` [m/s], ``dp`` pressure loss [Pa], ``a_pi`` [m/s^2], ``p_act`` actuator
    power [W] (0 with a fixed cross-section).
    """
    a_pi = plunger_acceleration(fda, z_pi, v_pi, z_c, v_c, a_c, z_b, alpha, alpha_dot)
    v_rel = v_pi - v_c
    fd = damping_force_at(fda, v_rel, alpha)
    if alpha is None:
        m = fda.M_total
        f_car = -(m[0, 0] * a_c + m[0, 1] * a_pi) + fd
        p_act = np.zeros_like(np.asarray(v_rel, dtype=float))
    else:
        al = np.asarray(alpha, dtype=float)
        r = fda.rho_A_l
        # -(M z'')_c - (dM/dt z')_c + F_d, dM/dt = alpha' dM/dalpha
        f_car = (-(r * (1 - al) ** 2 / al * a_c + r * (1 - al) * a_pi)
                 - alpha_dot * r * ((1 - 1 / al ** 2) * v_c - v_pi) + fd)
        p_act = actuator_power(fda, al, alpha_dot, v_c, v_pi)
    return {"force_car": f_car, "force_bogie": fda.k_pi * (z_pi - z_b),
            "z_pi": z_pi, "s_rel": z_pi - z_c, "v_rel": v_rel,
            "dp": fd / fda.A, "a_pi": a_pi, "p_act": p_act}


def actuator_power(fda: FDAParams, alpha, alpha_dot, v_c, v_pi):
    """P_act = -1/2 alpha' z'^T (dM_f/dalpha) z' [W], the power the wedge puts into the fluid.

    = -1/2 alpha' rho A l (v_rel^2 - v_c^2 / alpha^2).

    Parameters
    ----------
    fda : FDAParams
        The FDA.
    alpha, alpha_dot : float or array
        Area ratio of the channel [-] and its rate d(alpha)/dt [1/s].
    v_c, v_pi : float or array
        Velocities of the car-side point and of the plunger [m/s].
    """
    al = np.asarray(alpha, dtype=float)
    v_rel = np.asarray(v_pi, dtype=float) - v_c
    return -0.5 * alpha_dot * fda.rho_A_l * (v_rel ** 2 - np.asarray(v_c) ** 2 / al ** 2)


# --------------------------------------------------------------------------
# the controllers of the active variant (sampled once per step, as a digital
# controller; native Exudyn, the FMU and the reference use this same law)
# --------------------------------------------------------------------------

@dataclass
class ControllerState:
    """State of the controllers of ``n`` active FDAs.

    ``alpha`` the area ratio now; ``mean_square`` the adaptive law's running mean square
    of the stroke; the scheduled law's estimator: ``low`` the low-passed stroke rate,
    ``e_low`` and ``e_high`` the running mean squares of its low- and high-frequency
    parts, ``high`` 1 in the long-wave regime (alpha_high), 0 in the short-wave one.
    """

    alpha: np.ndarray
    mean_square: np.ndarray
    low: np.ndarray | None = None
    e_low: np.ndarray | None = None
    e_high: np.ndarray | None = None
    high: np.ndarray | None = None

    @classmethod
    def start(cls, fda: FDAParams, n: int = 1) -> "ControllerState":
        """alpha at the design value; the mean square at (x0^2 / 2), the adaptive law's rest;
        the scheduled estimator empty, in the short-wave regime."""
        z = np.zeros(n)
        return cls(np.full(n, float(fda.alpha)), np.full(n, 0.5 * fda.adaptive_x0 ** 2),
                   z.copy(), z.copy(), z.copy(), z.copy())

    def low_share(self) -> np.ndarray:
        """e_low / (e_low + e_high) [-], the low-frequency share of the stroke-rate energy
        (0 before any energy is seen)."""
        tot = self.e_low + self.e_high
        return np.where(tot > 0, self.e_low / np.where(tot > 0, tot, 1.0), 0.0)


def schedule_update(fda: FDAParams, state: ControllerState, v_rel, h: float) -> None:
    """Advance the scheduled law's estimator and regime over one period h (in place).

    low += c (u - low), c = 1 - exp(-2 pi f_s h) (a first-order low-pass at
    ``sched_split_hz``, exact for a held input), high part u - low; e_low and e_high
    += (h / window) (part^2 - e); then the regime: high above threshold + hysteresis/2,
    low below threshold - hysteresis/2, else kept.

    Parameters
    ----------
    fda : FDAParams
        The FDA (its ``sched_*`` parameters).
    state : ControllerState
        The controllers' state, advanced in place.
    v_rel : float or array
        The stroke rate z_pi' - z_c' [m/s], the estimator's input.
    h : float
        The control period [s].
    """
    u = np.asarray(v_rel, dtype=float)
    c = -math.expm1(-2.0 * math.pi * fda.sched_split_hz * h)
    state.low += c * (u - state.low)
    hp = u - state.low
    g = h / fda.sched_window
    state.e_low += g * (state.low ** 2 - state.e_low)
    state.e_high += g * (hp ** 2 - state.e_high)
    share = state.low_share()
    half = 0.5 * fda.sched_hysteresis
    state.high[:] = np.where(share > fda.sched_threshold + half, 1.0,
                             np.where(share < fda.sched_threshold - half, 0.0, state.high))


def alpha_command(fda: FDAParams, state: ControllerState, v_c, v_rel, alpha_ext=None):
    """alpha_cmd of the controller, clipped to [alpha_min, alpha_max].

    * passive: alpha (the design value);
    * skyhook (on-off): alpha_max when the damper force on the car body opposes the
      car-body velocity (v_c v_rel < 0: F_d = C_q v_rel|v_rel| acts on the car), else
      alpha_min;
    * adaptive: alpha (1 + g (X / x0 - 1)) with X = sqrt(2 mean square) the running
      stroke amplitude: with g > 0 the device works harder in the long-wave excitation
      (large strokes) where it helps, and backs off in the short-wave one;
    * external: ``alpha_ext`` (the FMU's alpha_cmd_in);
    * scheduled: alpha_high in the long-wave regime, alpha_low in the short-wave one
      (the regime of ``schedule_update``).

    Parameters
    ----------
    fda : FDAParams
        The FDA (its ``controller`` chooses the law).
    state : ControllerState
        The controllers' state (alpha and the stroke's running mean square).
    v_c : float or array
        Velocity of the car-side point [m/s].
    v_rel : float or array
        Plunger velocity relative to the car-side point, z_pi' - z_c' [m/s].
    alpha_ext : float or array, optional
        The commanded alpha of the "external" controller (required by it).
    """
    c = fda.controller
    n = state.alpha.shape
    if c == "passive":
        cmd = np.full(n, float(fda.alpha))
    elif c == "skyhook":
        cmd = np.where(np.asarray(v_c) * np.asarray(v_rel) < 0, fda.alpha_max, fda.alpha_min)
    elif c == "adaptive":
        x = np.sqrt(2.0 * np.maximum(state.mean_square, 0.0))
        cmd = fda.alpha * (1.0 + fda.adaptive_gain * (np.maximum(x, 1e-12) / fda.adaptive_x0 - 1.0))
    elif c == "scheduled":
        cmd = np.where(state.high > 0.5, fda.alpha_high, fda.alpha_low)
    else:
        if alpha_ext is None:
            raise ParameterError("controller = 'external' needs alpha_cmd (the FMU input alpha_cmd_in)")
        cmd = np.broadcast_to(np.asarray(alpha_ext, dtype=float), n)
    return np.clip(cmd, fda.alpha_min, fda.alpha_max)


def controller_step(fda: FDAParams, state: ControllerState, v_c, v_rel, s_rel, h: float,
                    alpha_ext=None):
    """One control period h: alpha' over [t, t + h] and the state at t + h (in place).

    Actuator: alpha' = clip(2 pi f_a (alpha_cmd - alpha), +-rate), alpha(t + h) =
    clip(alpha + h alpha', alpha_min, alpha_max) (alpha' recomputed from the clipped
    end value, so alpha is exactly linear over the step). Estimators: mean square +=
    (h / tau) (s_rel^2 - mean square); the scheduled law's ``schedule_update`` on
    v_rel. Returns (alpha at t, alpha', alpha_cmd).

    Parameters
    ----------
    fda : FDAParams
        The FDA (its controller, actuator and alpha limits).
    state : ControllerState
        The controllers' state at t, advanced to t + h in place.
    v_c : float or array
        Velocity of the car-side point [m/s].
    v_rel : float or array
        Plunger velocity relative to the car-side point, z_pi' - z_c' [m/s].
    s_rel : float or array
        Stroke z_pi - z_c [m].
    h : float
        The control period [s].
    alpha_ext : float or array, optional
        The commanded alpha of the "external" controller.
    """
    cmd = alpha_command(fda, state, v_c, v_rel, alpha_ext)
    a0 = state.alpha.copy()
    rate = np.clip(2 * math.pi * fda.actuator_hz * (cmd - a0), -fda.alpha_rate, fda.alpha_rate)
    a1 = np.clip(a0 + h * rate, fda.alpha_min, fda.alpha_max)
    state.alpha[:] = a1
    state.mean_square += (h / fda.adaptive_tau) * (np.asarray(s_rel) ** 2 - state.mean_square)
    if fda.controller == "scheduled":
        schedule_update(fda, state, v_rel, h)
    return a0, (a1 - a0) / h, cmd


def reference_response(fda: FDAParams, motion: Motion, t_eval: np.ndarray,
                       z_pi0: float = 0.0, v_pi0: float = 0.0,
                       rtol: float = 1e-11, atol: float = 1e-14, alpha_ext=None,
                       alpha_hold: str = "linear") -> dict:
    """Integrate the plunger for prescribed point motions (DOP853, tight tolerances).

    Every variant: the orifice enters through C_q and M_f. For the active variant
    the controller of ``controller_step`` is sampled at the spacing of ``t_eval``
    (uniform), and within each interval alpha is linear in time.

    Parameters
    ----------
    fda : FDAParams
    motion : callable
        t -> (z_c, z_c', z_c'', z_b, z_b').
    t_eval : array
        Output times [s], increasing, starting at the initial time.
    z_pi0, v_pi0 : float
        Initial plunger position [m] and velocity [m/s].
    rtol, atol : float
        Relative and absolute tolerances of the DOP853 integration.
    alpha_ext : callable, optional
        t -> alpha_cmd for the "external" controller.
    alpha_hold : "linear" or "end"
        Active variant: alpha linear in time over each interval (the continuous-time
        law), or M_f and C_q held at the interval's end value with the rate term
        alpha' dM_f/dalpha, as the native element and the FMU discretize it.

    Returns
    -------
    dict of arrays over ``t_eval``: ``t``, ``v_pi`` and the keys of ``outputs``;
    for the active variant also ``alpha``, ``alpha_dot`` (over the interval that
    starts at each time) and ``work_act`` (the actuator's work from the start) [J].
    """
    t_eval = np.asarray(t_eval, dtype=float)
    if fda.variant != "active":
        def rhs(t, y):
            z_c, v_c, a_c, z_b, _ = motion(t)
            return [y[1], plunger_acceleration(fda, y[0], y[1], z_c, v_c, a_c, z_b)]

        sol = solve_ivp(rhs, (t_eval[0], t_eval[-1]), [z_pi0, v_pi0], method="DOP853",
                        t_eval=t_eval, rtol=rtol, atol=atol)
        if not sol.success:
            raise RuntimeError(f"reference integration failed: {sol.message}")
        mot = np.array([motion(t) for t in t_eval]).T
        out = outputs(fda, sol.y[0], sol.y[1], mot[0], mot[1], mot[2], mot[3])
        out["t"] = t_eval
        out["v_pi"] = sol.y[1]
        return out

    check_choice("alpha_hold", alpha_hold, ("linear", "end"))
    h = float(t_eval[1] - t_eval[0])
    if not np.allclose(np.diff(t_eval), h, rtol=1e-9, atol=0):
        raise ValueError("the active variant's reference needs uniformly spaced t_eval")
    st = ControllerState.start(fda)
    n = t_eval.size
    y = np.array([z_pi0, v_pi0, 0.0])          # z_pi, v_pi, actuator work
    Y = np.zeros((n, 3)); AL = np.zeros(n); AD = np.zeros(n)
    for k in range(n):
        t0 = t_eval[k]
        Y[k] = y
        z_c, v_c, _, _, _ = motion(t0)
        ext = None if alpha_ext is None else alpha_ext(t0)
        a0, ad, _ = controller_step(fda, st, v_c, y[1] - v_c, y[0] - z_c, h, ext)
        AL[k], AD[k] = a0[0], ad[0]
        if k == n - 1:
            break

        def rhs(t, yy, a0=a0[0], ad=ad[0], t0=t0):
            z_c, v_c, a_c, z_b, _ = motion(t)
            al = a0 + ad * (t - t0) if alpha_hold == "linear" else a0 + ad * h
            a_pi = plunger_acceleration(fda, yy[0], yy[1], z_c, v_c, a_c, z_b, al, ad)
            return [yy[1], a_pi, actuator_power(fda, al, ad, v_c, yy[1])]

        sol = solve_ivp(rhs, (t0, t_eval[k + 1]), y, method="DOP853", rtol=rtol, atol=atol)
        if not sol.success:
            raise RuntimeError(f"reference integration failed: {sol.message}")
        y = sol.y[:, -1]
    mot = np.array([motion(t) for t in t_eval]).T
    out = outputs(fda, Y[:, 0], Y[:, 1], mot[0], mot[1], mot[2], mot[3], AL, AD)
    out.update(t=t_eval, v_pi=Y[:, 1], alpha=AL, alpha_dot=AD, work_act=Y[:, 2])
    return out


def harmonic_motion(amp_c: float, amp_b: float, freq: float, phase_b: float = 0.0) -> Motion:
    """Prescribed motion z_c = amp_c sin(w t), z_b = amp_b sin(w t + phase_b).

    Parameters
    ----------
    amp_c, amp_b : float
        Amplitudes of the car-side and bogie-side points [m].
    freq : float
        Frequency [Hz] (w = 2 pi freq).
    phase_b : float
        Phase of the bogie-side motion [rad].
    """
    w = 2 * np.pi * freq

    def motion(t):
        s, c = math.sin(w * t), math.cos(w * t)
        sb, cb = math.sin(w * t + phase_b), math.cos(w * t + phase_b)
        return amp_c * s, amp_c * w * c, -amp_c * w * w * s, amp_b * sb, amp_b * w * cb
    return motion
