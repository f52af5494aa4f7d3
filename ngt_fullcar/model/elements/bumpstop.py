"""Exudyn builder of ``ngt_fullcar.vehicle.elements.BumpStop``: a symbolic connector."""

from __future__ import annotations

from exudyn.advancedUtilities import CreateSymbolicUserFunction
from exudyn.itemInterface import ObjectConnectorCartesianSpringDamper

from ...vehicle import BumpStop
from .._exu import ESYM
from .base import BuildContext


def bump_force(d, gap: float, k: float, m=ESYM):
    """The bump stop's force law k (|d| - gap)+ sign(d) (``m``: the math of the expression).

    Parameters
    ----------
    d : float or symbolic expression
        The connector's displacement [m].
    gap : float
        The free travel before the stop engages [m].
    k : float
        The stop's stiffness [N/m].
    m : module
        Provides ``max``, ``abs`` and ``sign`` (default Exudyn's symbolic math).
    """
    return k * m.max(m.abs(d) - gap, 0.0) * m.sign(d)


def build(ctx: BuildContext, e: BumpStop) -> None:
    gap, k = e.gap, e.k

    def uf(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset):
        return [0, bump_force(displacement[1], gap, k), 0]
    func = CreateSymbolicUserFunction(ctx.mbs, uf, "springForceUserFunction",
                                      itemTypeName="ObjectConnectorCartesianSpringDamper")
    ctx.b.keep_alive.append(func)
    ctx.mbs.AddObject(ObjectConnectorCartesianSpringDamper(
        markerNumbers=[ctx.marker(e.lower), ctx.marker(e.upper)], stiffness=[0, 0, 0],
        damping=[0, 0, 0], offset=[0, 0, 0], springForceUserFunction=func))
