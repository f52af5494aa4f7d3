"""Linear analysis in plain numpy/scipy: quarter cars, the full car, modes, FRFs, rms.

These models are the independent references for the Exudyn models: they are
assembled here from the same parameter sets (:mod:`ngt_fullcar.parameters`,
:mod:`ngt_fullcar.fda`) but with their own kinematics, so that eigenvalues and
frequency-domain rms can be compared with the time-domain results.

Conventions (docs/architecture.md)
-----------------------
* x forward, y left, z up; SI units.
* A car-body (or bogie-frame) point at (x, y) from the body centre moves
  vertically by ``z_point = z - x * theta + y * phi``: positive pitch ``theta``
  about +y lowers a point at +x (the nose), positive roll ``phi`` about +x lifts
  a point at +y (the left side).
* A wheel at position x_i along the car sees the track at s = s0 + v t + x_i, so a
  harmonic profile exp(j Omega s) reaches it with the phase factor
  exp(+j omega x_i / v), omega = Omega v, relative to the car-body centre.
* Crosslevel phi (rad): z_left = z_v + h phi, z_right = z_v - h phi, h = 0.75 m.
* Contact: the force on the wheel is k (r + z_rail - z_wheel) (+ c d/dt of it):
  the irregularity r lifts the wheel relative to the rail.
* FDA: z_pi and z_c absolute; c_fda acts on v_rel = z_pi' - z_c'.

Everything is written as ``M q'' + C(omega) q' + K q = (B_u + j w B_v - w^2 B_a) u``
for the rail inputs u; the frequency-dependent part of C is ``c_fda(omega) D_fda``.
Gravity is not in these equations (they are about the static equilibrium); the
static check uses :attr:`LinearSystem.gravity` separately. Gravity on the FDA fluid
and plunger is neglected, as in the study.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Callable, Sequence

import numpy as np
import scipy.linalg
import scipy.optimize

from . import reference
from .carbody import CarbodyFE, carbody_fe, floor_points
from .constants import G_ACC, SECONDARY_POINTS
from .fda import FDAParams
from .parameters import CarbodyParams, ContactParams, TrackModelParams, VehicleParams
from .paramtools import check_choice

CFda = float | Callable[[np.ndarray], np.ndarray]
"""A linear FDA damping [N s/m]: a constant, or a function of omega [rad/s]."""


# ==========================================================================
# the generic linear system
# ==========================================================================

@dataclass
class Output:
    """A linear output y = (q + j w qd - w^2 qdd) . x + (u + j w ud - w^2 udd) . u.

    ``q``/``u`` are rows over the DOFs/inputs; ``qd``/``ud`` (optional) add
    velocity-level terms (e.g. a damper force), ``qdd``/``udd`` acceleration-level
    terms (e.g. an inertia force). :func:`output_response` then multiplies by
    (j w)^p for velocity (p=1) or acceleration (p=2).
    """

    q: np.ndarray
    u: np.ndarray
    qd: np.ndarray | None = None
    ud: np.ndarray | None = None
    unit: str = "m"
    qdd: np.ndarray | None = None
    udd: np.ndarray | None = None

    def rows(self, n: int, n_in: int):
        """(q, u, qd, ud, qdd, udd) with the optional rows filled by zeros."""
        z, zu = np.zeros(n), np.zeros(n_in)
        return (self.q, self.u, z if self.qd is None else self.qd,
                zu if self.ud is None else self.ud, z if self.qdd is None else self.qdd,
                zu if self.udd is None else self.udd)


@dataclass
class LinearSystem:
    """M q'' + (C + c_fda(w) D_fda) q' + K q = (B_u + j w B_v - w^2 B_a) u.

    Attributes
    ----------
    M, C, K : (n, n) arrays
        Mass [kg, kg m^2], damping, stiffness matrices (SI).
    dof_names : list of str
    dof_groups : list of str
        Category of each DOF for mode classification ("carbody bounce", ...).
    input_names : list of str
        The rail inputs (irregularity displacements) [m].
    input_x : (n_in,) array
        Position of each input along the car [m] (0 for a quarter car).
    input_side : (n_in,) array
        +1 left rail, -1 right rail, 0 for a quarter car (crosslevel sign).
    B_u, B_v, B_a : (n, n_in) arrays
        Generalized force per input displacement, velocity, acceleration.
    D_fda : (n, n) array
        Unit damping pattern of the FDAs (sum over all FDAs; zeros without).
    c_fda : float or callable
        The FDAs' linear damping [N s/m], constant or a function of omega.
    outputs : dict of str -> Output
    gravity : (n,) array
        Generalized gravity load [N, N m] (bodies only; FDA fluid/plunger neglected).
    fda : FDAParams or None
    """

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    dof_names: list[str]
    dof_groups: list[str]
    input_names: list[str]
    input_x: np.ndarray
    input_side: np.ndarray
    B_u: np.ndarray
    B_v: np.ndarray
    B_a: np.ndarray
    D_fda: np.ndarray
    c_fda: CFda = 0.0
    outputs: dict[str, Output] = field(default_factory=dict)
    gravity: np.ndarray | None = None
    fda: FDAParams | None = None
    name: str = ""

    @classmethod
    def from_matrices(cls, M, C, K, B_u, B_v=None, dof_names=None, D_fda=None,
                      c_fda: CFda = 0.0, name: str = "") -> "LinearSystem":
        """A system from plain matrices (inputs at x = 0; one Output per DOF).

        Parameters
        ----------
        M, C, K : (n, n) array-like
        B_u : (n,) or (n, n_in) array-like, generalized force per input
        B_v : same shape, per input velocity (default zero)
        """
        M, C, K = (np.atleast_2d(np.asarray(A, float)) for A in (M, C, K))
        n = M.shape[0]
        B_u = np.asarray(B_u, float).reshape(n, -1)
        n_in = B_u.shape[1]
        B_v = np.zeros_like(B_u) if B_v is None else np.asarray(B_v, float).reshape(n, -1)
        names = list(dof_names) if dof_names is not None else [f"q{i}" for i in range(n)]
        D = np.zeros((n, n)) if D_fda is None else np.asarray(D_fda, float)
        outs = {nm: Output(np.eye(n)[i], np.zeros(n_in)) for i, nm in enumerate(names)}
        return cls(M, C, K, names, names, [f"u{m}" for m in range(n_in)], np.zeros(n_in),
                   np.zeros(n_in), B_u, B_v, np.zeros((n, n_in)), D, c_fda, outs,
                   None, None, name)

    @property
    def n(self) -> int:
        """Number of DOFs."""
        return self.M.shape[0]

    def dof(self, name: str) -> int:
        """Index of the DOF ``name``."""
        return self.dof_names.index(name)

    def with_c_fda(self, c_fda: CFda) -> "LinearSystem":
        """A copy with another FDA damping (constant or function of omega)."""
        return replace(self, c_fda=c_fda)

    def damping(self, omega: float) -> np.ndarray:
        """C + c_fda(omega) D_fda at one angular frequency [N s/m]."""
        return self.C + _c_value(self.c_fda, omega) * self.D_fda


def _c_value(c_fda: CFda, omega):
    return c_fda(omega) if callable(c_fda) else c_fda * np.ones_like(np.asarray(omega, float))


# ==========================================================================
# quarter cars (docs/study.md section 3)
# ==========================================================================

@dataclass(frozen=True)
class RoadQuarterCar:
    """Automotive quarter car of the study's Table 3.1 (SI units)."""

    name: str = "road car (Table 3.1)"
    #: car-body (sprung) mass [kg]
    m_c: float = reference.ROAD_CAR["m_c"]
    #: wheel (unsprung) mass [kg]
    m_w: float = reference.ROAD_CAR["m_w"]
    #: tyre stiffness [N/m]
    k_w: float = reference.ROAD_CAR["k_w"]
    #: suspension stiffness [N/m]
    k_c: float = reference.ROAD_CAR["k_c"]
    #: suspension damping [N s/m]
    c_c: float = reference.ROAD_CAR["c_c"]
    #: FDA damping the literature assumed [N s/m] (Table 3.1, "FDA stiffness" 720 Ns/m)
    c_fda_literature: float = reference.ROAD_CAR["c_fda_literature"]


@dataclass(frozen=True)
class RailQuarterCar:
    """Rail quarter car: quarter car body, half bogie frame, one wheelset (SI)."""

    name: str
    #: quarter car-body mass [kg]
    m_c: float
    #: half bogie-frame mass [kg]
    m_b: float
    #: wheelset mass [kg]
    m_w: float
    #: primary stiffness per wheelset [N/m]
    k_p: float
    #: primary damping per wheelset [N s/m]
    c_p: float
    #: secondary stiffness [N/m]
    k_s: float
    #: secondary damping [N s/m]
    c_s: float


