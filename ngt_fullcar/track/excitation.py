"""Rail heights under each wheel of a vehicle, as functions of time.

Wheel i (position ``wheel_x[i]`` along the car from the car-body centre, forward
positive) sees the track point s_i(t) = start_x + v t + wheel_x[i]; a trailing
wheel therefore sees exactly what the leading one saw (x_lead - x_trail)/v
earlier. Rail height = design geometry (centre height -+ cant/2, if
``TrackParams.geometry``) + irregularity (z_v -+ b phi, if
``TrackParams.irregularities``).

Between grid points the irregularity is a cubic Hermite interpolant of the
synthesized values and their exact (spectral) slopes, so heights are C1 and
``rates`` is exactly the time derivative of ``heights``. The design geometry is
evaluated exactly at every s.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.interpolate import CubicHermiteSpline

from ..errors import ParameterError
from ..parameters import TrackParams
from ..paramtools import check_positive
from .geometry import Layout, layout as get_layout
from .irregularities import SYNTHESIS_LENGTH, check_seed, rail_irregularities

#: extra track beyond the first and last wheel positions of the run [m]
GRID_MARGIN = 10.0


class Excitation:
    """Track excitation of one run; build it with ``build_excitation``.

    Attributes
    ----------
    track : TrackParams
    wheel_x : numpy.ndarray
        Wheel positions along the car [m], shape (n_wheels,).
    speed : float
        Running speed [m/s].
    duration : float
        Run duration [s].
    seed : int
    semi_width : float
        Contact-point half distance b [m].
    layout : Layout
        Design geometry (also when ``track.geometry`` is off: then it is not applied).
    x_grid : numpy.ndarray
        Track coordinate s [m] of the grid, spacing ``track.dx``, covering every wheel
        over [0, duration] plus ``GRID_MARGIN``.
    z_left_grid, z_right_grid : numpy.ndarray
        Rail heights on ``x_grid`` [m].
    dz_left_grid, dz_right_grid : numpy.ndarray
        Their slopes d z/d s [-].
    z_design_grid, cant_grid : numpy.ndarray
        Centre-line design height [m] and cant z_left - z_right [m] applied (zero if
        geometry is off).
    z_vertical_grid, crosslevel_grid : numpy.ndarray
        Vertical irregularity [m] and crosslevel angle [rad] applied (zero if off).
    """

    def __init__(self, track: TrackParams, wheel_x, speed: float, duration: float,
                 seed: int, semi_width: float = 0.75, lateral: bool = False):
        if not isinstance(track, TrackParams):
            raise ParameterError("track must be a TrackParams")
        track.validate()
        check_positive("speed", speed)
        check_positive("duration", duration)
        check_positive("semi_width", semi_width)
        self.seed = check_seed(seed)
        wx = np.atleast_1d(np.asarray(wheel_x, dtype=float))
        if wx.ndim != 1 or wx.size == 0 or not np.all(np.isfinite(wx)):
            raise ParameterError(f"wheel_x = {wheel_x!r} is not allowed: must be a non-empty "
                                 "list of finite positions [m]")
        self.track, self.wheel_x = track, wx
        self.speed, self.duration = float(speed), float(duration)
        self.semi_width = float(semi_width)
        self.layout: Layout = get_layout(track.layout)
        dx = track.dx

        s_lo = track.start_x + wx.min() - GRID_MARGIN
        s_hi = track.start_x + self.speed * self.duration + wx.max() + GRID_MARGIN
        k = np.arange(math.floor(s_lo / dx), math.ceil(s_hi / dx) + 1)
        self.x_grid = k * dx
        self._s_range = (float(self.x_grid[0]), float(self.x_grid[-1]))

        n = self.x_grid.size
        if track.irregularities:
            # fixed period (SYNTHESIS_LENGTH) unless this run needs more track, so that
            # cases of a study with different speeds or durations see the same profile
            period = max(SYNTHESIS_LENGTH, (k[-1] + 1) * dx)
            lateral_irr = lateral and track.alignment
            irr = rail_irregularities(track, self.seed, period, self.semi_width, lateral_irr)
            idx = np.mod(k, irr.n)  # the profile is periodic; s < 0 wraps smoothly
            self.z_vertical_grid = irr.vertical[idx]
            self.crosslevel_grid = irr.crosslevel[idx]
            b = self.semi_width
            zl = self.z_vertical_grid + b * self.crosslevel_grid
            zr = self.z_vertical_grid - b * self.crosslevel_grid
            dzl = irr.d_vertical[idx] + b * irr.d_crosslevel[idx]
            dzr = irr.d_vertical[idx] - b * irr.d_crosslevel[idx]
            self._irr = CubicHermiteSpline(self.x_grid, np.stack([zl, zr], axis=-1),
                                           np.stack([dzl, dzr], axis=-1), axis=0,
                                           extrapolate=False)
            self._align = None
            if lateral_irr:
                self.alignment_grid = irr.alignment[idx]
                self._align = CubicHermiteSpline(self.x_grid, irr.alignment[idx],
                                                 irr.d_alignment[idx], extrapolate=False)
        else:
            self._align = None
            self.z_vertical_grid = np.zeros(n)
            self.crosslevel_grid = np.zeros(n)
            zl = zr = dzl = dzr = np.zeros(n)
            self._irr = None

        if track.geometry:
            self.z_design_grid = self.layout.height(self.x_grid)
            self.cant_grid = self.layout.cant(self.x_grid)
            gl, gr = self.layout.rail_slopes(self.x_grid)
        else:
            self.z_design_grid = np.zeros(n)
            self.cant_grid = np.zeros(n)
            gl = gr = np.zeros(n)
        self.z_left_grid = self.z_design_grid + 0.5 * self.cant_grid + zl
        self.z_right_grid = self.z_design_grid - 0.5 * self.cant_grid + zr
        self.dz_left_grid = gl + dzl
        self.dz_right_grid = gr + dzr

    # ------------------------------------------------------------------
    @property
    def n_wheels(self) -> int:
        """Number of wheels (wheelsets)."""
        return self.wheel_x.size

    def s(self, t, x) -> np.ndarray:
        """Track coordinate [m] of the point ``x`` [m] along the car at time ``t`` [s]."""
        return self.track.start_x + self.speed * np.asarray(t, dtype=float) + np.asarray(x, dtype=float)

    def _wheel_s(self, t) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        s = self.s(t[..., None], self.wheel_x)
        lo, hi = self._s_range
        if s.size and (np.min(s) < lo - 1e-9 or np.max(s) > hi + 1e-9):
            tmin = (lo - self.track.start_x - self.wheel_x.min()) / self.speed
            tmax = (hi - self.track.start_x - self.wheel_x.max()) / self.speed
            raise ParameterError(f"t = [{np.min(t):g}, {np.max(t):g}] s is not allowed: must lie "
                                 f"in [{tmin:g}, {tmax:g}] s, the excitation's time range")
        return s

    def heights(self, t) -> tuple[np.ndarray, np.ndarray]:
        """Left and right rail heights [m] under each wheel at time(s) ``t`` [s].

        Returns arrays of shape (len(t), n_wheels) for array ``t``, (n_wheels,) for scalar ``t``.
        """
        s = self._wheel_s(t)
        zl = np.zeros(s.shape)
        zr = np.zeros(s.shape)
        if self._irr is not None:
            v = self._irr(s)
            zl, zr = v[..., 0], v[..., 1]
        if self.track.geometry:
            gl, gr = self.layout.rail_heights(s)
            zl, zr = zl + gl, zr + gr
        return zl, zr

    def rates(self, t) -> tuple[np.ndarray, np.ndarray]:
        """Time derivatives of ``heights`` [m/s]: speed * dz/ds, same shapes."""
        s = self._wheel_s(t)
        dl = np.zeros(s.shape)
        dr = np.zeros(s.shape)
        if self._irr is not None:
            v = self._irr(s, 1)
            dl, dr = v[..., 0], v[..., 1]
        if self.track.geometry:
            gl, gr = self.layout.rail_slopes(s)
            dl, dr = dl + gl, dr + gr
        return self.speed * dl, self.speed * dr

    def curvature(self, t, x) -> np.ndarray:
        """Design curvature [1/m] at the point ``x`` [m] along the car, shaped like ``t``
        (zero when the geometry is off)."""
        s = self.s(t, x)
        if not self.track.geometry:
            return np.zeros(np.shape(s))
        return np.asarray(self.layout.curvature(s), dtype=float)

    def lateral(self, t) -> tuple[np.ndarray, np.ndarray]:
        """The track centre line's lateral position y_r [m] under each wheel, and its rate.

        In the car's frame (its origin on the track at the car-body centre, x along the
        track's tangent there): the alignment irregularity at the wheel's own track point
        plus the curve's offset, y_c(x) = int_0^x (x - e) kappa(s_c + e) de (the versine,
        kappa x^2 / 2 in a constant curve), with d y_c / dt = v (int_0^x kappa(s_c + e) de
        - x kappa(s_c)). Returns arrays (len(t), n_wheels).
        """
        t = np.asarray(t, dtype=float)
        s = self._wheel_s(t)
        y = np.zeros(s.shape)
        yd = np.zeros(s.shape)
        if self._align is not None:
            y = y + self._align(s)
            yd = yd + self.speed * self._align(s, 1)
        if self.track.geometry:
            sc = self.s(t, 0.0)[..., None]
            xg, wg = np.polynomial.legendre.leggauss(5)
            x = self.wheel_x
            e = 0.5 * x[:, None] * (xg[None] + 1.0)              # (n_w, 5) nodes on [0, x]
            we = 0.5 * x[:, None] * wg[None]
            kap = np.asarray(self.layout.curvature(sc[..., None] + e), dtype=float)
            y = y + np.sum(we * (x[:, None] - e) * kap, axis=-1)
            k0 = np.asarray(self.layout.curvature(sc), dtype=float)
            yd = yd + self.speed * (np.sum(we * kap, axis=-1) - x * k0)
        return y, yd

    def design_vertical_acceleration(self, t, x_car: float = 0.0) -> np.ndarray:
        """Quasi-static vertical acceleration v^2 d2z_design/ds2 [m/s^2] at ``x_car`` [m].

        The acceleration the design geometry alone imposes on a point at ``x_car``
        along the car (centre line; zero when geometry is off), shaped like ``t`` [s].
        """
        s = self.s(t, x_car)
        if not self.track.geometry:
            return np.zeros(np.shape(s))
        return self.speed ** 2 * self.layout.vertical_curvature(s)


def build_excitation(track: TrackParams, wheel_x, speed: float, duration: float,
                     seed: int, semi_width: float = 0.75, lateral: bool = False) -> Excitation:
    """Track excitation for a vehicle with wheels at ``wheel_x`` [m].

    Parameters
    ----------
    track : TrackParams
        Spectra, band, spacing, layout, the geometry/irregularity switches and start_x.
    wheel_x : array_like
        Wheel(set) positions along the car from the car-body centre, forward positive [m],
        e.g. ``VehicleParams().wheelset_x``.
    speed : float
        Running speed [m/s], > 0.
    duration : float
        Simulated time [s], > 0.
    seed : int
        Irregularity seed (integer >= 0); the same seed gives a bit-identical track.
    semi_width : float
        Contact-point half distance b [m]; z_left/right = z_v +- b phi.
    lateral : bool
        Also the alignment irregularity and the lateral track position
        (``Excitation.lateral``; the car in 3-D).

    Returns
    -------
    Excitation

    Raises
    ------
    ParameterError
        For speed <= 0, duration <= 0, a bad seed, bad wheel positions, or an invalid
        ``track`` (lambda_min >= lambda_max, unknown PSD name, ...).
    """
    return Excitation(track, wheel_x, speed, duration, seed, semi_width, lateral)


def raised_cosine(t: np.ndarray, duration: float) -> np.ndarray:
    """0 at t = 0 rising smoothly (C1) to 1 at t = ``duration`` [s] (1 everywhere if <= 0)."""
    if duration <= 0:
        return np.ones_like(t)
    x = np.clip(t / duration, 0.0, 1.0)
    return 0.5 - 0.5 * np.cos(np.pi * x)


class RailInputs:
    """Rail heights (and rates) under the left and right wheel of every wheelset, on t_k = k h.

    The irregularities fade in with ``raised_cosine`` over ``fade_in`` seconds, so
    that a run starts from the static equilibrium; the design geometry starts on a
    straight at zero height and needs no ramp. Rates are the exact time derivatives of
    the faded heights. ``block`` evaluates any range of steps, so a run can take its
    inputs in blocks and hold only one block in memory.

    Columns are wheelset-major, left then right.
    """

    def __init__(self, track: TrackParams, wheel_x, speed: float, duration: float, seed: int,
                 n_steps: int, step: float, fade_in: float, semi_width: float,
                 lateral: bool = False, curve_x=()):
        self.exc = build_excitation(track, wheel_x, speed, duration, seed, semi_width=semi_width,
                                    lateral=lateral)
        self.geo = None
        if track.irregularities and fade_in > 0:
            self.geo = build_excitation(track.replace(irregularities=False), wheel_x, speed,
                                        duration, seed, semi_width=semi_width, lateral=lateral)
        self.n_steps, self.step, self.fade_in = int(n_steps), float(step), float(fade_in)
        self.n_columns = 2 * len(self.exc.wheel_x)
        self.lateral = lateral
        self.curve_x = np.asarray(curve_x, dtype=float)

    def block(self, k0: int, k1: int, rates: bool = False) -> np.ndarray:
        """Heights [m] (or with ``rates`` heights then rates [m/s]) of steps k0 .. k1-1.

        With ``lateral`` (the car in 3-D) further columns follow: per wheelset the lateral
        track position and its rate (y_r, y_r' pairs), the curvature at the car-body
        centre and at each of ``curve_x``.

        Parameters
        ----------
        k0, k1 : int
            The first step and one past the last (k1 is clipped to ``n_steps + 1``).
        rates : bool
            Also the rates [m/s].
        """
        return self.at(np.arange(k0, min(k1, self.n_steps + 1)), rates)

    def at(self, k, rates: bool = False) -> np.ndarray:
        """The rows of ``block`` at the steps ``k`` (any integer array in 0 .. n_steps)."""
        t = np.asarray(k, dtype=int) * self.step
        out = self._heights(t, rates)
        if not self.lateral:
            return out
        y, yd = self.exc.lateral(t)
        if self.geo is not None and t.size and t.min() < self.fade_in:
            gy, gyd = self.geo.lateral(t)
            ramp = raised_cosine(t, self.fade_in)[:, None]
            x = np.clip(t / self.fade_in, 0.0, 1.0)
            dramp = np.where(t < self.fade_in, 0.5 * np.pi / self.fade_in
                             * np.sin(np.pi * x), 0.0)[:, None]
            yd = gyd + ramp * (yd - gyd) + dramp * (y - gy)
            y = gy + ramp * (y - gy)
        lat = np.empty((t.size, 2 * y.shape[1]))
        lat[:, 0::2], lat[:, 1::2] = y, yd
        kap = [self.exc.curvature(t, 0.0)[:, None]]
        kap += [self.exc.curvature(t, x)[:, None] for x in self.curve_x]
        return np.hstack([out, lat] + kap)

    def _heights(self, t: np.ndarray, rates: bool) -> np.ndarray:
        zl, zr = self.exc.heights(t)
        dl, dr = self.exc.rates(t) if rates else (None, None)
        if self.geo is not None and t.size and t.min() < self.fade_in:
            gl, gr = self.geo.heights(t)
            ramp = raised_cosine(t, self.fade_in)[:, None]
            if rates:
                gdl, gdr = self.geo.rates(t)
                x = np.clip(t / self.fade_in, 0.0, 1.0)
                dramp = np.where(t < self.fade_in, 0.5 * np.pi / self.fade_in
                                 * np.sin(np.pi * x), 0.0)[:, None]
                dl = gdl + ramp * (dl - gdl) + dramp * (zl - gl)
                dr = gdr + ramp * (dr - gdr) + dramp * (zr - gr)
            zl = gl + ramp * (zl - gl)
            zr = gr + ramp * (zr - gr)
        m = self.n_columns
        out = np.empty((t.size, 2 * m if rates else m))
        out[:, 0:m:2], out[:, 1:m:2] = zl, zr
        if rates:
            out[:, m::2], out[:, m + 1::2] = dl, dr
        return out


def rail_inputs(track: TrackParams, wheel_x, speed: float, duration: float, seed: int,
                n_steps: int, step: float, fade_in: float, semi_width: float):
    """All rail heights and rates of a run at once (see ``RailInputs``).

    Parameters
    ----------
    track : TrackParams
        Spectra, band, spacing, layout, the geometry/irregularity switches and start_x.
    wheel_x : array_like
        Wheel(set) positions along the car from the car-body centre, forward positive [m].
    speed : float
        Running speed [m/s], > 0.
    duration : float
        Simulated time [s], > 0.
    seed : int
        Irregularity seed (integer >= 0).
    n_steps : int
        Number of time steps n (the grid t_k = k step has n + 1 points).
    step : float
        Time step [s].
    fade_in : float
        Duration of the raised-cosine fade-in of the irregularities [s].
    semi_width : float
        Contact-point half distance b [m].

    Returns
    -------
    t : (n+1,) array [s]
    heights : (n+1, 2 n_wheels) array, columns wheelset-major, left then right [m]
    rates : (n+1, 2 n_wheels) array [m/s]
    exc : Excitation (geometry and irregularities as switched on, not faded)
    """
    src = RailInputs(track, wheel_x, speed, duration, seed, n_steps, step, fade_in, semi_width)
    both = src.block(0, n_steps + 1, rates=True)
    m = src.n_columns
    t = np.arange(n_steps + 1) * step
    heights, rates = both[:, :m], both[:, m:]
    exc = src.exc
    return t, heights, rates, exc
