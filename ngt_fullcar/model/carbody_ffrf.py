"""The flexible car body in Exudyn: one ``ObjectFFRFreducedOrder`` (floating frame + modes).

Item layout
-----------
* a ``NodeRigidBodyRxyz`` reference frame at the car-body centre of mass, the same node
  type and the same held coordinates as the rigid car body (x, y free of force, yaw
  constrained), so the rigid-body kinematics of every point stay exact;
* a ``NodeGenericODE2`` with the modal coordinates of the retained free-free modes
  (``ngt_fullcar.carbody.carbody_fe``), starting at the static sag;
* the mesh: per FE station two mass nodes at (x_i, +-r, 0) (they carry the lumped
  masses, so Exudyn computes the mass, centre of mass and inertia tensor of the
  reference frame from them), and massless *interface nodes* at the points where
  something attaches or is measured (secondary-suspension points, floor points). The
  mode basis of an interface node is the cross-section's plane motion, w + y psi, so
  it is exact for bending and torsion;
* the FFRF matrices come from Exudyn's own ``exudyn.FEM.ObjectFFRFreducedOrderInterface``
  (given a ``FEMinterface`` filled with our nodes, lumped mass matrix, beam stiffness and
  mode basis); the reduced stiffness is checked to be diag(omega^2) and the reduced
  damping is the modal 2 zeta omega;
* ``MarkerSuperElementPosition`` on one interface node per attachment point (springs,
  native FDA joints, FMU loads), ``SensorSuperElement`` (global acceleration) on the
  floor interface nodes, gravity as ``LoadMassProportional`` on the body.

The ``ObjectFFRFreducedOrder`` evaluates its mass matrix and quadratic velocity terms
from the constant FFRF matrices, whose size depends on the number of modes only; the
number of mesh nodes costs nothing per step (a marker on one node costs one row).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import exudyn as exu
import numpy as np
import scipy.sparse
from exudyn.FEM import FEMinterface, ObjectFFRFreducedOrderInterface
from exudyn.itemInterface import (LoadMassProportional, MarkerBodyMass, MarkerSuperElementPosition,
                                  NodeGenericODE2, NodeRigidBodyRxyz, ObjectFFRFreducedOrder,
                                  SensorSuperElement, VObjectFFRFreducedOrder)

from ..carbody import CarbodyFE
from ..constants import G_ACC
from ._exu import Builder


def mesh(fe: CarbodyFE, points: dict):
    """Mesh node positions (n, 3), lumped mass matrix, stiffness matrix and mode basis.

    ``points`` maps a name to a local (x, y, z) of an interface node (x at a station).
    Returns (positions, M (3n x 3n, csr), K (3n x 3n, csr), Psi (3n x n_modes), index of
    each named point).
    """
    ns = len(fe.x)
    names = list(points)
    n = 2 * ns + len(names)
    pos = np.zeros((n, 3))
    pos[0:2 * ns:2, 0] = pos[1:2 * ns:2, 0] = fe.x
    pos[0:2 * ns:2, 1], pos[1:2 * ns:2, 1] = fe.r, -fe.r
    psi = np.zeros((3 * n, fe.n_modes))
    for k, md in enumerate(fe.modes):
        zl = md.shape if md.kind == "bending" else fe.r * md.shape
        zr = md.shape if md.kind == "bending" else -fe.r * md.shape
        psi[3 * np.arange(0, 2 * ns, 2) + 2, k] = zl
        psi[3 * np.arange(1, 2 * ns, 2) + 2, k] = zr
    index = {}
    for j, name in enumerate(names):
        node = 2 * ns + j
        pos[node] = points[name]
        psi[3 * node + 2] = fe.z_row(points[name][0], points[name][1])
        index[name] = node
    mdiag = np.zeros(3 * n)
    mdiag[:6 * ns] = np.repeat(fe.mass / 2, 6)
    # stiffness on the station z coordinates: bending of the mean, torsion of the difference
    # (sparse products: a dense 552 x 552 product costs 0.3 s with a busy multi-threaded BLAS)
    kb, _, _ = fe.bending_matrices
    rows = np.repeat(np.arange(ns), 2)
    zl, zr = 6 * np.arange(ns) + 2, 6 * np.arange(ns) + 5
    cols = np.stack([zl, zr], 1).ravel()
    tb = scipy.sparse.csr_matrix((np.full(2 * ns, 0.5), (rows, cols)), shape=(ns, 3 * n))
    tt = scipy.sparse.csr_matrix((np.tile([0.5 / fe.r, -0.5 / fe.r], ns), (rows, cols)),
                                 shape=(ns, 3 * n))
    h = np.diff(fe.x)
    kt = scipy.sparse.diags([np.r_[fe.gj / h, 0] + np.r_[0, fe.gj / h], -fe.gj / h, -fe.gj / h],
                            [0, 1, -1])
    K = tb.T @ scipy.sparse.csr_matrix(kb) @ tb + tt.T @ kt @ tt
    return (pos, scipy.sparse.diags(mdiag).tocsr(), scipy.sparse.csr_matrix(K), psi, index)


@dataclass
class FlexibleCarbody:
    """Indices of the flexible car body in the Exudyn system."""

    fe: CarbodyFE
    body: int
    rigid_node: int
    modal_node: int
    eta0: np.ndarray
    mesh_index: dict                      # point name -> mesh node number
    local: dict                           # point name -> local (x, y, z)
    markers: dict = field(default_factory=dict)

    def z_row(self, name: str) -> np.ndarray:
        x, y, _ = self.local[name]
        return self.fe.z_row(x, y)

    def static_offset(self, name: str) -> float:
        """Static elastic deflection of a point [m] (the initial state)."""
        return float(self.z_row(name) @ self.eta0)

    def marker(self, b: Builder, name: str) -> int:
        """Position marker on the interface node of ``name`` (made once)."""
        if name not in self.markers:
            self.markers[name] = b.mbs.AddMarker(MarkerSuperElementPosition(
                bodyNumber=self.body, meshNodeNumbers=[self.mesh_index[name]],
                weightingFactors=[1.0]))
        return self.markers[name]

    def sensor(self, b: Builder, sensor_name: str, name: str, ovt) -> None:
        """Store a sensor at the interface node of ``name`` under ``sensor_name``.

        Parameters
        ----------
        b : Builder
            The model being built (the sensor goes into ``b.sensors``).
        sensor_name : str
            The key in ``b.sensors``.
        name : str
            The interface point.
        ovt : exudyn.OutputVariableType
            The measured quantity.
        """
        b.sensors[sensor_name] = b.mbs.AddSensor(SensorSuperElement(
            bodyNumber=self.body, meshNodeNumber=self.mesh_index[name], outputVariableType=ovt,
            storeInternal=True, writeToFile=False))


def add_flexible_carbody(b: Builder, fe: CarbodyFE, position, points: dict,
                         gravity: bool = True) -> FlexibleCarbody:
    """Add the flexible car body with its reference frame at ``position``.

    The modal coordinates start at the static sag (``CarbodyFE.static_modal_coordinates``),
    so with the secondary springs preloaded at the sagged points the car starts at rest.

    Parameters
    ----------
    b : Builder
        The model being built.
    fe : CarbodyFE
        The car body's FE beam and its modes.
    position : sequence of 3 float
        The reference frame's initial position [m].
    points : dict
        Interface point name -> local (x, y, z) [m], x at an FE station.
    gravity : bool
        Add the gravity load (mass-proportional, -z).
    """
    mbs = b.mbs
    pos, M, K, psi, index = mesh(fe, points)
    fem = FEMinterface()
    fem.nodes = {"Position": pos}
    fem.massMatrix, fem.stiffnessMatrix = M, K
    fem.modeBasis = {"matrix": psi, "type": "NormalModes"}
    fem.eigenValues = fe.omega ** 2
    cms = ObjectFFRFreducedOrderInterface(fem, rigidBodyNodeType=exu.NodeType.RotationRxyz)
    w2 = fe.omega ** 2
    # Exudyn's reduction of our matrices must give the modal ones (mass 1, stiffness w^2)
    scale = max(1.0, float(w2.max()))
    if not (np.allclose(cms.massMatrixReduced, np.eye(fe.n_modes), atol=1e-9)
            and np.allclose(cms.stiffnessMatrixReduced, np.diag(w2), atol=1e-9 * scale)):
        raise AssertionError("the reduced FE matrices are not the modal ones")
    _, Km, Dm = fe.modal_matrices()
    eta0 = fe.static_modal_coordinates()

    rigid = mbs.AddNode(NodeRigidBodyRxyz(referenceCoordinates=list(position) + [0, 0, 0]))
    modal = mbs.AddNode(NodeGenericODE2(numberOfODE2Coordinates=fe.n_modes,
                                        referenceCoordinates=[0.0] * fe.n_modes,
                                        initialCoordinates=[float(e) for e in eta0],
                                        initialCoordinates_t=[0.0] * fe.n_modes))

    def mc(A):
        c = exu.MatrixContainer()
        c.SetWithDenseMatrix(np.asarray(A, float), useDenseMatrix=False)
        return c
    body = mbs.AddObject(ObjectFFRFreducedOrder(
        nodeNumbers=[rigid, modal], massMatrixReduced=mc(np.eye(fe.n_modes)),
        stiffnessMatrixReduced=mc(Km), dampingMatrixReduced=mc(Dm),
        modeBasis=psi, referencePositions=cms.xRef, mass=cms.totalMass,
        inertia=cms.inertiaLocal, centerOfMass=cms.chiU,
        mPsiTildePsi=cms.mPsiTildePsi, mPsiTildePsiTilde=cms.mPsiTildePsiTilde,
        mPhitTPsi=cms.mPhitTPsi, mPhitTPsiTilde=cms.mPhitTPsiTilde,
        mXRefTildePsi=cms.mXRefTildePsi, mXRefTildePsiTilde=cms.mXRefTildePsiTilde,
        computeFFRFterms=True, visualization=VObjectFFRFreducedOrder(show=False)))
    # x, y carry no force (vertical model, free-free modes keep the centre of mass at the
    # frame origin): held without constraint, as for the rigid body; yaw is constrained
    for k, name in enumerate(("x", "y", "z", "roll", "pitch", "yaw")):
        if name not in ("z", "roll", "pitch"):
            b.hold(rigid, k, constrain=name == "yaw")
    if gravity:
        mm = mbs.AddMarker(MarkerBodyMass(bodyNumber=body))
        mbs.AddLoad(LoadMassProportional(markerNumber=mm, loadVector=[0, 0, -G_ACC]))
    return FlexibleCarbody(fe, body, rigid, modal, eta0, index, dict(points))
