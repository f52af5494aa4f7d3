"""Wheel-rail contact of a wheelset on its two rails: normal forces, creep forces.

The contact functions are those of conical wheels of conicity ``lam`` on knife-edge rails
(linear theory): for the rail-relative lateral displacement y of the wheelset, the
rolling radii r0 +- lam y (left, right), the contact angles +-lam, the contact points at
+-b0 from the wheelset's centre, r0 below it. Real profiles replace these functions by
the ones of their contact geometry (as functions of y), the creep law by a saturating one.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class WheelsetContact:
    """Both wheels of one wheelset on the rails of its track unit.

    Parameters
    ----------
    name : str
    wheelset : str
        The wheelset body.
    track : str
        Its track unit (``ngt_fullcar.vehicle.elements.track.TrackModelB``).
    inputs : tuple of 2 str
        The ``ngt_fullcar.vehicle.description.WheelInput`` of the left and the right
        rail (their heights).
    lateral : str
        The ``ngt_fullcar.vehicle.description.TrackInput`` of its lateral rail position.
    lam, r0, b0 : float
        Conicity [-], rolling radius [m], half the contact-point distance [m].
    k, c : float
        Normal (Hertzian) contact stiffness [N/m] and damping [N s/m] per wheel.
    load : float
        Static wheel load [N] (the creep coefficients are taken at it).
    f11, f22, f23, f33 : float
        Kalker's linear creep coefficients of each wheel [N, N, N m, N m^2].
    spin : bool
        Include the spin creepage (f23, f33).
    """

    name: str
    wheelset: str
    track: str
    inputs: tuple[str, str]
    lateral: str
    lam: float
    r0: float
    b0: float
    k: float
    c: float
    load: float
    f11: float
    f22: float
    f23: float
    f33: float
    spin: bool = False
