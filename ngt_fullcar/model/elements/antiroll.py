"""Exudyn builder of ``ngt_fullcar.vehicle.elements.AntiRollBar``: on the linear network."""

from __future__ import annotations

from ...vehicle import AntiRollBar
from .base import BuildContext

#: the roll coordinate of a Tait-Bryan node
ROLL = 3


def build(ctx: BuildContext, e: AntiRollBar) -> None:
    lo = ctx.net.node(ctx.nodes[e.lower], 6) + ROLL
    up = ctx.net.node(ctx.nodes[e.upper], 6) + ROLL
    ctx.net.element({lo: 1.0}, {up: 1.0}, e.k, 0.0)
