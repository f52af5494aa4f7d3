"""Wheel-rail contact: the normal (Hertzian) spring of one wheel on its rail."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class WheelRailContact:
    """The contact of one wheel: a linearized Hertzian spring between rail and wheel.

    Parameters
    ----------
    name : str
        ``contact_0l`` (wheelset 0, left), ...
    wheelset : str
        The wheelset body.
    wheel : str
        The wheel's point on the wheelset at the contact's lateral position.
    input : str
        The ``ngt_fullcar.vehicle.description.WheelInput`` of the rail under it.
    k, c : float
        Contact stiffness [N/m] and damping [N s/m].
    preload : float
        Static wheel load [N] (compression at rest).
    track : str
        The track unit (``ngt_fullcar.vehicle.elements.track.TrackModelB``) whose
        rail carries it.
    """

    name: str
    wheelset: str
    wheel: str
    input: str
    k: float
    c: float
    preload: float
    track: str
