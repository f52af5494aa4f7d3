"""Exudyn builder of ``ngt_fullcar.vehicle.elements.SpringDamper``: on the linear network."""

from __future__ import annotations

from ...vehicle import GROUND, SpringDamper
from .base import BuildContext


def build(ctx: BuildContext, e: SpringDamper) -> None:
    """A spring-damper on the linear network, preloaded with its static force along z.

    The points' displacements are rows of linearized point kinematics (plus the modal
    deflection on a flexible car body, which starts at its static sag: the element is
    preloaded there), one element per direction that carries stiffness or damping. In
    the car in 3-D the preload, which stays vertical, adds its geometric stiffness
    (``ngt_fullcar.model.network.LinearNetwork.geometric``). A secondary element is
    also recorded for the stroke series.
    """
    d0 = ctx.static_offset(e.upper) - ctx.static_offset(e.lower)
    if e.vertical:
        up, low = ctx.row(e.upper), ctx.row(e.lower)
        ctx.net.element(low, up, e.k[2], e.c[2], e.preload, d0)
    else:
        up, low = ctx.rows(e.upper), ctx.rows(e.lower)
        for d in range(3):
            if e.k[d] or e.c[d] or (d == 2 and e.preload):
                ctx.net.element(low[d], up[d], e.k[d], e.c[d], e.preload if d == 2 else 0.0,
                                d0 if d == 2 else 0.0)
    if ctx.veh.model == "3d" and e.preload:
        for point, fz in ((e.upper, e.preload), (e.lower, -e.preload)):
            if ctx.body_of(point) != GROUND:
                ctx.net.geometric(ctx.nodes[ctx.body_of(point)], ctx.local(point), fz)
    if e.group == "secondary":
        ctx.model.secondary.append({"name": e.name, "car": e.upper, "bogie": e.lower,
                                    "car_local": ctx.local(e.upper),
                                    "car_global": ctx.global_point(e.upper),
                                    "bogie_body": ctx.body_of(e.lower),
                                    "bogie_local": ctx.local(e.lower),
                                    "car_marker": ctx.marker(e.upper),
                                    "car_modal_row": ctx.modal_row(e.upper)})