def road_car() -> RoadQuarterCar:
    """The automotive quarter car of Table 3.1."""
    return RoadQuarterCar()


def manchester_benchmark_1_quarter() -> RailQuarterCar:
    """Manchester benchmark vehicle 1 as a quarter car, Table 4.3."""
    return RailQuarterCar("Manchester benchmark 1 (Table 4.3)", **reference.MB1_QUARTER)


def ngt_quarter_car() -> RailQuarterCar:
    """NGT running gear quarter car, Table 4.10."""
    return RailQuarterCar("NGT quarter car (Table 4.10)", **reference.NGT_QUARTER)


#: the quarter cars of the study: road car (Table 3.1), Manchester benchmark 1
#: (Table 4.3) and one quarter of the NGT car (Table 4.10)
QUARTER_CARS = ("road", "mb1", "ngt")


def quarter_car_data(car: str) -> RoadQuarterCar | RailQuarterCar:
    """The data set of a quarter car: ``road``, ``mb1`` or ``ngt``."""
    check_choice("car", car, QUARTER_CARS)
    return {"road": road_car, "mb1": manchester_benchmark_1_quarter, "ngt": ngt_quarter_car}[car]()


def _fda_blocks(fda: FDAParams):
    """(M 2x2 over [z_c, z_pi] incl. plunger mass, k_pi)."""
    return fda.M_total, fda.k_pi


def road_quarter_car(car: RoadQuarterCar | None = None, fda: FDAParams | None = None,
                     c_fda: CFda | None = None) -> LinearSystem:
    """Road quarter car, Eq. 2.44 with the (1 - alpha)^2 correction.

    DOFs [z_c, z_pi, z_w] with an FDA, [z_c, z_w] without. The FDA frame is on
    the car body, its plunger spring k_pi goes to the wheel. Input: road height
    z_0 [m] under the tyre (force k_w z_0 on the wheel).

    Parameters
    ----------
    car : RoadQuarterCar, default Table 3.1
    fda : FDAParams, optional
    c_fda : float or callable, optional
        Linear FDA damping [N s/m]; default the literature's 720 N s/m.
    """
    car = car or road_car()
    if fda is None:
        M = np.diag([car.m_c, car.m_w])
        C = np.array([[car.c_c, -car.c_c], [-car.c_c, car.c_c]])
        K = np.array([[car.k_c, -car.k_c], [-car.k_c, car.k_c + car.k_w]])
        names, groups = ["z_c", "z_w"], ["carbody bounce", "wheel bounce"]
        D = np.zeros((2, 2))
    else:
        mf, kpi = _fda_blocks(fda)
        M = np.array([[car.m_c + mf[0, 0], mf[0, 1], 0],
                      [mf[1, 0], mf[1, 1], 0],
                      [0, 0, car.m_w]])
        C = np.array([[car.c_c, 0, -car.c_c], [0, 0, 0], [-car.c_c, 0, car.c_c]])
        K = np.array([[car.k_c, 0, -car.k_c],
                      [0, kpi, -kpi],
                      [-car.k_c, -kpi, car.k_c + kpi + car.k_w]])
        D = np.array([[1.0, -1, 0], [-1, 1, 0], [0, 0, 0]])
        names, groups = ["z_c", "z_pi", "z_w"], ["carbody bounce", "plunger", "wheel bounce"]
    n = len(names)
    B_u = np.zeros((n, 1))
    B_u[-1, 0] = car.k_w
    sysm = LinearSystem(M, C, K, names, groups, ["z_0"], np.zeros(1), np.zeros(1),
                        B_u, np.zeros((n, 1)), np.zeros((n, 1)), D,
                        c_fda=car.c_fda_literature if c_fda is None else c_fda,
                        fda=fda, name=car.name)
    masses = {"z_c": car.m_c, "z_w": car.m_w}
    sysm.gravity = np.array([-G_ACC * masses.get(nm, 0.0) for nm in names])
    _quarter_outputs(sysm, tyre=(names.index("z_w"), car.k_w, 0.0))
    return sysm


def rail_quarter_car(car: RailQuarterCar, fda: FDAParams | None = None, *,
                     k_g: float | None = None, c_g: float = 0.0,
                     c_fda: CFda = 0.0, placement: str = "secondary") -> LinearSystem:
    """Rail quarter car on a ground contact k_g/c_g, Eq. 2.46-2.48 corrected.

    DOFs [z_c, z_pi, z_b, z_w] with an FDA parallel to the secondary suspension
    (Eq. 2.48 as corrected in docs/study.md section 3, K[z_b, z_pi] = -k_pi),
    [z_c, z_b, z_w] without (Eq. 2.46, with the secondary suspension between car
    body and bogie and the primary between bogie and wheelset; the study's print
    of Eq. 2.46 swaps the s/p labels). With ``placement="primary"`` (Eq. 2.47):
    DOFs [z_c, z_b, z_pi, z_w], FDA frame on the bogie, plunger spring to the
    wheelset, c_fda on z_pi - z_b. The input z_0 [m] acts through the contact:
    force k_g z_0 + c_g z_0' on the wheel.

    Parameters
    ----------
    car : RailQuarterCar
    fda : FDAParams, optional
    k_g : float, optional
        Contact stiffness of the wheelset [N/m]; default 2 x ContactParams().k_contact
        (two wheels per wheelset).
    c_g : float
        Contact damping of the wheelset [N s/m].
    c_fda : float or callable
        Linear FDA damping [N s/m].
    placement : "secondary" (default) or "primary"
    """
    k_g = 2 * ContactParams().k_contact if k_g is None else k_g
    mc, mb, mw = car.m_c, car.m_b, car.m_w
    ks, cs, kp, cp = car.k_s, car.c_s, car.k_p, car.c_p
    if placement not in ("secondary", "primary"):
        raise ValueError(f"placement must be 'secondary' or 'primary', not {placement!r}")
    if fda is not None and placement == "primary":
        mf, kpi = _fda_blocks(fda)
        # Eq. 2.47, DOFs [z_c, z_b, z_pi, z_w]
        M = np.array([[mc, 0, 0, 0],
                      [0, mb + mf[0, 0], mf[0, 1], 0],
                      [0, mf[1, 0], mf[1, 1], 0],
                      [0, 0, 0, mw]])
        C = np.array([[cs, -cs, 0, 0],
                      [-cs, cs + cp, 0, -cp],
                      [0, 0, 0, 0],
                      [0, -cp, 0, cp + c_g]])
        K = np.array([[ks, -ks, 0, 0],
                      [-ks, ks + kp, 0, -kp],
                      [0, 0, kpi, -kpi],
                      [0, -kp, -kpi, kp + kpi + k_g]])
        D = np.zeros((4, 4))
        D[np.ix_([1, 2], [1, 2])] = [[1, -1], [-1, 1]]
        names = ["z_c", "z_b", "z_pi", "z_w"]
    elif fda is None:
        M = np.diag([mc, mb, mw])
        C = np.array([[cs, -cs, 0], [-cs, cs + cp, -cp], [0, -cp, cp + c_g]])
        K = np.array([[ks, -ks, 0], [-ks, ks + kp, -kp], [0, -kp, kp + k_g]])
        names = ["z_c", "z_b", "z_w"]
        D = np.zeros((3, 3))
    else:
        mf, kpi = _fda_blocks(fda)
        M = np.array([[mc + mf[0, 0], mf[0, 1], 0, 0],
                      [mf[1, 0], mf[1, 1], 0, 0],
                      [0, 0, mb, 0],
                      [0, 0, 0, mw]])
        C = np.array([[cs, 0, -cs, 0],
                      [0, 0, 0, 0],
                      [-cs, 0, cs + cp, -cp],
                      [0, 0, -cp, cp + c_g]])
        K = np.array([[ks, 0, -ks, 0],
                      [0, kpi, -kpi, 0],
                      [-ks, -kpi, ks + kpi + kp, -kp],   # corrected: -k_pi (study: +k_pi)
                      [0, 0, -kp, kp + k_g]])
        D = np.zeros((4, 4))
        D[np.ix_([0, 1], [0, 1])] = [[1, -1], [-1, 1]]
        names = ["z_c", "z_pi", "z_b", "z_w"]
    n = len(names)
    iw = names.index("z_w")
    B_u, B_v = np.zeros((n, 1)), np.zeros((n, 1))
    B_u[iw, 0], B_v[iw, 0] = k_g, c_g
    groups = [_QC_GROUPS[nm] for nm in names]
    sysm = LinearSystem(M, C, K, names, groups, ["z_0"], np.zeros(1), np.zeros(1),
                        B_u, B_v, np.zeros((n, 1)), D, c_fda=c_fda, fda=fda, name=car.name)
    masses = {"z_c": mc, "z_b": mb, "z_w": mw}
    sysm.gravity = np.array([-G_ACC * masses.get(nm, 0.0) for nm in names])
    _quarter_outputs(sysm, tyre=(iw, k_g, c_g),
                     frame="z_b" if (fda is not None and placement == "primary") else "z_c")
    return sysm


