"""Exudyn builder of ``ngt_fullcar.vehicle.elements.YawDamper``: on the linear network.

The series stiffness joins the bogie point to the damper's moving mass (a ``Node1D`` on
the network, its mass in the network's mass matrix), the damper joins that mass to the
car-body point; both act along x.
"""

from __future__ import annotations

import numpy as np
from exudyn.itemInterface import Node1D

from ...vehicle import YawDamper
from .base import BuildContext


def build(ctx: BuildContext, e: YawDamper) -> None:
    node = ctx.mbs.AddNode(Node1D(referenceCoordinates=[0.0]))
    pos = ctx.net.node(node, 1)
    ctx.net.blocks.append(([pos], np.array([[e.m]]), np.zeros((1, 1)), np.zeros((1, 1)),
                           np.zeros(1)))
    s = {pos: 1.0}
    ctx.net.element(ctx.rows(e.bogie)[0], s, e.k, 0.0)
    ctx.net.element(s, ctx.rows(e.car)[0], 0.0, e.c)
    ctx.model.yaw_dampers.append((e.name, node))
