"""Exudyn builder of ``ngt_fullcar.vehicle.elements.CurveLoad``: a symbolic load on y."""

from __future__ import annotations

from exudyn.advancedUtilities import CreateSymbolicUserFunction
from exudyn.itemInterface import LoadCoordinate, MarkerNodeCoordinate

from ...vehicle import CurveLoad
from .._exu import ESYM
from .base import BuildContext

#: the lateral coordinate of a Tait-Bryan node
Y = 1


def build(ctx: BuildContext, e: CurveLoad) -> None:
    """-m v^2 kappa on the body's y; kappa at the body's position is a variable of the run."""
    var = ctx.prefix + f"kappa_{e.body}"
    ESYM.variables.Add(var, 0.0)
    ctx.mbs.variables[var] = 0.0
    gain = -e.mass * ctx.params.run.speed ** 2

    def uf(mbs, t, load):
        return gain * ESYM.variables.Get(var)
    func = CreateSymbolicUserFunction(ctx.mbs, uf, "loadUserFunction", itemTypeName="LoadCoordinate")
    ctx.b.keep_alive.append(func)
    m = ctx.mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=ctx.nodes[e.body], coordinate=Y))
    ctx.mbs.AddLoad(LoadCoordinate(markerNumber=m, load=0.0, loadUserFunction=func))
    ctx.model.curve_vars.append((var, e.x))