_QC_GROUPS = {"z_c": "carbody bounce", "z_pi": "plunger", "z_b": "bogie bounce",
              "z_w": "wheelset bounce", "z_s": "track sleeper", "z_bal": "track ballast"}


def rail_quarter_car_track(car: RailQuarterCar, fda: FDAParams | None = None, *,
                           track: TrackModelParams | None = None,
                           k_contact: float | None = None, c_contact: float = 0.0,
                           c_fda: CFda = 0.0, placement: str = "secondary") -> LinearSystem:
    """Rail quarter car on moving track model B, as the study's Dymola quarter car.

    The track under the wheelset (docs/study.md section 3): rail + sleeper mass
    m_sleeper + 2 m_rail (690 + 2 x 20 kg) on the sleeper support 2 k23 / 2 c23
    (2 x 1.15e8 N/m, 2 x 1.7e6 N s/m), ballast 2 m_ballast (2 x 15000 kg) on the
    ballast support 2 k3 / 2 c3 (2 x 5.6e9, 2 x 2e6), i.e. both rails of a
    track model B in bounce. The irregularity u [m] is a displacement between the
    wheel and the rail.

    Contact choice: the study's Dymola model inserts the irregularity as a
    relative position between wheel and rail (Fig. 4.7b), i.e. a RIGID contact;
    that is the default here (``k_contact=None``): the rail follows the wheel,
    z_rail = z_w - u, and its mass joins the wheelset DOF. Give ``k_contact``
    (per wheel [N/m], e.g. ContactParams().k_contact = 1.51e9) for a contact
    spring 2 k_contact per wheelset, as in the full car; below 20 Hz the two
    differ by far less than 1 %.

    DOFs: those of :func:`rail_quarter_car` (``placement`` as there), then
    ``z_s`` (spring contact only) and ``z_bal``.
    """
    track = track or TrackModelParams()
    k_spring = 2 * (ContactParams().k_contact if k_contact is None else k_contact)
    base = rail_quarter_car(car, fda, k_g=k_spring, c_g=2 * c_contact if k_contact else 0.0,
                            c_fda=c_fda, placement=placement)
    n0 = base.n
    n = n0 + 2
    iw, i_s, ib = base.dof("z_w"), n0, n0 + 1
    M = np.zeros((n, n)); C = np.zeros((n, n)); K = np.zeros((n, n))
    M[:n0, :n0], C[:n0, :n0], K[:n0, :n0] = base.M, base.C, base.K
    D = np.zeros((n, n)); D[:n0, :n0] = base.D_fda
    kq, cq = base.B_u[iw, 0], base.B_v[iw, 0]
    # contact spring: wheel - sleeper (the wheel side kq is already in base.K)
    K[iw, i_s] = K[i_s, iw] = -kq
    C[iw, i_s] = C[i_s, iw] = -cq
    m_s = track.m_sleeper + 2 * track.m_rail
    k23, c23 = 2 * track.k_sleeper_support, 2 * track.c_sleeper_support
    k3, c3 = 2 * track.k_ballast_support, 2 * track.c_ballast_support
    M[i_s, i_s], M[ib, ib] = m_s, 2 * track.m_ballast
    K[i_s, i_s] = kq + k23
    C[i_s, i_s] = cq + c23
    K[i_s, ib] = K[ib, i_s] = -k23
    C[i_s, ib] = C[ib, i_s] = -c23
    K[ib, ib], C[ib, ib] = k23 + k3, c23 + c3
    B_u, B_v = np.zeros((n, 1)), np.zeros((n, 1))
    B_u[iw, 0], B_u[i_s, 0] = kq, -kq
    B_v[iw, 0], B_v[i_s, 0] = cq, -cq
    names = base.dof_names + ["z_s", "z_bal"]
    sysm = LinearSystem(M, C, K, names, [_QC_GROUPS[nm] for nm in names], ["u"],
                        np.zeros(1), np.zeros(1), B_u, B_v, np.zeros((n, 1)), D,
                        c_fda=c_fda, fda=fda, name=car.name + " on track B")
    masses = {"z_c": car.m_c, "z_b": car.m_b, "z_w": car.m_w, "z_s": m_s,
              "z_bal": 2 * track.m_ballast}
    sysm.gravity = np.array([-G_ACC * masses.get(nm, 0.0) for nm in names])
    _quarter_outputs(sysm, tyre=None,
                     frame="z_b" if (fda is not None and placement == "primary") else "z_c")
    # contact force on the wheel (+ up): kq (u + z_s - z_w) + cq d/dt(...)
    row = np.zeros(n); row[i_s], row[iw] = 1.0, -1.0
    sysm.outputs["contact_force"] = Output(kq * row, np.array([kq]), cq * row,
                                           np.array([cq]), unit="N")
    if k_contact is None:
        # rigid contact: z_s = z_w - u, eliminate z_s; the contact force on the
        # wheel is then the rail's reaction F = -(m_s z_s'' + k23 (z_s - z_bal)
        # + c23 (z_s' - z_bal')) with z_s = z_w - u
        del sysm.outputs["contact_force"]
        sysm = eliminate_dof(sysm, "z_s", "z_w", input_index=0, coeff=-1.0)
        iww, ibal = sysm.dof("z_w"), sysm.dof("z_bal")
        rk = np.zeros(sysm.n); rk[iww], rk[ibal] = -k23, k23
        rc = np.zeros(sysm.n); rc[iww], rc[ibal] = -c23, c23
        rm = np.zeros(sysm.n); rm[iww] = -m_s
        sysm.outputs["contact_force"] = Output(rk, np.array([k23]), rc, np.array([c23]), "N",
                                               rm, np.array([m_s]))
        sysm.name = car.name + " on track B (rigid contact)"
    return sysm


def _quarter_outputs(sysm: LinearSystem, tyre, frame: str = "z_c"):
    """Standard outputs of a quarter car: every DOF, fda_rel (z_pi - frame), contact force."""
    n, n_in = sysm.n, len(sysm.input_names)
    for i, nm in enumerate(sysm.dof_names):
        row = np.zeros(n); row[i] = 1.0
        sysm.outputs[nm] = Output(row, np.zeros(n_in))
    if "z_pi" in sysm.dof_names:
        row = np.zeros(n); row[sysm.dof("z_pi")], row[sysm.dof(frame)] = 1.0, -1.0
        sysm.outputs["fda_rel"] = Output(row, np.zeros(n_in))
    if tyre is not None:
        iw, k, c = tyre
        row = np.zeros(n); row[iw] = -1.0
        sysm.outputs["contact_force"] = Output(k * row, np.array([k]), c * row,
                                               np.array([c]), unit="N")


def eliminate_dof(sysm: LinearSystem, dof: str, master: str, input_index: int,
                  coeff: float = 1.0) -> LinearSystem:
    """Remove a DOF by the rigid constraint z_dof = z_master + coeff * u[input_index].

    With x = T q + e u: M_r = T^T M T (also C, K, D_fda), and the input terms
    T^T [(B_u - K e) + j w (B_v - C e) - w^2 (B_a - M e)].
    """
    i, j = sysm.dof(dof), sysm.dof(master)
    n, n_in = sysm.n, len(sysm.input_names)
    keep = [k for k in range(n) if k != i]
    T = np.zeros((n, n - 1))
    for col, k in enumerate(keep):
        T[k, col] = 1.0
    T[i, keep.index(j)] = 1.0
    E = np.zeros((n, n_in)); E[i, input_index] = coeff
    if np.any(sysm.D_fda @ E):
        raise ValueError("the FDA must not act on the eliminated DOF")
    tr = lambda A: T.T @ A @ T  # noqa: E731
    outs = {}
    for nm, o in sysm.outputs.items():
        if nm == dof:
            continue
        q, u, qd, ud, qdd, udd = o.rows(n, n_in)
        outs[nm] = Output(q @ T, u + q @ E, qd @ T, ud + qd @ E, o.unit, qdd @ T, udd + qdd @ E)
    grav = None if sysm.gravity is None else T.T @ sysm.gravity
    return LinearSystem(tr(sysm.M), tr(sysm.C), tr(sysm.K),
                        [sysm.dof_names[k] for k in keep], [sysm.dof_groups[k] for k in keep],
                        list(sysm.input_names), sysm.input_x, sysm.input_side,
                        T.T @ (sysm.B_u - sysm.K @ E), T.T @ (sysm.B_v - sysm.C @ E),
                        T.T @ (sysm.B_a - sysm.M @ E), tr(sysm.D_fda), sysm.c_fda, outs,
                        grav, sysm.fda, sysm.name)


