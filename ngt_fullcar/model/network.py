"""The linear network: linear spring-dampers between body points as one ObjectGenericODE2.

Every linear spring-damper of the car (primary and secondary suspension), the passive
FDAs' fluid inertia and the track model are one constant sparse ``ObjectGenericODE2``
over the body nodes: each element acts between two points whose heights are the
linearized point kinematics of their bodies (a *row*). A rigid rotation of the whole
car (a gradient, a cant) is then an exact zero-energy motion, as it is for springs that
rotate with their bodies. Measured: 27 % less time than one Cartesian connector per
spring (the residual of ~40 connectors per Newton iteration was the largest part of a
run).
"""

from __future__ import annotations

import numpy as np
from exudyn.itemInterface import ObjectGenericODE2
from exudyn.rigidBodyUtilities import RotationMatrixX, RotationMatrixY, RotationMatrixZ

from ._exu import sparse_matrix


def _height(angles, local) -> float:
    """Height of a body point at ``local`` for Tait-Bryan angles (R = R_x R_y R_z, Exudyn's)."""
    R = (np.asarray(RotationMatrixX(angles[0])) @ np.asarray(RotationMatrixY(angles[1]))
         @ np.asarray(RotationMatrixZ(angles[2])))
    return float(R[2] @ np.asarray(local, float))


def _stack(rows, n: int, position=None) -> np.ndarray:
    """The rows (position -> coefficient) as a (len(rows), n) matrix; ``position`` maps
    network positions to columns (default: the same)."""
    T = np.zeros((len(rows), n))
    for r, row in enumerate(rows):
        for i, a in row.items():
            T[r, i if position is None else position[i]] += a
    return T


