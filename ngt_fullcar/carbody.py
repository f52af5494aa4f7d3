"""The flexible car body: a uniform free-free beam as a lumped-mass finite-element model.

The elastic car body (``CarbodyParams(model="flexible")``) is a uniform Euler-Bernoulli
beam over the car-body length L with the rigid body's mass m, pitch inertia and roll
inertia. It is discretized here, in plain numpy, and both car models use the result:
the Exudyn model (``ngt_fullcar.model.carbody_ffrf``, an ``ObjectFFRFreducedOrder``)
and the linear reference (``ngt_fullcar.linear.full_car_flexible``).

The mesh
--------
* **stations** x_i along the car, symmetric about the centre, at most
  ``element_length`` apart, with a station at every point that is needed: the ends,
  the centre, the secondary-suspension points x = +-a and the floor points;
* **bending**: Hermite (cubic) beam elements with deflection w and slope per station;
  the slopes carry no mass and are condensed out statically, so the model has one
  vertical coordinate per station. Masses are lumped on the stations (tributary
  length times mu), with a small quadratic correction that makes the discrete pitch
  inertia sum m_i x_i^2 equal the beam's m L^2 / 12 exactly (the plain trapezoidal
  lumping is 0.1 % too large);
* **torsion**: linear elements (GJ) on the twist angle per station, the roll inertia
  lumped on the stations in proportion to their masses;
* the masses of a station sit on two mesh nodes at (x_i, +-r, 0) with
  r = sqrt(I_roll / m), so that the mesh reproduces the total mass, the centre of mass,
  the pitch inertia and the roll inertia of the rigid car body (the yaw inertia is
  held). A vertical bending deflection moves both nodes of a station by w_i, a twist
  psi_i moves them by +-r psi_i; any other point (x_i, y) of the cross-section moves by
  w_i + y psi_i (the cross-section stays plane and rigid).

The modes are the discrete free-free modes (the rigid-body modes removed), mass
normalized: modal mass 1, modal stiffness omega_k^2, modal damping 2 zeta omega_k.
Free-free modes are mass-orthogonal to the rigid-body motions, so the reference frame
stays at the centre of mass with the mean-axis orientation: the rigid-body and modal
coordinates are not coupled in the mass matrix (to first order).
"""

from __future__ import annotations

import copy
import functools
import math
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from .constants import G_ACC
from .parameters import CarbodyParams, VehicleParams

#: (beta L) of the first two free-free bending modes: roots of cos(x) cosh(x) = 1
BETA_L = (4.730040744862704, 7.853204624095838)
#: nodes of the first two free-free bending modes, x / L from one end (analytic)
BENDING_NODES = ((0.2241, 0.7759), (0.1321, 0.5, 0.8679))


def bending_stiffness(cb: CarbodyParams, v: VehicleParams) -> float:
    """EI [N m^2] from the first free-free bending frequency: f1 = (beta L)^2/(2 pi L^2) sqrt(EI/mu)."""
    L = v.carbody_length
    mu = v.m_carbody / L
    return mu * (2 * math.pi * cb.bending_hz * L ** 2 / BETA_L[0] ** 2) ** 2


def torsion_stiffness(cb: CarbodyParams, v: VehicleParams) -> float:
    """GJ [N m^2/rad] from the first free-free torsion frequency: f_t = sqrt(GJ / j) / (2 L)."""
    L = v.carbody_length
    j = v.i_carbody_roll / L
    return j * (2 * L * cb.torsion_hz) ** 2


def analytic_bending_hz(cb: CarbodyParams, v: VehicleParams) -> tuple[float, float]:
    """The first two free-free bending frequencies of the uniform beam [Hz]."""
    L = v.carbody_length
    ei, mu = bending_stiffness(cb, v), v.m_carbody / L
    return tuple(bl ** 2 / (2 * math.pi * L ** 2) * math.sqrt(ei / mu) for bl in BETA_L)


def floor_points(cb: CarbodyParams, v: VehicleParams) -> np.ndarray:
    """x of the floor points along the car [m], evenly from -L/2 to +L/2 (rear to front)."""
    return np.linspace(-v.carbody_length / 2, v.carbody_length / 2, cb.n_floor_points)