# ==========================================================================
# the full car
# ==========================================================================


def full_car(vehicle: VehicleParams | None = None, track: TrackModelParams | None = None,
             contact: ContactParams | None = None, fda: FDAParams | None = None,
             c_fda: CFda = 0.0, carbody: CarbodyParams | None = None) -> LinearSystem:
    """Linear full car: car body on two bogies, four wheelsets, track model B under each.

    With ``carbody`` flexible (``CarbodyParams(model="flexible")``) the car body's modal
    coordinates are added by :func:`add_carbody_modes` (after all other DOFs); a rigid
    ``carbody`` (or None) gives the rigid car. The outputs ``floor_along{k}`` (the floor
    points of :func:`ngt_fullcar.carbody.floor_points`, rear to front) exist for both.

    DOF ordering (n = 33, + 4 with FDAs):

    * 0-2: ``carbody_z``, ``carbody_pitch``, ``carbody_roll``
    * 3-8: ``bogie{j}_z``, ``bogie{j}_pitch``, ``bogie{j}_roll`` for j = 1 (front, x = +a), 2
    * 9-16: ``ws{i}_z``, ``ws{i}_roll`` for i = 1..4 (front to rear, x = vehicle.wheelset_x)
    * 17-32: ``sleeper{i}_z``, ``sleeper{i}_roll``, ``ballast{i}_L``, ``ballast{i}_R``
    * 33-36 (FDAs only): ``plunger_FL``, ``plunger_FR``, ``plunger_RL``, ``plunger_RR``

    Inputs (8): ``r_L1, r_R1, r_L2, r_R2, r_L3, r_R3, r_L4, r_R4``, the left/right
    rail irregularities [m] under wheelset 1 (front) .. 4.

    Elements:

    * secondary spring/damper at (+-a, +-secondary_semi_width) between the car-body
      point and the bogie-frame point below it (bogie x = 0);
    * primary spring/damper per wheel at (wheelset x, +-primary_semi_width)
      between bogie frame and wheelset;
    * contact k_contact (+ c_contact) per wheel between the wheelset point and the
      sleeper point at y = +-contact_semi_width; force k (r + z_sleeper - z_wheel);
    * track model B per wheelset: sleeper (mass m_sleeper + 2 m_rail, roll inertia
      i_sleeper_roll + 2 m_rail h^2 with h = support_semi_width, the rails sitting
      above the supports) on one support per side at +-support_semi_width to its
      ballast mass m_ballast (bounce), ballast support to ground;
    * optional FDA at each secondary point, parallel to the secondary suspension:
      frame on the car-body point, plunger z_pi, plunger spring k_pi to the bogie
      point; fluid mass M_f mapped by the car-body point kinematics.

    Outputs: ``floor_front`` / ``floor_centre`` / ``floor_rear`` (car-body centre
    line at x = +a, 0, -a), ``fda_rel_XX`` (z_pi - z_c), ``secondary_XX`` (car-body
    point minus bogie point), ``contact_force_{L,R}{i}`` [N], and every DOF.
    """
    v = vehicle or VehicleParams()
    tr = track or TrackModelParams()
    ct = contact or ContactParams()
    names: list[str] = []
    groups: list[str] = []

    def add(nm, grp):
        names.append(nm); groups.append(grp)
        return len(names) - 1

    i_cb = [add("carbody_z", "carbody bounce"), add("carbody_pitch", "carbody pitch"),
            add("carbody_roll", "carbody roll")]
    i_bg = [[add(f"bogie{j}_z", "bogie bounce"), add(f"bogie{j}_pitch", "bogie pitch"),
             add(f"bogie{j}_roll", "bogie roll")] for j in (1, 2)]
    i_ws = [[add(f"ws{i}_z", "wheelset bounce"), add(f"ws{i}_roll", "wheelset roll")]
            for i in range(1, 5)]
    i_tr = [[add(f"sleeper{i}_z", "sleeper bounce"), add(f"sleeper{i}_roll", "sleeper roll"),
             add(f"ballast{i}_L", "ballast"), add(f"ballast{i}_R", "ballast")]
            for i in range(1, 5)]
    i_pi = [add(f"plunger_{p}", "plunger") for p in SECONDARY_POINTS] if fda is not None else []
    n = len(names)
    n_in = 8
    M = np.zeros((n, n)); C = np.zeros((n, n)); K = np.zeros((n, n)); D = np.zeros((n, n))
    B_u = np.zeros((n, n_in)); B_v = np.zeros((n, n_in))
    grav = np.zeros(n)

    def body_point(idx, x, y):
        """Row g with z_point = g . q for a body with [z, pitch, roll] DOFs."""
        g = np.zeros(n)
        g[idx[0]] = 1.0
        g[idx[1]] = -x        # positive pitch lowers +x
        g[idx[2]] = y         # positive roll lifts +y
        return g

    def beam_point(idx, y):
        """Row for a body with [z, roll] DOFs (wheelset, sleeper)."""
        g = np.zeros(n)
        g[idx[0]] = 1.0
        g[idx[1]] = y
        return g

    def unit(i):
        g = np.zeros(n); g[i] = 1.0
        return g

    def spring(g, k, c):
        K[:] += k * np.outer(g, g)
        C[:] += c * np.outer(g, g)

    # masses
    for idx, m, ip, ir in [(i_cb, v.m_carbody, v.i_carbody_pitch, v.i_carbody_roll)] + \
            [(b, v.m_bogie, v.i_bogie_pitch, v.i_bogie_roll) for b in i_bg]:
        M[idx[0], idx[0]], M[idx[1], idx[1]], M[idx[2], idx[2]] = m, ip, ir
        grav[idx[0]] = -G_ACC * m
    h_rail = tr.support_semi_width
    m_sl = tr.m_sleeper + 2 * tr.m_rail
    i_sl = tr.i_sleeper_roll + 2 * tr.m_rail * h_rail ** 2
    for w, t in zip(i_ws, i_tr):
        M[w[0], w[0]], M[w[1], w[1]] = v.m_wheelset, v.i_wheelset_roll
        M[t[0], t[0]], M[t[1], t[1]] = m_sl, i_sl
        M[t[2], t[2]] = M[t[3], t[3]] = tr.m_ballast
        grav[w[0]] = -G_ACC * v.m_wheelset
        grav[t[0]] = -G_ACC * m_sl
        grav[t[2]] = grav[t[3]] = -G_ACC * tr.m_ballast

    a, bw = v.bogie_semi_distance, v.wheelbase_semi
    ys, yp, yc, yt = (v.secondary_semi_width, v.primary_semi_width, v.contact_semi_width,
                      tr.support_semi_width)
    outputs: dict[str, Output] = {}
    zero_u = np.zeros(n_in)
    # secondary suspension (+ FDAs)
    sec_pts = [(0, a, ys), (0, a, -ys), (1, -a, ys), (1, -a, -ys)]
    for p_idx, (j, x, y) in enumerate(sec_pts):
        g_c = body_point(i_cb, x, y)
        g_b = body_point(i_bg[j], 0.0, y)
        spring(g_c - g_b, v.k_secondary, v.c_secondary)
        tag = SECONDARY_POINTS[p_idx]
        outputs[f"secondary_{tag}"] = Output(g_c - g_b, zero_u.copy())
        if fda is not None:
            e_pi = unit(i_pi[p_idx])
            G = np.vstack([g_c, e_pi])                 # [z_c(point), z_pi]
            M[:] += G.T @ fda.M_total @ G
            K[:] += fda.k_pi * np.outer(e_pi - g_b, e_pi - g_b)
            D[:] += np.outer(e_pi - g_c, e_pi - g_c)
            outputs[f"fda_rel_{tag}"] = Output(e_pi - g_c, zero_u.copy())
    # primary suspension, contact, track
    bogie_of_ws = (0, 0, 1, 1)
    x_ws = v.wheelset_x
    x_rel = (bw, -bw, bw, -bw)
    input_names, input_x, input_side = [], np.zeros(n_in), np.zeros(n_in)
    for i in range(4):
        jb = bogie_of_ws[i]
        w, t = i_ws[i], i_tr[i]
        for side, sgn in (("L", 1.0), ("R", -1.0)):
            g_bp = body_point(i_bg[jb], x_rel[i], sgn * yp)
            g_wp = beam_point(w, sgn * yp)
            spring(g_bp - g_wp, v.k_primary, v.c_primary)
            # contact: wheel point minus sleeper point at the contact y
            k_in = 2 * i + (0 if side == "L" else 1)
            g_q = beam_point(w, sgn * yc) - beam_point(t, sgn * yc)
            spring(g_q, ct.k_contact, ct.c_contact)
            # V = 1/2 k (g_q . q - r)^2 -> Q = -k g_q g_q^T q + k g_q r: +k r on the wheel
            B_u[:, k_in] += ct.k_contact * g_q
            B_v[:, k_in] += ct.c_contact * g_q
            input_names.append(f"r_{side}{i + 1}")
            input_x[k_in], input_side[k_in] = x_ws[i], sgn
            e_u = np.zeros(n_in); e_u[k_in] = 1.0
            outputs[f"contact_force_{side}{i + 1}"] = Output(
                -ct.k_contact * g_q, ct.k_contact * e_u, -ct.c_contact * g_q,
                ct.c_contact * e_u, unit="N")
            # sleeper support to this side's ballast, ballast support to ground
            i_bal = t[2] if side == "L" else t[3]
            spring(beam_point(t, sgn * yt) - unit(i_bal), tr.k_sleeper_support,
                   tr.c_sleeper_support)
            spring(unit(i_bal), tr.k_ballast_support, tr.c_ballast_support)
    for label, x in (("front", a), ("centre", 0.0), ("rear", -a)):
        outputs[f"floor_{label}"] = Output(body_point(i_cb, x, 0.0), zero_u.copy())
    cbp = carbody or CarbodyParams()
    for k, x in enumerate(floor_points(cbp, v)):
        outputs[f"floor_along{k}"] = Output(body_point(i_cb, x, 0.0), zero_u.copy())
    for i, nm in enumerate(names):
        outputs[nm] = Output(unit(i), zero_u.copy())
    sysm = LinearSystem(M, C, K, names, groups, input_names, input_x, input_side,
                        B_u, B_v, np.zeros((n, n_in)), D, c_fda=c_fda, outputs=outputs,
                        gravity=grav, fda=fda, name=v.name)
    if cbp.flexible:
        sysm = add_carbody_modes(sysm, carbody_fe(cbp, v), v)
    return sysm