class LinearNetwork:
    """Linear vertical spring-dampers between body points, as one constant sparse GenericODE2.

    Each element joins a lower and an upper point whose heights are linear in the node
    coordinates (a *row*: ODE2 position -> coefficient, the point kinematics linearized
    about the reference state: z_p = z + y phi - x theta (+ the modal deflection of a
    flexible car body)). The force on the upper point is preload - k (d - d0) - c d',
    d = z_upper - z_lower: K += k t t^T, D += c t t^T, f += (preload + k d0) t, t = upper -
    lower. A rigid rotation of the whole car deflects no element (tests/test_linear_network.py);
    connectors with exact kinematics and global-z springs between points at different
    heights deflect under the quasi-static pitch of a gradient and roll of a cant (0.8 mm
    of a secondary spring at 0.035 rad). On level straight track the two agree to 1e-6.
    """

    def __init__(self):
        self.nodes: list = []
        self.start: dict = {}
        self.size = 0
        self._el: list = []            # (t dict, k, c, f0)
        self._mass: list = []          # (rows, M2): T^T M2 T
        self.owner: list = []          # position -> (node, coordinate)
        self.local_T: list = []        # T of each mass_object, in its own coordinates
        self.blocks: list = []         # (positions, M, K, D, f) constant blocks (the track)
        self._geo: list = []           # (positions, K) geometric stiffness of preloads

    def node(self, node: int, n: int) -> int:
        """Register a node with n ODE2 coordinates; returns its first position."""
        if node not in self.start:
            self.start[node] = self.size
            self.nodes.append(node)
            self.owner.extend((node, i) for i in range(n))
            self.size += n
        return self.start[node]

    def terms(self, row: dict) -> tuple:
        """A row as (node, coordinate, coefficient) triples (positions are the network's own)."""
        return tuple((*self.owner[i], float(a)) for i, a in sorted(row.items()))

    def mass_element(self, rows, M2) -> None:
        """Add T^T M2 T to the mass matrix (T: the rows stacked)."""
        self._mass.append((list(rows), np.asarray(M2, dtype=float)))

    def mass_object(self, mbs, rows, M2) -> int:
        """T^T M2 T as an ``ObjectGenericODE2`` of its own over the rows' nodes.

        Its mass matrix can be rewritten on its own (a controlled FDA's M_f(alpha)); the
        object's T (over its nodes' coordinates, in their order) is appended to
        ``local_T``, so that the writer forms T^T M2 T for any M2.

        Parameters
        ----------
        mbs : exudyn.MainSystem
            The system the object is added to.
        rows : sequence of dict
            The rows (network position -> coefficient) of the object's coordinates.
        M2 : (len(rows), len(rows)) array
            The mass matrix over the rows [kg].
        """
        nodes = sorted({self.owner[i][0] for r in rows for i in r}, key=self.start.get)
        local, n = {}, 0
        for nd in nodes:
            for i in range(self.start[nd], self.start[nd] + self._width(nd)):
                local[i] = n
                n += 1
        T = _stack(rows, n, local)
        self.local_T.append(T)
        return mbs.AddObject(ObjectGenericODE2(nodeNumbers=nodes,
                                               massMatrix=sparse_matrix(T.T @ M2 @ T)))

    def _width(self, node: int) -> int:
        return sum(1 for nd, _ in self.owner if nd == node)

    def rigid_row(self, node: int, x: float, y: float) -> dict:
        """Height row of the point at local (x, y) of a Tait-Bryan node (6 coordinates).

        Parameters
        ----------
        node : int
            The node (registered if new).
        x, y : float
            The point's local x and y [m].
        """
        o = self.node(node, 6)
        return {o + 2: 1.0, o + 3: y, o + 4: -x}

    def rigid_rows(self, node: int, local) -> tuple[dict, dict, dict]:
        """(x, y, z) displacement rows of the point at ``local`` of a Tait-Bryan node.

        Small rotations (roll phi, pitch theta, yaw psi): u_x = x + z theta - y psi,
        u_y = y - z phi + x psi, u_z = z + y phi - x theta.
        """
        o = self.node(node, 6)
        x, y, z = (float(c) for c in local)
        return ({o: 1.0, o + 4: z, o + 5: -y}, {o + 1: 1.0, o + 3: -z, o + 5: x},
                self.rigid_row(node, x, y))

    def geometric(self, node: int, local, fz: float, h: float = 1e-5) -> None:
        """The stiffness of a constant vertical force ``fz`` at a point of a Tait-Bryan node.

        Its generalized force is fz times the gradient of the point's height; the part
        linear in the rotations is -fz times the Hessian of the height, here by central
        differences of the exact rotation (the linear model has its own closed form).

        Parameters
        ----------
        node : int
            The node (registered if new).
        local : sequence of 3 float
            The point in body coordinates [m].
        fz : float
            The vertical force [N].
        h : float
            The step of the central differences [rad].
        """
        if fz == 0.0:
            return
        o = self.node(node, 6)
        H = np.zeros((3, 3))
        for i in range(3):
            for j in range(3):
                def f(di, dj):
                    a = np.zeros(3)
                    a[i] += di
                    a[j] += dj
                    return _height(a, local)
                H[i, j] = (f(h, h) - f(h, -h) - f(-h, h) + f(-h, -h)) / (4 * h * h)
        H[np.abs(H) < 1e-6 * max(1.0, float(np.abs(local).max()))] = 0.0
        self._geo.append(([o + 3, o + 4, o + 5], -fz * H))

    def element(self, lower: dict, upper: dict, k: float, c: float, preload: float = 0.0,
                d0: float = 0.0) -> None:
        """A spring-damper (k, c) between two rows; ``preload`` [N] compresses it at d = d0.

        Parameters
        ----------
        lower, upper : dict
            The height rows (network position -> coefficient) of the two points.
        k : float
            Stiffness [N/m].
        c : float
            Damping coefficient [N s/m].
        preload : float
            The force at d = d0 [N] (positive: compression).
        d0 : float
            The reference d = z_upper - z_lower [m].
        """
        t = dict(upper)
        for i, v in lower.items():
            t[i] = t.get(i, 0.0) - v
        self._el.append((t, k, c, preload + k * d0))

    def matrices(self):
        n = self.size
        M, K, D, f = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n)), np.zeros(n)
        for t, k, c, f0 in self._el:
            v = np.zeros(n)
            for i, a in t.items():
                v[i] += a
            K += k * np.outer(v, v)
            D += c * np.outer(v, v)
            f += f0 * v
        for rows, M2 in self._mass:
            T = _stack(rows, n)
            M += T.T @ M2 @ T
        for pos, Mb, Kb, Db, fb in self.blocks:
            ix = np.ix_(pos, pos)
            M[ix] += Mb
            K[ix] += Kb
            D[ix] += Db
            f[pos] += fb
        for pos, Kg in self._geo:
            K[np.ix_(pos, pos)] += Kg
        return M, K, D, f

    def add_to(self, mbs) -> int:
        M, K, D, f = self.matrices()
        return mbs.AddObject(ObjectGenericODE2(
            nodeNumbers=list(self.nodes), massMatrix=sparse_matrix(M),
            stiffnessMatrix=sparse_matrix(K), dampingMatrix=sparse_matrix(D),
            forceVector=[float(x) for x in f]))