def stations(L: float, required, max_element: float, merge: float = 0.02) -> np.ndarray:
    """Symmetric station positions over [-L/2, L/2] containing ``required`` (and 0, +-L/2).

    Required points closer than ``merge`` [m] to another are merged (the later one
    snaps to the earlier); the gaps are split evenly to at most ``max_element``.

    Parameters
    ----------
    L : float
        The car body's length [m].
    required : iterable of float
        Positions x [m] that must be stations (only their distance from the centre counts).
    max_element : float
        The longest element between two stations [m].
    merge : float
        Required points closer than this to the previous one are merged [m].
    """
    half = L / 2
    req = sorted({round(abs(float(x)), 9) for x in required} | {0.0, half})
    pts = []
    for x in req:
        if x > half + 1e-9:
            raise ValueError(f"point x = {x} lies outside the car body (L/2 = {half})")
        if not pts or x - pts[-1] > merge:
            pts.append(min(x, half))
    pos = [pts[0]]
    for x0, x1 in zip(pts[:-1], pts[1:]):
        n = max(1, math.ceil((x1 - x0) / max_element - 1e-9))
        pos += list(x0 + (x1 - x0) * np.arange(1, n + 1) / n)
    pos = np.array(pos)
    return np.concatenate([-pos[:0:-1], pos])


def _lumped_masses(x: np.ndarray, m: float, i_pitch: float) -> np.ndarray:
    """Station masses: tributary lengths, corrected so that sum m_i = m, sum m_i x_i^2 = i_pitch."""
    trib = np.zeros_like(x)
    h = np.diff(x)
    trib[:-1] += h / 2
    trib[1:] += h / 2
    s = (x / (x[-1] - x[0])) ** 2
    # m_i = trib_i (alpha + beta s_i): two linear conditions
    A = np.array([[trib.sum(), (trib * s).sum()],
                  [(trib * x ** 2).sum(), (trib * s * x ** 2).sum()]])
    alpha, beta = np.linalg.solve(A, [m, i_pitch])
    return trib * (alpha + beta * s)