def add_carbody_modes(sysm: LinearSystem, fe: CarbodyFE,
                      vehicle: VehicleParams | None = None) -> LinearSystem:
    """The full car ``sysm`` (of :func:`full_car`, rigid car body) with the elastic car body.

    Adds one DOF per retained free-free mode of ``fe`` (``carbody_bending1``, ...), after
    the other DOFs: modal mass 1, stiffness omega^2, damping 2 zeta omega, no mass
    coupling with the rigid-body DOFs (free-free modes are mass-orthogonal to them). Each
    car-body point (x, y) then moves by z - x theta + y phi + phi_k(x, y) eta_k, for the
    secondary springs and dampers, the FDAs (fluid inertance, damping pattern, relative
    motion) and the floor outputs (``floor_front/centre/rear``, ``floor_along{k}``).
    """
    v = vehicle or fe.vehicle
    n0, nm = sysm.n, fe.n_modes
    n, n_in = n0 + nm, len(sysm.input_names)

    def pad(A):
        A = np.asarray(A, float)
        out = np.zeros((n, n) if A.ndim == 2 and A.shape[1] == n0 else (n,) + A.shape[1:])
        out[tuple(slice(0, s) for s in A.shape)] = A
        return out

    M, C, K, D = pad(sysm.M), pad(sysm.C), pad(sysm.K), pad(sysm.D_fda)
    Mm, Km, Cm = fe.modal_matrices()
    M[n0:, n0:] += Mm
    K[n0:, n0:] += Km
    C[n0:, n0:] += Cm

    def rigid_point(x, y):
        g = np.zeros(n)
        g[sysm.dof("carbody_z")], g[sysm.dof("carbody_pitch")] = 1.0, -x
        g[sysm.dof("carbody_roll")] = y
        return g

    def elastic(x, y):
        g = np.zeros(n)
        g[n0:] = fe.z_row(x, y)
        return g

    outs = {}
    for nm_, o in sysm.outputs.items():
        q, u, qd, ud, qdd, udd = o.rows(n0, n_in)
        outs[nm_] = Output(pad(q), u, pad(qd), ud, o.unit, pad(qdd), udd)
    a, ys = v.bogie_semi_distance, v.secondary_semi_width
    for tag, (x, y) in zip(SECONDARY_POINTS, ((a, ys), (a, -ys), (-a, ys), (-a, -ys))):
        r = elastic(x, y)
        s_old = outs[f"secondary_{tag}"].q
        s_new = s_old + r
        K += v.k_secondary * (np.outer(s_new, s_new) - np.outer(s_old, s_old))
        C += v.c_secondary * (np.outer(s_new, s_new) - np.outer(s_old, s_old))
        outs[f"secondary_{tag}"].q = s_new
        if sysm.fda is not None:
            e_pi = np.zeros(n)
            e_pi[sysm.dof(f"plunger_{tag}")] = 1.0
            g_old = rigid_point(x, y)
            g_new = g_old + r
            G_old, G_new = np.vstack([g_old, e_pi]), np.vstack([g_new, e_pi])
            M += G_new.T @ sysm.fda.M_total @ G_new - G_old.T @ sysm.fda.M_total @ G_old
            D += np.outer(e_pi - g_new, e_pi - g_new) - np.outer(e_pi - g_old, e_pi - g_old)
            outs[f"fda_rel_{tag}"].q = e_pi - g_new
    floor = {"front": a, "centre": 0.0, "rear": -a}
    floor.update({f"along{k}": x for k, x in enumerate(floor_points(fe.params, v))})
    for label, x in floor.items():
        outs[f"floor_{label}"] = Output(rigid_point(x, 0.0) + elastic(x, 0.0), np.zeros(n_in))
    names = list(sysm.dof_names) + [f"carbody_{m}" for m in fe.names]
    groups = list(sysm.dof_groups) + [f"carbody {md.kind}" for md in fe.modes]
    for i in range(n0, n):
        e = np.zeros(n)
        e[i] = 1.0
        outs[names[i]] = Output(e, np.zeros(n_in))
    grav = None if sysm.gravity is None else pad(sysm.gravity)   # no modal gravity load
    return LinearSystem(M, C, K, names, groups, list(sysm.input_names), sysm.input_x,
                        sysm.input_side, pad(sysm.B_u), pad(sysm.B_v), pad(sysm.B_a), D,
                        sysm.c_fda, outs, grav, sysm.fda, sysm.name + " (flexible car body)")


def static_deflection(sysm: LinearSystem) -> np.ndarray:
    """Static displacement under gravity, K q = gravity [m, rad]."""
    return np.linalg.solve(sysm.K, sysm.gravity)


# ==========================================================================
# modal analysis
# ==========================================================================

@dataclass
class Modes:
    """Result of :func:`modal_analysis` / :func:`damped_modes`.

    Attributes
    ----------
    freq_hz : (m,) array
        Undamped natural frequencies, or damped |lambda| / (2 pi) [Hz].
    shapes : (n, m) array
        Mode shapes (M-normalized for undamped modes).
    labels : list of str
        Dominant DOF group by kinetic energy.
    energy : (m, n_groups) array
        Kinetic-energy share of each group (rows sum to 1).
    groups : list of str
    damping_ratio : (m,) array or None
        -Re(lambda) / |lambda| for damped modes.
    """

    freq_hz: np.ndarray
    shapes: np.ndarray
    labels: list[str]
    energy: np.ndarray
    groups: list[str]
    damping_ratio: np.ndarray | None = None

    def find(self, label: str) -> np.ndarray:
        """Indices of the modes with ``label``."""
        return np.array([i for i, lb in enumerate(self.labels) if lb == label], dtype=int)


