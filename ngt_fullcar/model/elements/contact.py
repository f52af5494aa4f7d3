"""Exudyn builder of ``ngt_fullcar.vehicle.elements.WheelRailContact``.

A vertical Cartesian spring-damper per wheel (the linearized Hertzian contact) between
the rail marker of its track unit and the wheel point. The rail height under the wheel
enters the contact law as a displacement: the run's
``ngt_fullcar.model._exu.InputFeeder`` writes the sampled heights into Exudyn
symbolic variables once per step (``model.var_names``, ``model.rate_names`` with contact
damping), and the symbolic contact force reads them in C++.
"""

from __future__ import annotations

from .._exu import OVT, displacement_input_law
from ...vehicle import WheelRailContact
from .base import BuildContext


def build(ctx: BuildContext, e: WheelRailContact) -> None:
    b = ctx.b
    tag = e.name.split("_", 1)[1]
    inp = next(i for i in ctx.veh.inputs if i.name == e.input)
    var, rate_var = ctx.rail_height_vars(tag, e.c > 0)
    uf = displacement_input_law(b, var, rate_var, ctx.symbolic)
    rail, z_rail = ctx.rails[(e.track, 1.0 if inp.side > 0 else -1.0)]
    co = b.vertical_spring(rail, ctx.marker(e.wheel), e.k, e.c, e.preload,
                           ctx.global_point(e.wheel)[2] - z_rail, user_function=uf)
    b.sensor_object(e.name, co, OVT.Force)
    ctx.model.contacts.append(e.name)
