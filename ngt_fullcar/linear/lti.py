"""LTI machinery: the linear system, its modes, frequency responses and discretization.

A ``LinearSystem`` is ``M q'' + (C + c_fda(w) D_fda) q' + K q = (B_u + j w B_v -
w^2 B_a) u`` for the rail inputs u, with named outputs. The assemblies of
``ngt_fullcar.linear.assembly`` make them; ``ngt_fullcar.linear.spectral`` turns
them into rms values under track spectra.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Callable, Sequence

import numpy as np
import scipy.linalg

from ..fda import FDAParams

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
    terms (e.g. an inertia force). ``output_response`` then multiplies by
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
    #: the kind of each input: "z" a rail height [m], "y" a lateral track position [m]
    #: (None: all heights)
    input_kind: np.ndarray | None = None

    def kind_mask(self, kind: str) -> np.ndarray:
        """1.0 for the inputs of ``kind`` ("z" or "y"), else 0.0."""
        n_in = len(self.input_names)
        kinds = self.input_kind if self.input_kind is not None else np.array(["z"] * n_in)
        return (np.asarray(kinds) == kind).astype(float)

    @classmethod
    def from_matrices(cls, M, C, K, B_u, B_v=None, dof_names=None, D_fda=None,
                      c_fda: CFda = 0.0, name: str = "") -> "LinearSystem":
        """A system from plain matrices (inputs at x = 0; one Output per DOF).

        Parameters
        ----------
        M, C, K : (n, n) array-like
            Mass, damping and stiffness matrices (SI).
        B_u : (n,) or (n, n_in) array-like
            Generalized force per input.
        B_v : array-like, optional
            The same shape, per input velocity (default zero).
        dof_names : list of str, optional
            The DOF names, also the DOF groups and output names (default ``q0``, ``q1``, ...).
        D_fda : (n, n) array-like, optional
            Unit damping pattern of the FDAs (default zero).
        c_fda : float or callable
            The FDAs' linear damping [N s/m], constant or a function of omega [rad/s].
        name : str
            The system's name.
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

def eliminate_dof(sysm: LinearSystem, dof: str, master: str, input_index: int,
                  coeff: float = 1.0) -> LinearSystem:
    """Remove a DOF by the rigid constraint z_dof = z_master + coeff * u[input_index].

    With x = T q + e u: M_r = T^T M T (also C, K, D_fda), and the input terms
    T^T [(B_u - K e) + j w (B_v - C e) - w^2 (B_a - M e)].

    Parameters
    ----------
    sysm : LinearSystem
        The system (the FDA must not act on ``dof``).
    dof : str
        The DOF removed (also its output).
    master : str
        The DOF it follows.
    input_index : int
        The index of the input u in the constraint.
    coeff : float
        The factor of that input.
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

def static_deflection(sysm: LinearSystem) -> np.ndarray:
    """Static displacement under gravity, K q = gravity [m, rad]."""
    return np.linalg.solve(sysm.K, sysm.gravity)

# ==========================================================================
# modal analysis
# ==========================================================================

@dataclass
class Modes:
    """Result of ``modal_analysis`` / ``damped_modes``.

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
    """``frequency_response`` for many constant FDA dampings c, one solve in all.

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

    The same as ``output_response`` per output, as one batched product with the
    frequency response.

    Parameters
    ----------
    sysm : LinearSystem
        The system.
    omega : array-like
        Angular frequencies [rad/s].
    outputs : sequence of str or Output
        Names of outputs of ``sysm``, or ``Output`` rows.
    kind : str
        "displacement", "velocity" or "acceleration": multiplies by (j w)^0, ^1 or ^2.
    H : array, optional
        A precomputed ``frequency_response`` on ``omega`` (None: computed).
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

    Parameters
    ----------
    sysm : LinearSystem
        The system.
    omega : array-like
        Angular frequencies [rad/s].
    output : str or Output
        The name of an output of ``sysm``, or an ``Output``.
    kind : str
        Multiplies by (j w)^p: "displacement" p=0, "velocity" 1, "acceleration" 2.
    H : array, optional
        A precomputed ``frequency_response`` on ``omega`` (None: computed).
    """
    return outputs_response(sysm, omega, [output], kind, H)[:, 0, :]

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
    """Exact discretization for inputs held over each step: x_{k+1} = Ad x_k + Bd u_k.

    Parameters
    ----------
    A : (n, n) array
        The continuous state matrix.
    B : (n, m) array
        The continuous input matrix.
    h : float
        The time step [s].
    """
    n, m = B.shape
    big = np.zeros((n + m, n + m))
    big[:n, :n], big[:n, n:] = A, B
    E = scipy.linalg.expm(big * h)
    return E[:n, :n], E[:n, n:]