def energy_shares(sysm: LinearSystem, shapes: np.ndarray):
    """Kinetic-energy share of each DOF group per mode: Re(conj(phi_i) (M phi)_i).

    Returns (groups, shares (m, n_groups)).
    """
    groups = list(dict.fromkeys(sysm.dof_groups))
    shapes = np.atleast_2d(shapes.T).T
    e_dof = np.real(np.conj(shapes) * (sysm.M @ shapes))          # (n, m)
    share = np.zeros((shapes.shape[1], len(groups)))
    for gi, g in enumerate(groups):
        rows = [i for i, dg in enumerate(sysm.dof_groups) if dg == g]
        share[:, gi] = e_dof[rows].sum(axis=0)
    share /= share.sum(axis=1, keepdims=True)
    return groups, share


def modal_analysis(sysm: LinearSystem) -> Modes:
    """Undamped modes from scipy.linalg.eigh(K, M), classified by kinetic energy."""
    w2, phi = scipy.linalg.eigh(sysm.K, sysm.M)
    groups, share = energy_shares(sysm, phi)
    labels = [groups[k] for k in np.argmax(share, axis=1)]
    return Modes(np.sqrt(np.abs(w2)) * np.sign(w2) / (2 * np.pi), phi, labels, share, groups)


def damped_modes(sysm: LinearSystem, omega_c: float | None = None) -> Modes:
    """Damped modes from the state-space matrix [[0, I], [-M^-1 K, -M^-1 C]].

    Parameters
    ----------
    omega_c : float, optional
        Angular frequency [rad/s] at which a frequency-dependent c_fda is taken
        (required if c_fda is callable).

    Returns
    -------
    Modes
        One entry per complex-conjugate pair (Im > 0) and per real eigenvalue, sorted
        by abs(lambda).
    """
    if callable(sysm.c_fda) and omega_c is None:
        raise ValueError("c_fda depends on omega: give omega_c")
    Cm = sysm.damping(omega_c if omega_c is not None else 0.0)
    n = sysm.n
    Minv = np.linalg.inv(sysm.M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ sysm.K, -Minv @ Cm]])
    lam, vec = np.linalg.eig(A)
    keep = (lam.imag > 1e-9 * np.abs(lam)) | (np.abs(lam.imag) <= 1e-9 * np.abs(lam))
    lam, vec = lam[keep], vec[:n, keep]
    order = np.argsort(np.abs(lam))
    lam, vec = lam[order], vec[:, order]
    groups, share = energy_shares(sysm, vec)
    labels = [groups[k] for k in np.argmax(share, axis=1)]
    return Modes(np.abs(lam) / (2 * np.pi), vec, labels, share, groups,
                 damping_ratio=-lam.real / np.abs(lam))


# ==========================================================================
# frequency response
# ==========================================================================

def frequency_response(sysm: LinearSystem, omega) -> np.ndarray:
    """DOF response per unit input, H[k, :, m] = q(omega_k) for u = e_m.

    Parameters
    ----------
    omega : array of angular frequencies [rad/s]

    Returns
    -------
    (n_omega, n, n_in) complex array [m/m, rad/m].
    """
    return np.linalg.solve(*_dynamic_system(sysm, omega))


def _dynamic_system(sysm: LinearSystem, omega) -> tuple[np.ndarray, np.ndarray]:
    """Dynamic stiffness Z (n_omega, n, n) and input matrix F (n_omega, n, n_in): Z q = F u."""
    w = np.atleast_1d(np.asarray(omega, float))
    cw = _c_value(sysm.c_fda, w)
    jw = 1j * w[:, None, None]
    Z = sysm.K[None] + jw * (sysm.C[None] + cw[:, None, None] * sysm.D_fda[None]) \
        + (jw ** 2) * sysm.M[None]
    F = sysm.B_u[None] + jw * sysm.B_v[None] + (jw ** 2) * sysm.B_a[None]
    return Z, F


class LowRankResponse:
    """:func:`frequency_response` for many constant FDA dampings c, one solve in all.

    The FDA damping matrix is D_fda = P P^T with P of rank r (the number of FDAs: each
    FDA adds one term d d^T). With the dynamic stiffness Z0 at the first damping c0,
    Z(c) = Z0 + (c - c0) j w P P^T, and Woodbury's identity gives, with X = Z0^-1 F and
    Y = Z0^-1 P (solved once),

        Z(c)^-1 F = X - Y (I + dc j w P^T Y)^-1 dc j w P^T X,     dc = c - c0,

    an r x r solve per frequency. Referring to Z0 at a damped c0 (not at c = 0) keeps
    the update well conditioned: the undamped plunger resonance never enters.

    Parameters
    ----------
    sysm : LinearSystem (its ``c_fda`` is not used)
    omega : angular frequencies [rad/s]
    """

    def __init__(self, sysm: LinearSystem, omega):
        self.sysm = sysm
        self.w = np.atleast_1d(np.asarray(omega, float))
        lam, vec = np.linalg.eigh(sysm.D_fda)
        keep = lam > 1e-12 * max(float(np.max(np.abs(lam), initial=0.0)), 1e-300)
        self.P = vec[:, keep] * np.sqrt(lam[keep])
        self.c0 = None

    def _first(self, c0: float) -> np.ndarray:
        w = self.w
        Z, F = _dynamic_system(self.sysm.with_c_fda(float(c0)), w)
        n_in = F.shape[2]
        rhs = np.concatenate([F, np.broadcast_to(self.P, (len(w),) + self.P.shape)], axis=2)
        sol = np.linalg.solve(Z, rhs)
        self.X, self.Y = sol[:, :, :n_in], sol[:, :, n_in:]
        self.PtX = np.einsum("nr,knm->krm", self.P, self.X)
        self.PtY = np.einsum("nr,knm->krm", self.P, self.Y)
        self.c0 = float(c0)
        return self.X

    def __call__(self, c: float) -> np.ndarray:
        """H (n_omega, n, n_in) at the constant FDA damping ``c`` [N s/m]."""
        if self.c0 is None:
            return self._first(c)
        dc = float(c) - self.c0
        if dc == 0.0:
            return self.X
        a = (1j * dc * self.w)[:, None, None]
        r = self.P.shape[1]
        G = np.linalg.solve(np.eye(r)[None] + a * self.PtY, a * self.PtX)
        return self.X - self.Y @ G


_KIND_POWER = {"displacement": 0, "velocity": 1, "acceleration": 2}


def outputs_response(sysm: LinearSystem, omega, outputs: Sequence[str | Output],
                     kind: str = "displacement", H: np.ndarray | None = None) -> np.ndarray:
    """Transfer from each input to several outputs at once, (n_omega, n_out, n_in) complex.

    The same as :func:`output_response` per output, as one batched product with the
    frequency response (``H``: a precomputed :func:`frequency_response`, else computed).
    """
    os_ = [sysm.outputs[o] if isinstance(o, str) else o for o in outputs]
    w = np.atleast_1d(np.asarray(omega, float))
    H = frequency_response(sysm, w) if H is None else H
    rows = [o.rows(sysm.n, len(sysm.input_names)) for o in os_]
    q, u, qd, ud, qdd, udd = (np.array([r[i] for r in rows], float) for i in range(6))
    jw = 1j * w[:, None, None]
    y = (q[None] + jw * qd[None] + jw ** 2 * qdd[None]) @ H \
        + (u[None] + jw * ud[None] + jw ** 2 * udd[None])
    return y * jw ** _KIND_POWER[kind]


def output_response(sysm: LinearSystem, omega, output: str | Output,
                    kind: str = "displacement", H: np.ndarray | None = None) -> np.ndarray:
    """Transfer from each input to one output, (n_omega, n_in) complex.

    ``kind`` multiplies by (j w)^p: "displacement" p=0, "velocity" 1, "acceleration" 2.
    ``H`` can pass a precomputed :func:`frequency_response`.
    """
    return outputs_response(sysm, omega, [output], kind, H)[:, 0, :]


def profile_inputs(sysm: LinearSystem, omega, speed: float, excitation: str = "vertical",
                   half_gauge: float = 0.75) -> np.ndarray:
    """Input vector per unit profile amplitude at the car-body centre, (n_omega, n_in).

    A vertical profile z_v(s) shared by all wheels reaches input m (at x_m) with
    exp(+j w x_m / v). A crosslevel phi(s) [rad] gives +-half_gauge phi on the
    left/right rail (input_side +1 / -1). Quarter cars have input_side 0, so
    they see no crosslevel.
    """
    w = np.atleast_1d(np.asarray(omega, float))
    phase = np.exp(1j * w[:, None] * sysm.input_x[None] / speed)
    if excitation == "vertical":
        return phase
    if excitation == "crosslevel":
        return phase * (half_gauge * sysm.input_side[None])
    raise ValueError(f"excitation must be 'vertical' or 'crosslevel', not {excitation!r}")


