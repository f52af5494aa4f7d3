"""Wheel-rail contact of a wheelset on real (or tabulated) profiles, with saturating creep.

The contact geometry comes as tables over the wheelset's lateral shift relative to its
rails (``ngt_fullcar.profiles.dynamic.DynamicTables``), the law is
``ngt_fullcar.profiles.law`` (compiled for the time step). The linear model, which has
no table, takes the equivalent cone: ``ProfileContact.as_conical`` at the amplitude
``linear_amplitude`` (EN 15302's harmonic linearization).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .wheelset_contact import WheelsetContact


@dataclass(frozen=True)
class ProfileContact:
    """Both wheels of one wheelset on the rails of its track unit, on tabulated profiles.

    Parameters
    ----------
    name, wheelset, track, inputs, lateral
        As ``ngt_fullcar.vehicle.elements.WheelsetContact``.
    tables : DynamicTables
        The contact tables (the same object for every wheelset of a car).
    r0, b0 : float
        The taping-line radius [m] and half the taping lines' distance [m].
    k, c : float
        Normal contact stiffness [N/m] and damping [N s/m] per wheel (normal to the rail
        plane).
    load : float
        Static wheel load [N].
    mu : float
        Friction coefficient (Polach).
    G, nu : float
        Shear modulus [Pa] and Poisson's ratio.
    creep : str
        ``linear`` (Kalker) or ``polach``.
    spin : bool
        Include the spin creepage.
    lam_e : float
        The equivalent conicity the linear model uses [-].
    f11, f22, f23, f33 : float
        Kalker's coefficients at the centred position and the static load (the linear
        model's).
    """

    name: str
    wheelset: str
    track: str
    inputs: tuple[str, str]
    lateral: str
    tables: object = field(compare=False, repr=False)
    r0: float = 0.46
    b0: float = 0.75
    k: float = 1.5e9
    c: float = 0.0
    load: float = 75e3
    mu: float = 0.4
    G: float = 8.4e10
    nu: float = 0.25
    creep: str = "polach"
    spin: bool = False
    lam_e: float = 0.2
    f11: float = 0.0
    f22: float = 0.0
    f23: float = 0.0
    f33: float = 0.0

    def as_conical(self) -> WheelsetContact:
        """The equivalent conical contact with Kalker's linear creep (the linear model's)."""
        return WheelsetContact(self.name, self.wheelset, self.track, self.inputs, self.lateral,
                               self.lam_e, self.r0, self.b0, self.k, self.c, self.load,
                               self.f11, self.f22, self.f23, self.f33, self.spin)