def _beam_stiffness(x: np.ndarray, ei: float):
    """Hermite beam stiffness over [w_0, th_0, w_1, th_1, ...]; returns (K_ww condensed, R)

    with the slopes th = R w of the static condensation."""
    n = len(x)
    K = np.zeros((2 * n, 2 * n))
    for e in range(n - 1):
        h = x[e + 1] - x[e]
        k = ei / h ** 3 * np.array([[12, 6 * h, -12, 6 * h],
                                    [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                                    [-12, -6 * h, 12, -6 * h],
                                    [6 * h, 2 * h * h, -6 * h, 4 * h * h]])
        idx = [2 * e, 2 * e + 1, 2 * e + 2, 2 * e + 3]
        K[np.ix_(idx, idx)] += k
    w, th = np.arange(0, 2 * n, 2), np.arange(1, 2 * n, 2)
    kbb = K[np.ix_(th, th)]
    R = -np.linalg.solve(kbb, K[np.ix_(th, w)])
    kc = K[np.ix_(w, w)] + K[np.ix_(w, th)] @ R
    return 0.5 * (kc + kc.T), R


def _torsion_stiffness(x: np.ndarray, gj: float) -> np.ndarray:
    n = len(x)
    K = np.zeros((n, n))
    for e in range(n - 1):
        k = gj / (x[e + 1] - x[e])
        K[e:e + 2, e:e + 2] += k * np.array([[1, -1], [-1, 1]])
    return K


def _free_free(vec: np.ndarray, mass: np.ndarray, rigid) -> np.ndarray:
    """``vec`` made exactly mass-orthogonal to the rigid-body shapes, mass normalized.

    The eigen solver returns the elastic modes orthogonal to its own rigid-body vectors,
    whose eigenvalue 0 it resolves only to round-off of the large stiffness (1e-8 of
    the mode); gravity would then load the modes and the car would not start at rest.
    """
    for r in rigid:
        vec = vec - (mass * r * vec).sum() / (mass * r * r).sum() * r
    return vec / math.sqrt((mass * vec * vec).sum())


@dataclass
class Mode:
    """One elastic mode: ``kind`` "bending" or "torsion", ``order`` 1, 2, ...

    ``shape`` per station: vertical deflection (bending) or twist angle (torsion) per unit
    modal coordinate (mass normalized); ``slope`` the bending slope per station.
    """

    kind: str
    order: int
    omega: float
    shape: np.ndarray
    slope: np.ndarray | None = None

    @property
    def freq_hz(self) -> float:
        return self.omega / (2 * math.pi)

    @property
    def name(self) -> str:
        return f"{self.kind}{self.order}"


@dataclass
class CarbodyFE:
    """The finite-element car body and its retained free-free modes (see the module doc).

    Attributes
    ----------
    x : (n_s,) station positions [m], rear (-L/2) to front (+L/2)
    mass : (n_s,) station masses [kg]
    r : lateral offset of the two mass nodes of a station [m]
    ei, gj : bending [N m^2] and torsion [N m^2/rad] stiffness
    modes : the retained modes, first bending first (then second bending, torsion)
    all_bending_hz, all_torsion_hz : every discrete free-free elastic frequency [Hz]
    """

    params: CarbodyParams
    vehicle: VehicleParams
    x: np.ndarray
    mass: np.ndarray
    r: float
    ei: float
    gj: float
    modes: list = field(default_factory=list)
    all_bending_hz: np.ndarray | None = None
    all_torsion_hz: np.ndarray | None = None
    bending_matrices: tuple | None = None      # (K_ww, M_ww, R) over the station deflections

    @property
    def n_modes(self) -> int:
        return len(self.modes)

    @property
    def omega(self) -> np.ndarray:
        return np.array([md.omega for md in self.modes])

    @property
    def freq_hz(self) -> np.ndarray:
        return self.omega / (2 * math.pi)

    @property
    def names(self) -> list[str]:
        return [md.name for md in self.modes]

    def modal_matrices(self):
        """(M, K, D) of the modal coordinates: I, diag(omega^2), diag(2 zeta omega)."""
        w = self.omega
        return (np.eye(len(w)), np.diag(w ** 2), np.diag(2 * self.params.damping_ratio * w))

    def station(self, x: float) -> int:
        """Index of the station at ``x`` (raises if there is none within 1 mm)."""
        i = int(np.argmin(np.abs(self.x - x)))
        if abs(self.x[i] - x) > 1e-3:
            raise ValueError(f"no station at x = {x} m (nearest {self.x[i]:.4f} m)")
        return i

    def z_row(self, x: float, y: float) -> np.ndarray:
        """Vertical displacement of the car-body point (x, y) per unit modal coordinate (n_modes,)."""
        i = self.station(x)
        return np.array([md.shape[i] if md.kind == "bending" else y * md.shape[i]
                         for md in self.modes])

    def deflection(self, xs, mode: Mode) -> np.ndarray:
        """Bending deflection at any x (cubic Hermite interpolation of the FE solution)."""
        xs = np.atleast_1d(np.asarray(xs, float))
        e = np.clip(np.searchsorted(self.x, xs) - 1, 0, len(self.x) - 2)
        h = self.x[e + 1] - self.x[e]
        s = (xs - self.x[e]) / h
        h1, h2 = 1 - 3 * s ** 2 + 2 * s ** 3, h * (s - 2 * s ** 2 + s ** 3)
        h3, h4 = 3 * s ** 2 - 2 * s ** 3, h * (-s ** 2 + s ** 3)
        return (h1 * mode.shape[e] + h2 * mode.slope[e] + h3 * mode.shape[e + 1]
                + h4 * mode.slope[e + 1])

    def nodes_of(self, mode: Mode) -> np.ndarray:
        """Zero crossings of a bending mode, x / L from the rear end (root finding on the Hermite shape)."""
        L = self.vehicle.carbody_length
        xs = np.linspace(self.x[0], self.x[-1], 20001)
        z = self.deflection(xs, mode)
        out = []
        for k in np.where(np.sign(z[:-1]) * np.sign(z[1:]) < 0)[0]:
            a, b = xs[k], xs[k + 1]
            for _ in range(60):   # bisection
                c = 0.5 * (a + b)
                if np.sign(self.deflection(c, mode)[0]) == np.sign(self.deflection(a, mode)[0]):
                    a = c
                else:
                    b = c
            out.append((0.5 * (a + b) - self.x[0]) / L)
        return np.array(out)

    def static_modal_coordinates(self) -> np.ndarray:
        """Modal coordinates of the static sag on the four secondary springs (n_modes,).

        Gravity is distributed like the mass, so its modal force is zero (free-free modes
        are mass-orthogonal to a rigid translation); the four spring forces m g / 4 at
        (+-a, +-b_s) are not: eta_k = sum_p phi_k(p) F_p / omega_k^2.
        """
        v = self.vehicle
        a, bs = v.bogie_semi_distance, v.secondary_semi_width
        f = np.zeros(self.n_modes)
        for x in (a, -a):
            for y in (bs, -bs):
                f += self.z_row(x, y) * v.m_carbody * G_ACC / 4
        return f / self.omega ** 2

    def describe(self) -> dict:
        """The summary entry: model, free-free modes, damping, the mesh."""
        return {"model": self.params.model, "free_modes_hz": [float(f) for f in self.freq_hz],
                "mode_names": self.names, "damping_ratio": self.params.damping_ratio,
                "bending_stiffness_N_m2": self.ei, "torsion_stiffness_N_m2": self.gj,
                "stations": int(len(self.x)),
                "static_sag_centre_m": float(self.static_sag(0.0))}

    def static_sag(self, x: float) -> float:
        """Static elastic deflection at a station x on the centre line [m] (negative: down)."""
        return float(self.z_row(x, 0.0) @ self.static_modal_coordinates())


def carbody_fe(cb: CarbodyParams, v: VehicleParams, extra_points=()) -> CarbodyFE:
    """The FE car body of ``cb`` on the vehicle ``v``, with stations at the points it needs.

    ``extra_points`` adds stations (x [m]). The retained modes: the first bending mode;
    the second with ``cb.second_bending``; the first torsion mode with ``cb.torsion``; the
    first bending mode comes first, the others follow by frequency.

    The eigen analysis takes ~0.1 s and the optimization asks for the same car bodies
    hundreds of times, so the last few are kept (parameters are frozen, hence hashable);
    each call returns its own copy, which the caller may change.

    Parameters
    ----------
    cb : CarbodyParams
        The car body's stiffness, modes and discretization.
    v : VehicleParams
        The vehicle: car-body length, mass, inertias and bogie positions.
    extra_points : iterable of float
        Further station positions x [m] along the car.
    """
    return copy.deepcopy(_carbody_fe(cb, v, tuple(float(x) for x in extra_points)))


@functools.lru_cache(maxsize=8)
def _carbody_fe(cb: CarbodyParams, v: VehicleParams, extra_points: tuple) -> CarbodyFE:
    L, m = v.carbody_length, v.m_carbody
    required = [v.bogie_semi_distance, 0.0, L / 2, *floor_points(cb, v), *extra_points]
    x = stations(L, required, cb.element_length)
    mass = _lumped_masses(x, m, v.i_carbody_pitch)
    r = math.sqrt(v.i_carbody_roll / m)
    ei, gj = bending_stiffness(cb, v), torsion_stiffness(cb, v)
    kb, R = _beam_stiffness(x, ei)
    w2, phi = scipy.linalg.eigh(kb, np.diag(mass))
    bend = [(math.sqrt(max(w2[k], 0.0)), _free_free(phi[:, k], mass, (np.ones_like(x), x)))
            for k in range(2, len(w2))]
    kt = _torsion_stiffness(x, gj)
    jt = mass * r ** 2
    w2t, psi = scipy.linalg.eigh(kt, np.diag(jt))
    tors = [(math.sqrt(max(w2t[k], 0.0)), _free_free(psi[:, k], jt, (np.ones_like(x),)))
            for k in range(1, len(w2t))]
    fe = CarbodyFE(cb, v, x, mass, r, ei, gj,
                   all_bending_hz=np.array([w for w, _ in bend]) / (2 * math.pi),
                   all_torsion_hz=np.array([w for w, _ in tors]) / (2 * math.pi),
                   bending_matrices=(kb, np.diag(mass), R))
    centre, front = int(np.argmin(np.abs(x))), len(x) - 1

    def signed(vec, ref):
        return vec if vec[ref] >= 0 else -vec

    # sign convention: bending 1 up at the centre, bending 2 and torsion up / left at the front;
    # order: the first bending mode, then the others by frequency
    wanted = [("bending", 1)] + sorted(
        ([("bending", 2)] if cb.second_bending else []) + ([("torsion", 1)] if cb.torsion else []),
        key=lambda m: bend[1][0] if m[0] == "bending" else tors[0][0])
    for kind, order in wanted:
        if kind == "bending":
            om, vec = bend[order - 1]
            vec = signed(vec, centre if order == 1 else front)
            fe.modes.append(Mode(kind, order, om, vec, R @ vec))
        else:
            om, vec = tors[order - 1]
            fe.modes.append(Mode(kind, order, om, signed(vec, front)))
    return fe