def profile_transfer(sysm: LinearSystem, omega, speed: float, outputs: str | Sequence[str],
                     kind: str = "acceleration", excitation: str = "vertical",
                     half_gauge: float = 0.75, H: np.ndarray | None = None) -> np.ndarray:
    """Transfer from a track profile (vertical [m] or crosslevel [rad]) to outputs.

    Includes the wheelbase time delays. Returns (n_omega,) for one output name,
    (n_omega, n_outputs) for a sequence. ``H``: a precomputed :func:`frequency_response`
    on ``omega``.
    """
    single = isinstance(outputs, str)
    names = [outputs] if single else list(outputs)
    w = np.atleast_1d(np.asarray(omega, float))
    u = profile_inputs(sysm, w, speed, excitation, half_gauge)
    out = np.sum(outputs_response(sysm, w, names, kind, H) * u[:, None, :], axis=2)
    return out[:, 0] if single else out


# ==========================================================================
# FDA equivalent damping and quasi-linear harmonic response
# ==========================================================================

def equivalent_damping(fda: FDAParams, omega, amplitude):
    """c_fda = 8 / (3 pi) C_q omega X [N s/m] (Eq. 2.40/2.43).

    Parameters
    ----------
    omega : angular frequency [rad/s]
    amplitude : amplitude X of z_pi - z_c [m]
    """
    return 8.0 / (3.0 * np.pi) * fda.C_q * np.asarray(omega, float) * np.asarray(amplitude, float)


def c_fda_law(fda: FDAParams, amplitude: float) -> Callable[[np.ndarray], np.ndarray]:
    """omega -> c_fda(omega, X) for a fixed amplitude X [m] (the study's Fig. 4.4 model)."""
    return lambda omega: equivalent_damping(fda, omega, amplitude)


@dataclass
class HarmonicResult:
    """Quasi-linear harmonic steady state (:func:`quasi_linear_harmonic`).

    amplitude_rel : X = |z_pi - z_c| [m]; c_fda : [N s/m]; q : complex DOF
    amplitudes [m, rad] (z = Re(q exp(j w t)) for input u = Re(U exp(j w t)));
    outputs : complex amplitudes of the displacement-level outputs.
    """

    omega: float
    amplitude_rel: float
    c_fda: float
    q: np.ndarray
    outputs: dict[str, complex]


def quasi_linear_harmonic(sysm: LinearSystem, omega: float, input_amplitude,
                          rel_output: str = "fda_rel", rtol: float = 1e-10) -> HarmonicResult:
    """Self-consistent harmonic response with c_fda = 8/(3 pi) C_q w X (one FDA).

    Solves X = |H_rel(w; c_fda(w, X))| |U| for X by Brent's method; the
    relative-motion amplitude falls monotonically with damping, so the root is
    unique.

    Parameters
    ----------
    sysm : LinearSystem with ``fda`` set (e.g. :func:`rail_quarter_car_track`)
    omega : excitation angular frequency [rad/s]
    input_amplitude : float or (n_in,) complex
        Amplitude of the rail input u [m] (complex for phased multi-input).
    rel_output : output giving z_pi - z_c
    """
    if sysm.fda is None:
        raise ValueError("the system has no FDA")
    U = np.atleast_1d(np.asarray(input_amplitude, complex))
    if U.size == 1 and len(sysm.input_names) > 1:
        U = U * np.ones(len(sysm.input_names))

    def solve(X):
        s = sysm.with_c_fda(float(equivalent_damping(sysm.fda, omega, X)))
        H = frequency_response(s, [omega])[0]
        return s, H @ U

    o = sysm.outputs[rel_output]

    def g(X):
        _, q = solve(X)
        return X - abs(o.q @ q + o.u @ U)

    # bracket the root: g < 0 for small X (little damping, large motion), g > 0 for
    # large X; c = 0 itself may be singular (undamped resonance), so start at |U|
    lo = hi = max(float(np.max(np.abs(U))), 1e-12)
    if g(hi) < 0:
        while g(hi) < 0:
            lo, hi = hi, hi * 4
    else:
        while g(lo) >= 0 and lo > 1e-30:
            hi, lo = lo, lo / 4
    X = scipy.optimize.brentq(g, lo, hi, xtol=1e-300, rtol=rtol) if g(lo) < 0 else 0.0
    s, q = solve(X)
    jw = 1j * omega
    outs = {}
    for nm, oo in s.outputs.items():
        rq, ru, rqd, rud, rqdd, rudd = oo.rows(s.n, len(s.input_names))
        outs[nm] = complex((rq + jw * rqd + jw ** 2 * rqdd) @ q
                           + (ru + jw * rud + jw ** 2 * rudd) @ U)
    return HarmonicResult(omega, float(X), float(equivalent_damping(sysm.fda, omega, X)), q, outs)


# ==========================================================================
# frequency-domain rms
# ==========================================================================

def rms_from_psd(H_func, psd_func, speed: float, lambda_min: float, lambda_max: float,
                 n: int = 4000) -> np.ndarray | float:
    """rms of an output for a spatial PSD input, by sigma^2 = int |H(w)|^2 S_t(w) dw.

    Convention: ``psd_func(Omega)`` is a ONE-SIDED spatial PSD [m^2/(rad/m)] (or
    rad^2/(rad/m) for crosslevel) with sigma_z^2 = int_0^inf S(Omega) dOmega.
    At speed v the temporal one-sided PSD is S_t(w) = S(w / v) / v [m^2/(rad/s)],
    w = v Omega; the integral runs over the wavelength band
    w in [2 pi v / lambda_max, 2 pi v / lambda_min] on a logarithmic grid of ``n``
    points (trapezoidal rule in Omega).

    Parameters
    ----------
    H_func : callable or sequence of callables
        omega [rad/s] -> transfer (n_omega,) or (n_omega, n_out).
    psd_func : callable or sequence of callables (same length)
        Omega [rad/m] -> S(Omega). Independent inputs (vertical, crosslevel): the
        variances of the pairs add.
    speed : v [m/s]
    lambda_min, lambda_max : wavelength band [m]
    n : grid points

    Returns
    -------
    rms (float, or (n_out,) array).
    """
    if callable(H_func):
        H_func, psd_func = [H_func], [psd_func]
    if len(H_func) != len(psd_func):
        raise ValueError("H_func and psd_func must pair up")
    Om = np.geomspace(2 * np.pi / lambda_max, 2 * np.pi / lambda_min, n)
    w = speed * Om
    var = 0.0
    for h, s in zip(H_func, psd_func):
        Hw = np.asarray(h(w))
        S = np.asarray(s(Om), float)
        integrand = np.abs(Hw) ** 2 * (S if Hw.ndim == 1 else S[:, None])
        var = var + np.trapezoid(integrand, Om, axis=0)   # == int |H|^2 S(w/v)/v dw
    return np.sqrt(var)


def band_variances(sysm: LinearSystem, outputs: dict, psds: dict, speed: float,
                   lambda_min: float, lambda_max: float, n: int = 4000,
                   half_gauge: float = 0.75, H: np.ndarray | None = None) -> dict:
    """Variances of outputs of several kinds under independent profile excitations.

    :func:`rms_from_psd` for many outputs at once: one frequency response on its grid
    (``n`` log-spaced wavenumbers of the band, trapezoidal rule), shared by every output
    and excitation.

    Parameters
    ----------
    outputs : dict name -> kind ("displacement", "velocity", "acceleration")
    psds : dict excitation ("vertical", "crosslevel") -> one-sided spatial PSD callable
        (or None: that excitation is left out)
    H : a precomputed :func:`frequency_response` on that grid (w = speed * Omega)

    Returns
    -------
    dict excitation -> (n_out,) variances, in the order of ``outputs``.
    """
    Om = np.geomspace(2 * np.pi / lambda_max, 2 * np.pi / lambda_min, n)
    w = speed * Om
    H = frequency_response(sysm, w) if H is None else H
    names = list(outputs)
    Y = np.empty((len(w), len(names), len(sysm.input_names)), complex)
    for kind in set(outputs.values()):
        idx = [i for i, nm in enumerate(names) if outputs[nm] == kind]
        Y[:, idx, :] = outputs_response(sysm, w, [names[i] for i in idx], kind, H)
    out = {}
    for e, psd in psds.items():
        if psd is None:
            continue
        h = np.sum(Y * profile_inputs(sysm, w, speed, e, half_gauge)[:, None, :], axis=2)
        S = np.asarray(psd(Om), float)
        out[e] = np.trapezoid(np.abs(h) ** 2 * S[:, None], Om, axis=0)
    return out


