"""Hunting stability of the car in 3-D from the eigenvalues of its linear model.

The linear model (``ngt_fullcar.linear.assemble`` of the 3-D description) depends on
the speed through the creep forces (damping f/v). At each speed its eigenvalues are
those of the state matrix; the car is stable while every real part is negative. The
**linear critical speed** is the lowest speed where the least-damped eigenvalue crosses
into the right half-plane; a car may also restabilise (a car-body instability at low
conicity ends before the bogie hunts), so every crossing is found: the
``unstable_ranges``.

The mode at a crossing is named by the body group with the largest share of its
kinetic energy (wheelset, bogie or car body).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
from scipy.optimize import brentq

from .constants import KMH
from .linear import LinearSystem, assemble, energy_shares
from .vehicle import Vehicle

#: eigenvalues whose imaginary part is above this [rad/s] are left out (the stiff contact
#: and track modes, 200 Hz and more, are always damped and have nothing to do with hunting)
MAX_OMEGA = 2 * math.pi * 60.0


def state_matrix(sysm: LinearSystem) -> np.ndarray:
    """A of x' = A x, x = [q, q'] (no FDA damping law: its constant part)."""
    n = sysm.n
    C = sysm.damping(0.0)
    Minv = np.linalg.inv(sysm.M)
    return np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ sysm.K, -Minv @ C]])


@dataclass
class Eigen:
    """The eigenvalues of the car at one speed (below ``MAX_OMEGA``), least damped first."""

    speed: float
    lam: np.ndarray
    shapes: np.ndarray
    labels: list
    groups: list
    energy: np.ndarray

    @property
    def max_real(self) -> float:
        return float(self.lam.real.max())


def _kept(lam: np.ndarray) -> np.ndarray:
    """The eigenvalues a stability analysis looks at: one of each conjugate pair (and the
    real ones), below :data:`MAX_OMEGA`."""
    return (lam.imag >= -1e-9) & (np.abs(lam.imag) < MAX_OMEGA)


def max_real_part(veh: Vehicle, speed: float) -> float:
    """The largest real part of ``eigen``'s eigenvalues at ``speed`` [m/s], without the
    mode shapes (eigenvalues only: what a search over designs needs).

    Parameters
    ----------
    veh : Vehicle
        A description of the car in 3-D.
    speed : float
        [m/s], > 0.
    """
    lam = scipy.linalg.eigvals(state_matrix(assemble(veh, speed=speed)))
    return float(lam[_kept(lam)].real.max())


def eigen(veh: Vehicle, speed: float) -> Eigen:
    """The car's eigenvalues at ``speed`` [m/s] (oscillating and real, up to 60 Hz).

    Parameters
    ----------
    veh : Vehicle
        A description of the car in 3-D (``ngt_fullcar.vehicle.describe``).
    speed : float
        [m/s], > 0.
    """
    sysm = assemble(veh, speed=speed)
    lam, vec = scipy.linalg.eig(state_matrix(sysm))
    keep = _kept(lam)
    lam, vec = lam[keep], vec[:sysm.n, keep]
    order = np.argsort(-lam.real)
    lam, vec = lam[order], vec[:, order]
    groups, share = energy_shares(_body_groups(sysm), vec)
    labels = [groups[k] for k in np.argmax(share, axis=1)]
    return Eigen(speed, lam, vec, labels, groups, share)


class _Grouped:
    """A LinearSystem view whose DOF groups are the bodies' kinds (wheelset, bogie, car body)."""

    def __init__(self, sysm: LinearSystem):
        self.M = sysm.M
        self.dof_groups = [g.split(" ")[0] if g.split(" ")[0] in ("carbody", "bogie", "wheelset")
                           else "track" for g in sysm.dof_groups]


def _body_groups(sysm):
    return _Grouped(sysm)


def mode_kind(e: Eigen, k: int = 0) -> str:
    """``wheelset``, ``bogie`` or ``carbody``: the body kind with most kinetic energy in mode k."""
    return e.labels[k]


@dataclass
class StabilityResult:
    """Linear stability of a car over a speed range."""

    #: speeds of the scan [m/s] and the largest real part at each [1/s]
    speeds: np.ndarray
    max_real: np.ndarray
    #: the lowest speed of instability [m/s] (None: stable over the whole range)
    critical_speed: float | None
    #: the frequency of the mode that crosses there [Hz]
    frequency_hz: float | None
    #: its kind (wheelset, bogie, carbody)
    mode: str | None
    #: every unstable range [(v_from, v_to)] [m/s]; v_to None: still unstable at the top
    unstable_ranges: list = field(default_factory=list)
    #: per speed, the least damped eigenvalues of each kind (for the plot)
    least_damped: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {"critical_speed_kmh": None if self.critical_speed is None
                else self.critical_speed * KMH,
                "hunting_frequency_hz": self.frequency_hz, "mode": self.mode,
                "unstable_ranges_kmh": [[a * KMH, None if b is None else b * KMH]
                                        for a, b in self.unstable_ranges]}


def linear_stability(veh: Vehicle, v_max: float, v_min: float = 10.0 / KMH,
                     n: int = 60, tol: float = 1e-4) -> StabilityResult:
    """Scan the speed from ``v_min`` to ``v_max`` [m/s] and find every stability crossing.

    Parameters
    ----------
    veh : Vehicle
        The car in 3-D.
    v_max, v_min : float
        The speed range [m/s].
    n : int
        Scan points (the crossings between them are refined by Brent's method).
    tol : float
        Relative tolerance of a crossing speed.

    Returns
    -------
    StabilityResult
    """
    speeds = np.linspace(v_min, v_max, n)
    eig = [eigen(veh, v) for v in speeds]
    mr = np.array([e.max_real for e in eig])
    crossings = []
    for k in range(n - 1):
        if (mr[k] < 0) != (mr[k + 1] < 0):
            v = brentq(lambda s: eigen(veh, s).max_real, speeds[k], speeds[k + 1],
                       rtol=tol, xtol=1e-6)
            crossings.append((v, mr[k] < 0))
    ranges, start = [], (speeds[0] if mr[0] >= 0 else None)
    for v, up in crossings:
        if up:
            start = v
        else:
            ranges.append((start if start is not None else speeds[0], v))
            start = None
    if start is not None:
        ranges.append((start, None))
    crit = ranges[0][0] if ranges else None
    freq = mode = None
    if crit is not None:
        e = eigen(veh, crit)
        freq, mode = float(abs(e.lam[0].imag) / (2 * math.pi)), mode_kind(e)
    least = {}
    for kind in ("wheelset", "bogie", "carbody"):
        rows = []
        for e in eig:
            idx = [i for i, lb in enumerate(e.labels) if lb == kind and e.lam[i].imag > 1e-6]
            rows.append(complex(e.lam[idx[0]]) if idx else complex("nan"))
        least[kind] = rows
    return StabilityResult(speeds, mr, crit, freq, mode, ranges, least)
