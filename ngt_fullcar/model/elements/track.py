"""Exudyn builder of ``ngt_fullcar.vehicle.elements.TrackModelB``: linear, on the network.

Per unit four ``Node1D`` coordinates: the rail-point heights left and right (at
+-contact_semi_width on the sleeper; the sleeper's bounce is their mean, its roll their
difference over the contact distance) and the two ballast heights, with constant M, K,
D (``track_matrices``) on the linear network. A constant force holds the static
contact loads, so that zero coordinates are the static equilibrium. Zero-mass
``ObjectMass1D`` on the rail nodes give position markers at the physical rail points.
"""

from __future__ import annotations

import numpy as np
from exudyn.itemInterface import MarkerBodyPosition, Node1D, ObjectMass1D

from ...constants import G_ACC
from ...vehicle import TrackModelB
from .._exu import ROT_X_TO_Z
from .base import BuildContext

#: reference height of the rail (sleeper) points [m]; [A] no effect (every element is vertical)
Z_SLEEPER = -0.10
#: the two sides' signs of y, in the order of the unit's coordinates
SIGNS = (1.0, -1.0)


def track_matrices(e: TrackModelB):
    """Constant M, K, D and the static force vector of one unit (4 coordinates).

    Coordinates: rail-point heights left and right (at +-contact_semi_width on the
    sleeper) and the ballast heights left and right. The sleeper with both rails is one
    rigid body: its bounce is the mean of the rail points, its roll their difference
    over 2 b (b = contact_semi_width).
    """
    tm, bc = e.params, e.contact_semi_width
    bt = tm.support_semi_width
    m_sl = tm.m_sleeper + 2 * tm.m_rail
    i_sl = tm.i_sleeper_roll + 2 * tm.m_rail * bc ** 2
    n = 4
    M, K, D = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
    f0 = np.zeros(n)
    T = np.zeros((2, n))                    # [sleeper z, sleeper roll] from the rail points
    T[0, 0:2] = 0.5
    T[1, 0], T[1, 1] = 1 / (2 * bc), -1 / (2 * bc)
    M += T.T @ np.diag([m_sl, i_sl]) @ T
    for si, sy in enumerate(SIGNS):
        u = np.zeros(n)
        u[2 + si] = 1.0                     # this side's ballast
        d = T[0] + sy * bt * T[1] - u       # sleeper support: sleeper point above it - ballast
        M[2 + si, 2 + si] += tm.m_ballast
        K += tm.k_sleeper_support * np.outer(d, d) + tm.k_ballast_support * np.outer(u, u)
        D += tm.c_sleeper_support * np.outer(d, d) + tm.c_ballast_support * np.outer(u, u)
        # the contact spring's preload pushes the rail point down with the wheel load;
        # the pre-deflected supports push it up with the same force (and carry the
        # track's own weight, which cancels with its gravity): zero is the static state
        f0[si] = e.contact_load
    return M, K, D, f0


def static_support_loads(e: TrackModelB) -> tuple[float, float]:
    """Static force of a sleeper support and of a ballast support [N]."""
    tm = e.params
    sup = e.contact_load + (tm.m_sleeper + 2 * tm.m_rail) * G_ACC / 2
    return sup, sup + tm.m_ballast * G_ACC


def build(ctx: BuildContext, e: TrackModelB) -> None:
    """The unit's four coordinates on the network, and the rail markers (``ctx.rails``)."""
    mbs = ctx.mbs
    M, K, D, f0 = track_matrices(e)
    nodes = [mbs.AddNode(Node1D(referenceCoordinates=[0.0])) for _ in range(4)]
    ctx.model.track_nodes += nodes
    ctx.net.blocks.append(([ctx.net.node(n, 1) for n in nodes], M, K, D, f0))
    bc = e.contact_semi_width
    for si, sy in enumerate(SIGNS):
        rb = mbs.AddObject(ObjectMass1D(mass=0.0, nodeNumber=nodes[si],
                                        referencePosition=[e.x, sy * bc, Z_SLEEPER],
                                        referenceRotation=ROT_X_TO_Z))
        ctx.rails[(e.name, sy)] = (mbs.AddMarker(MarkerBodyPosition(bodyNumber=rb,
                                                                    localPosition=[0, 0, 0])),
                                   Z_SLEEPER)
        ctx.rail_nodes[(e.name, sy)] = nodes[si]