def fullcar_floor_rms(sysm: LinearSystem, psd_vertical, psd_crosslevel, speed: float,
                      lambda_min: float, lambda_max: float, n: int = 4000,
                      outputs: Sequence[str] = ("floor_front", "floor_centre", "floor_rear"),
                      kind: str = "acceleration", half_gauge: float = 0.75,
                      H: np.ndarray | None = None) -> dict:
    """Frequency-domain rms of floor outputs for vertical + crosslevel irregularities.

    Returns {output: {"vertical": rms, "crosslevel": rms, "total": rms}} in m/s^2
    (for kind="acceleration"). ``H`` as in :func:`band_variances`.
    """
    var = band_variances(sysm, {nm: kind for nm in outputs},
                         {"vertical": psd_vertical, "crosslevel": psd_crosslevel}, speed,
                         lambda_min, lambda_max, n, half_gauge, H)
    rv = np.sqrt(var["vertical"])
    rc = np.sqrt(var["crosslevel"]) if "crosslevel" in var else np.zeros(len(outputs))
    return {nm: {"vertical": float(rv[k]), "crosslevel": float(rc[k]),
                 "total": float(math.hypot(rv[k], rc[k]))} for k, nm in enumerate(outputs)}


def fullcar_quasi_linear(vehicle: VehicleParams | None, fda: FDAParams, psd_vertical,
                         psd_crosslevel, speed: float, lambda_min: float,
                         lambda_max: float, *, law: str = "harmonic",
                         peak_factor: float = math.sqrt(2.0), n: int = 2000,
                         track: TrackModelParams | None = None,
                         contact: ContactParams | None = None, rtol: float = 1e-6,
                         carbody: CarbodyParams | None = None, solver: str = "direct") -> dict:
    """Quasi-linear full car with four FDAs under random irregularities.

    One equivalent damping is shared by the four FDAs, found self-consistently
    (Brent) from the quadratic mean over the four points of the relative motion:

    * ``law="harmonic"`` (the study's Eq. 2.43): c(w) = 8/(3 pi) C_q w X with
      X = peak_factor * sigma_rel (sqrt(2): the amplitude of a sine of equal rms);
    * ``law="gaussian"`` (statistical linearization of C_q v|v| for a Gaussian
      v_rel): c = sqrt(8/pi) C_q sigma_vrel, constant in w.

    Returns
    -------
    dict with ``sigma_rel`` [m], ``sigma_vrel`` [m/s], ``c_fda`` (float, or the
    law's value at 1 rad/s for "harmonic") [N s/m], ``amplitude`` X [m] (harmonic),
    ``floor`` = :func:`fullcar_floor_rms` result [m/s^2], ``system``,
    ``frequency_response`` (its :func:`frequency_response` on the grid of ``n``
    wavenumbers, for :func:`band_variances`). ``rtol`` is the relative tolerance of the
    fixed point; ``carbody`` as in :func:`full_car`.

    ``solver``: "direct" solves the dynamic stiffness at every damping value the fixed
    point tries; "low-rank" (constant-in-w laws only) solves it once, at the first
    value, and updates it for the others exactly (Woodbury: the FDA damping matrix has
    the rank of the number of FDAs, :class:`LowRankResponse`), several times faster;
    the two agree to round-off (tests/test_linear_lowrank.py).
    """
    if solver not in ("direct", "low-rank"):
        raise ValueError(f"solver must be 'direct' or 'low-rank', not {solver!r}")
    if solver == "low-rank" and law != "gaussian":
        raise ValueError("solver='low-rank' needs a damping constant in w (law='gaussian')")
    base = full_car(vehicle, track, contact, fda, carbody=carbody)
    rel = [f"fda_rel_{p}" for p in SECONDARY_POINTS]
    Om = np.geomspace(2 * np.pi / lambda_max, 2 * np.pi / lambda_min, n)
    w = speed * Om
    S = {"vertical": np.asarray(psd_vertical(Om), float),
         "crosslevel": np.asarray(psd_crosslevel(Om), float)}
    U = {e: profile_inputs(base, w, speed, e) for e in S}
    response = LowRankResponse(base, w) if solver == "low-rank" else None

    def stats(c):
        # one solve per damping value, reused for both kinds and excitations (this is
        # rms_from_psd's integral written out on the same grid)
        s = base.with_c_fda(c)
        H = frequency_response(s, w) if response is None else response(c)
        Y = outputs_response(s, w, rel, "displacement", H)          # (n_w, 4, n_in)
        var = {"displacement": np.zeros(len(rel)), "velocity": np.zeros(len(rel))}
        for e in S:
            h = np.sum(Y * U[e][:, None, :], axis=2)
            for kind, p in (("displacement", 0), ("velocity", 1)):
                hk = h * (1j * w[:, None]) ** p
                var[kind] += np.trapezoid(np.abs(hk) ** 2 * S[e][:, None], Om, axis=0)
        out = {kind: float(np.sqrt(np.mean(v))) for kind, v in var.items()}
        return s, out, H

    memo: dict = {}
    if law == "harmonic":
        c_of = lambda X: c_fda_law(fda, X)  # noqa: E731

        def g(X):
            if X not in memo:
                memo[X] = X - peak_factor * stats(c_of(X))[1]["displacement"]
            return memo[X]
    elif law == "gaussian":
        c_of = lambda sv: math.sqrt(8 / math.pi) * fda.C_q * sv  # noqa: E731

        def g(sv):
            if sv not in memo:
                memo[sv] = sv - stats(c_of(sv))[1]["velocity"]
            return memo[sv]
    else:
        raise ValueError(f"law must be 'harmonic' or 'gaussian', not {law!r}")
    # g(p) = p - out(p) rises with p (more damping, less relative motion), so one
    # evaluation at a guess brackets the root: it lies between p0 and out(p0)
    p0 = 1e-2 if law == "gaussian" else 5e-3
    g0 = g(p0)
    if g0 == 0.0:
        p = p0
    else:
        p1 = p0 - g0                     # = out(p0)
        lo, hi = (p0, p1) if g0 < 0 else (p1, p0)
        lo = max(lo, 1e-12)
        while g(hi) < 0:                 # out() at the bound can only move it outward
            lo, hi = hi, hi * 4
        while g(lo) > 0 and lo > 1e-12:
            lo /= 4
        p = scipy.optimize.brentq(g, lo, hi, rtol=rtol)
    c = c_of(p)
    s, st, H = stats(c)
    # the floor on the same grid, with the same frequency response
    floor = fullcar_floor_rms(s, psd_vertical, psd_crosslevel, speed, lambda_min, lambda_max, n,
                              H=H)
    return {"sigma_rel": st["displacement"], "sigma_vrel": st["velocity"],
            "amplitude": p if law == "harmonic" else math.sqrt(2) * st["displacement"],
            "c_fda": float(_c_value(c, 1.0)) if law == "harmonic" else float(c),
            "floor": floor, "system": s, "frequency_response": H}


# ==========================================================================
# time domain: the exact zero-order-hold discretization
# ==========================================================================

def state_space(sysm: LinearSystem, c_fda: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """x' = A x + B u with x = [q, q'] for a system without input-rate terms.

    Raises ValueError if the system has velocity or acceleration input terms
    (B_v, B_a; contact damping), which this form does not carry.
    """
    if np.any(sysm.B_v) or np.any(sysm.B_a):
        raise ValueError("state_space needs B_v = B_a = 0 (no contact damping)")
    n = sysm.n
    C = sysm.damping(0.0) if c_fda is None else sysm.C + c_fda * sysm.D_fda
    minv = np.linalg.inv(sysm.M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-minv @ sysm.K, -minv @ C]])
    B = np.vstack([np.zeros((n, sysm.B_u.shape[1])), minv @ sysm.B_u])
    return A, B


def zoh(A: np.ndarray, B: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact discretization for inputs held over each step: x_{k+1} = Ad x_k + Bd u_k."""
    n, m = B.shape
    big = np.zeros((n + m, n + m))
    big[:n, :n], big[:n, n:] = A, B
    E = scipy.linalg.expm(big * h)
    return E[:n, :n], E[:n, n:]
