"""The NGT full car in Exudyn, on a moving track model B under each wheelset.

Item layout (the benchmark of ``docs/performance.md`` chose it)
---------------------------------------------------------------
* **car body and two bogie frames**: rigid bodies (``NodeRigidBodyRxyz``), free in bounce,
  roll and pitch; yaw held by one coordinate constraint each (roll and pitch together
  couple into yaw); x and y carry no force in this vertical model and stay at zero by
  themselves.
* **flexible car body** (``params.carbody.model == "flexible"``): instead of the rigid car
  body one ``ObjectFFRFreducedOrder`` (:mod:`ngt_fullcar.model.carbody_ffrf`): the same
  Tait-Bryan reference node with the same held coordinates, plus the modal coordinates of
  the free-free beam modes; the secondary springs, the FDAs (native and FMU) and the
  floor sensors sit on interface nodes of its mesh, so they move with the elastic
  shape. It starts at its static sag between the bogies.
* **four wheelsets**: rigid bodies free in bounce and roll, *without* constraints: no
  force acts on their pitch, yaw, x or y, so they stay at zero (recorded as held for the
  eigen analysis).
* **track model B**: the sleepers (with rails) and the ballast masses are linear: 16
  ``Node1D`` coordinates, per wheelset the rail-point heights left and right (the
  sleeper's bounce is their mean, its roll their difference over the contact distance)
  and the two ballast heights, with constant M, K, D (:func:`track_matrices`). A
  constant force vector holds the static contact loads, so that zero coordinates are
  the static equilibrium. Zero-mass ``ObjectMass1D`` on the rail nodes give position
  markers at the physical rail points.
* **linear network** (:class:`LinearNetwork`): the primary suspension (per wheel), the
  secondary suspension (four points), the passive FDAs' fluid inertia and the track
  are *one* ``ObjectGenericODE2`` with constant sparse M, K, D over the body nodes,
  the plungers and the track coordinates: each spring-damper acts
  between two points whose heights are the linearized point kinematics of their bodies
  (z + y phi - x theta, plus the modal deflection of a flexible car body). A rigid
  rotation of the whole car (a gradient, a cant) is then an exact zero-energy motion,
  as it is for springs that rotate with their bodies. Measured: 27 % less time than
  one Cartesian connector per spring (the residual of ~40 connectors per Newton
  iteration was the largest part of a run).
* **wheel-rail contact**: a vertical Cartesian spring-damper per wheel (the linearized
  Hertzian contact) between the rail marker and the wheel point. The rail height
  under each wheel enters the contact law as a displacement; an
  :class:`~ngt_fullcar.model._exu.InputFeeder` writes the sampled heights into Exudyn
  symbolic variables once per step, and the symbolic contact force reads them in C++.
* **FDA**: the native element of :mod:`ngt_fullcar.model.fda_native` at each secondary
  point on the network (the plunger a ``Mass1D``, its spring a connector to the bogie
  marker, its damper a connector with the quadratic pressure loss between the car-body
  marker and the plunger, both with exact point kinematics as the FMU path); for the FMU,
  its forces as generalized forces on the coordinates of the same points
  (:func:`~ngt_fullcar.model.fda_fmu_coupling.add_fmu_coordinate_loads`).

The model starts in static equilibrium: every spring carries its static load in the
reference configuration (the car is symmetric), the irregularities fade in over the
first seconds, and the design geometry starts on a straight at zero height.

The model reads its own sensors: :meth:`FullCarModel.series` returns the named series
of a run. Strokes and point motions that are not sensors come from the body
coordinates with the exact kinematics of the Tait-Bryan nodes; so do the floor
accelerations along the car (``acc_z_along``: for the rigid car body affine in x between
the sensors, for the flexible one from the frame and modal coordinates).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from exudyn.itemInterface import MarkerBodyPosition, Node1D, ObjectGenericODE2, ObjectMass1D

from ..carbody import carbody_fe, floor_points
from ..constants import G_ACC, POSITIONS
from ..parameters import ModelParams
from ._exu import (ESYM, OVT, ROT_X_TO_Z, Builder, BuiltModel, displacement_input_law,
                   eigen_modes, sparse_matrix, unique_prefix)
from .carbody_ffrf import FlexibleCarbody, add_flexible_carbody
from .fda_fmu_coupling import add_fmu_coordinate_loads, point_motion
from .fda_native import add_native_fda

# Reference heights of the body centres of mass [m]. [A] Every marker lies at the
# height of its body's centre of mass, and every force element acts along global z.
# Then the static preloads create no geometric (pendulum) stiffness in roll and pitch,
# which would need the lateral and longitudinal motion that this vertical model
# holds: the model is a pure vertical model in bounce, pitch and roll, as the study's.
Z_SLEEPER = -0.10       # sleeper with rails
Z_BALLAST = -0.40       # ballast masses
Z_GROUND = -0.70        # ground under the ballast supports
Z_BOGIE = 0.70          # bogie frames
Z_CARBODY = 2.00        # car body

SIDES = (("left", +1.0), ("right", -1.0))


@dataclass
class StaticLoads:
    """Static forces of the symmetric car [N]."""

    secondary: float
    primary: float
    contact: float
    sleeper_support: float
    ballast_support: float

    @classmethod
    def of(cls, p: ModelParams) -> "StaticLoads":
        v, t = p.vehicle, p.track_model
        sec = v.m_carbody * G_ACC / 4
        prim = (v.m_carbody / 2 + v.m_bogie) * G_ACC / 4
        cont = v.total_mass * G_ACC / 8
        sup = cont + (t.m_sleeper + 2 * t.m_rail) * G_ACC / 2
        return cls(sec, prim, cont, sup, sup + t.m_ballast * G_ACC)


def track_matrices(p: ModelParams, loads: StaticLoads):
    """Constant M, K, D and the static force vector of the four track units (16 coordinates).

    Coordinates per wheelset i (offset 4 i): rail-point heights left and right (at
    +-contact_semi_width on the sleeper) and the ballast heights left and right. The
    sleeper with both rails is one rigid body: its bounce is the mean of the rail
    points, its roll their difference over 2 b (b = contact_semi_width).
    """
    v, tm = p.vehicle, p.track_model
    bc, bt = v.contact_semi_width, tm.support_semi_width
    m_sl = tm.m_sleeper + 2 * tm.m_rail
    i_sl = tm.i_sleeper_roll + 2 * tm.m_rail * bc ** 2
    n = 16
    M, K, D = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
    f0 = np.zeros(n)
    for i in range(4):
        o = 4 * i
        T = np.zeros((2, n))                    # [sleeper z, sleeper roll] from the rail points
        T[0, o:o + 2] = 0.5
        T[1, o], T[1, o + 1] = 1 / (2 * bc), -1 / (2 * bc)
        M += T.T @ np.diag([m_sl, i_sl]) @ T
        for si, (_, sy) in enumerate(SIDES):
            e = np.zeros(n)
            e[o + 2 + si] = 1.0                 # this side's ballast
            d = T[0] + sy * bt * T[1] - e       # sleeper support: sleeper point above it - ballast
            M[o + 2 + si, o + 2 + si] += tm.m_ballast
            K += tm.k_sleeper_support * np.outer(d, d) + tm.k_ballast_support * np.outer(e, e)
            D += tm.c_sleeper_support * np.outer(d, d) + tm.c_ballast_support * np.outer(e, e)
            # the contact spring's preload pushes the rail point down with the wheel load;
            # the pre-deflected supports push it up with the same force (and carry the
            # track's own weight, which cancels with its gravity): zero is the static state
            f0[o + si] = loads.contact
    return M, K, D, f0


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
        """Height row of the point at local (x, y) of a Tait-Bryan node (6 coordinates)."""
        o = self.node(node, 6)
        return {o + 2: 1.0, o + 3: y, o + 4: -x}

    def element(self, lower: dict, upper: dict, k: float, c: float, preload: float = 0.0,
                d0: float = 0.0) -> None:
        """A spring-damper (k, c) between two rows; ``preload`` [N] compresses it at d = d0."""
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
        return M, K, D, f

    def add_to(self, mbs) -> int:
        M, K, D, f = self.matrices()
        return mbs.AddObject(ObjectGenericODE2(
            nodeNumbers=list(self.nodes), massMatrix=sparse_matrix(M),
            stiffnessMatrix=sparse_matrix(K), dampingMatrix=sparse_matrix(D),
            forceVector=[float(x) for x in f]))


@dataclass
class FullCarModel(BuiltModel):
    """A built full car: the Exudyn system and what a run needs to drive and read it."""

    builder: Builder
    params: ModelParams
    wheel_x: tuple
    floor_x: dict
    var_names: list                     # symbolic variable per contact (wheelset-major, left/right)
    rate_names: list                    # the same for the rail-height rates (contact damping)
    bodies: dict = field(default_factory=dict)
    nodes: dict = field(default_factory=dict)
    fda_points: list = field(default_factory=list)  # per FDA: car and bogie points and markers
    fdas: list = field(default_factory=list)
    loads: StaticLoads | None = None
    fmu_vars: list = field(default_factory=list)    # per FDA: (car load, bogie load) variables
    fda_mode: str = "none"
    track_nodes: list = field(default_factory=list)
    floor_x_along: np.ndarray | None = None     # the floor points along the car [m]
    flex: FlexibleCarbody | None = None         # the flexible car body (None: rigid)
    network: LinearNetwork | None = None        # the linear springs and the track

    # ------------------------------------------------------------------ results
    def series(self, exc, coupling=None) -> dict:
        """The named result series of a solved run, over the sensor output times (SI).

        Parameters
        ----------
        exc : ngt_fullcar.track.Excitation
            The run's excitation (for the quasi-static part of the floor acceleration
            and the curvature of the layout).
        coupling : FmuCoupling, optional
            The FMU coupling of an ``fda_mode="fmu"`` run (its outputs are series too).

        Returns
        -------
        dict of arrays: ``t`` [s]; per floor position p ``acc_z_p`` (absolute vertical),
        ``acc_z_qs_p`` (quasi-static part of the design geometry), ``acc_z_dyn_p`` (the
        rest), ``acc_z_body_p`` (what a floor accelerometer reads, less 1 g) [m/s^2];
        ``acc_z_along`` (n_t, n_floor_points) the absolute vertical acceleration at the
        floor points ``floor_x_along`` (centre line, rear to front) [m/s^2];
        ``carbody_modal`` (flexible car body: the modal coordinates from the static sag);
        ``carbody_bounce/roll/pitch`` [m, rad]; ``bogie_z`` (2) [m]; ``sec_stroke`` (4,
        from the static state) [m]; ``wheel_force`` (8, compression positive) [N]; with
        an FDA ``fda_s_rel`` = z_pi - z_c [m] and ``fda_plunger_force`` [N] (and more from
        the FMU).
        """
        b = self.builder
        acc = {p: b.stored(f"acc_{p}") for p in POSITIONS}
        t = acc["centre"][:, 0]
        s = {"t": t}
        for p in POSITIONS:
            s[f"acc_z_{p}"] = acc[p][:, 3]
            qs = exc.design_vertical_acceleration(t, self.floor_x[p])
            s[f"acc_z_qs_{p}"] = np.asarray(qs, dtype=float)
            s[f"acc_z_dyn_{p}"] = s[f"acc_z_{p}"] - s[f"acc_z_qs_{p}"]
        xs = np.asarray(self.floor_x_along, dtype=float)
        s["floor_x_along"] = xs
        cb = b.stored("carbody_coords")[:, 1:]
        if self.flex is None:
            # a rigid body's vertical floor acceleration is affine in x (exact kinematics:
            # z'' - x (cos phi sin theta)'' + z_f (cos phi cos theta)''), so the sensors give it
            a = self.floor_x["front"]
            slope = (s["acc_z_front"] - s["acc_z_rear"]) / (2 * a)
            s["acc_z_along"] = s["acc_z_centre"][:, None] + slope[:, None] * xs[None]
        else:
            s["acc_z_along"] = self._elastic_floor_acceleration(xs, cb)
        s["carbody_bounce"], s["carbody_roll"], s["carbody_pitch"] = cb[:, 2], cb[:, 3], cb[:, 4]
        flex = self.flex
        if flex is not None:
            # modal coordinates from the static sag (the elastic motion)
            eta = b.stored("carbody_modal")[:, 1:]
            s["carbody_modal"] = eta - flex.eta0
        # what a floor accelerometer (normal to the floor) reads, less 1 g: the car body rolls
        # with the cant, and in a curve the quasi-static centripetal v^2 kappa (lateral
        # motion is held, so its design value) has a component along the floor normal
        speed = self.params.run.speed
        for p in POSITIONS:
            phi = s["carbody_roll"]
            if flex is not None:  # the local roll includes the twist of the torsion modes
                x = self.floor_x[p]
                phi = phi + eta @ (flex.fe.z_row(x, 1.0) - flex.fe.z_row(x, 0.0))
            if self.params.track.geometry:
                a_y = speed ** 2 * np.asarray(exc.layout.curvature(exc.s(t, self.floor_x[p])),
                                              dtype=float)
            else:
                a_y = np.zeros_like(t)
            s[f"acc_z_body_{p}"] = (s[f"acc_z_{p}"] * np.cos(phi) - a_y * np.sin(phi)
                                    - G_ACC * (1 - np.cos(phi)))
        bogie = [b.stored(f"bogie{j}_coords")[:, 1:] for j in (0, 1)]
        s["bogie_z"] = np.stack([bg[:, 2] for bg in bogie], 1)
        # secondary stroke: car-body point minus bogie point (exact point kinematics)
        strokes = []
        for pt in self.fda_points:
            pz = None if flex is None else eta @ flex.z_row(pt["name"])
            zc = point_motion(cb, pt["car_local"][0], pt["car_local"][1], pz)
            zb = point_motion(bogie[pt["bogie"]], pt["bogie_local"][0], pt["bogie_local"][1])
            strokes.append(zc - zb)
        s["sec_stroke"] = np.stack(strokes, 1)
        s["sec_stroke"] -= s["sec_stroke"][0]
        # compression positive: the wheel load on the rail
        s["wheel_force"] = np.stack([-b.stored(f"contact_{i}{sd}")[:, 3]
                                     for i in range(4) for sd in "lr"], 1)
        if self.fda_mode == "native":
            s["fda_s_rel"] = np.stack([b.stored(f"fda{k}_damper_disp")[:, 3] for k in range(4)], 1)
            # force of the plunger spring on the bogie frame (marker 0 of the spring), + up
            s["fda_plunger_force"] = np.stack([b.stored(f"fda{k}_spring_force")[:, 3]
                                               for k in range(4)], 1)
        elif self.fda_mode == "fmu" and coupling is not None:
            s.update(coupling.series(t))
        return s

    def _elastic_floor_acceleration(self, xs, cb) -> np.ndarray:
        """Vertical acceleration (n_t, len(xs)) of the flexible car body's floor at (x, 0, z_f).

        Exact FFRF kinematics of a point at local (x, 0, z_f + u(x, t)), u = phi(x) . eta:
        z = z_0 - x cos(phi) sin(theta) + (z_f + u) cos(phi) cos(theta), differentiated twice.
        """
        b, fe = self.builder, self.flex.fe
        qd = b.stored("carbody_coords_t")[:, 1:]
        qdd = b.stored("carbody_coords_tt")[:, 1:]
        eta = b.stored("carbody_modal")[:, 1:]
        etad = b.stored("carbody_modal_t")[:, 1:]
        etadd = b.stored("carbody_modal_tt")[:, 1:]
        ph, th, phd, thd, phdd, thdd = cb[:, 3], cb[:, 4], qd[:, 3], qd[:, 4], qdd[:, 3], qdd[:, 4]
        cp, sp, ct, st = np.cos(ph), np.sin(ph), np.cos(th), np.sin(th)
        fdd = (-cp * st * (phd ** 2 + thd ** 2) - 2 * sp * ct * phd * thd - sp * st * phdd
               + cp * ct * thdd)
        h = cp * ct
        hd = -sp * ct * phd - cp * st * thd
        hdd = -h * (phd ** 2 + thd ** 2) + 2 * sp * st * phd * thd - sp * ct * phdd - cp * st * thdd
        rows = np.array([fe.z_row(x, 0.0) for x in xs])           # (n_x, n_modes)
        zf = self.params.vehicle.floor_height
        u, ud, udd = eta @ rows.T, etad @ rows.T, etadd @ rows.T    # (n_t, n_x)
        return (qdd[:, 2:3] - fdd[:, None] * xs[None] + (zf + u) * hdd[:, None]
                + 2 * ud * hd[:, None] + udd * h[:, None])

    # ------------------------------------------------------------------ analysis
    def eigenfrequencies(self):
        """Undamped eigenfrequencies [Hz] and mode shapes of the linearized model at rest.

        Returns (freq_hz, shapes, free) of :func:`ngt_fullcar.model._exu.eigen_modes`.
        """
        if not self.mbs.systemIsConsistent:
            self.mbs.Assemble()
        return eigen_modes(self.builder)

    def dof_index(self, name: str) -> int:
        """ODE2 index of a degree of freedom named as in :func:`ngt_fullcar.linear.full_car`.

        ``carbody_z/roll/pitch``, ``bogie{1,2}_z/roll/pitch``, ``ws{1..4}_z/roll``; with
        the flexible car body ``carbody_bending1``, ``carbody_bending2``, ``carbody_torsion1``
        (the retained modes).
        """
        if self.flex is not None and name.startswith("carbody_") and \
                name[8:] in self.flex.fe.names:
            return self.mbs.GetNodeODE2Index(self.flex.modal_node) + self.flex.fe.names.index(name[8:])
        body, dof = name.rsplit("_", 1)
        if body.startswith("bogie"):
            body = f"bogie{int(body[5:]) - 1}"
        elif body.startswith("ws"):
            body = f"wheelset{int(body[2:]) - 1}"
        return self.mbs.GetNodeODE2Index(self.nodes[body]) + {"z": 2, "roll": 3, "pitch": 4}[dof]


def build_full_car(params: ModelParams, fda_mode: str = "none",
                   symbolic: bool = True) -> FullCarModel:
    """Build the full car.

    Parameters
    ----------
    params : ModelParams
        With ``params.fda`` the FDA at each of the four secondary points (needed unless
        ``fda_mode`` is "none").
    fda_mode : {"none", "native", "fmu"}
        "native" adds four native FDA elements; "fmu" adds vertical point loads at the
        same points (the run couples the FMU forces, see
        :mod:`ngt_fullcar.model.fda_fmu_coupling`).
    symbolic : bool
        Symbolic (C++) user functions, or Python callbacks (debugging, comparison).
    """
    v, ct = params.vehicle, params.contact
    fda = params.fda
    if fda_mode != "none" and fda is None:
        raise ValueError(f"fda_mode {fda_mode!r} needs params.fda")
    b = Builder()
    mbs = b.mbs
    loads = StaticLoads.of(params)
    prefix = unique_prefix("ngt")
    wheel_x = v.wheelset_x
    a = v.bogie_semi_distance
    bogie_x = (a, -a)
    model = FullCarModel(b, params, wheel_x, {"front": a, "centre": 0.0, "rear": -a}, [], [],
                         loads=loads, fda_mode=fda_mode)
    with_rate = ct.c_contact > 0
    cbp = params.carbody
    bs, zf = v.secondary_semi_width, v.floor_height
    model.floor_x_along = floor_points(cbp, v)

    # car body and bogie frames -------------------------------------------------
    flex = None
    if cbp.flexible:
        fe = carbody_fe(cbp, v)
        pts = {f"sec_{j}{side[0]}": (xb, sy * bs, 0.0)
               for j, xb in enumerate(bogie_x) for side, sy in SIDES}
        pts.update({f"floor_{p}": (xf, 0.0, zf) for p, xf in model.floor_x.items()})
        pts.update({f"floor_along{k}": (xf, 0.0, zf) for k, xf in enumerate(model.floor_x_along)})
        flex = add_flexible_carbody(b, fe, [0, 0, Z_CARBODY], pts)
        car, car_n = flex.body, flex.rigid_node
        model.flex = flex
    else:
        car, car_n = b.rigid_body(v.m_carbody, v.i_carbody_roll, v.i_carbody_pitch,
                                  [0, 0, Z_CARBODY], free=("z", "roll", "pitch"))
    model.bodies["carbody"], model.nodes["carbody"] = car, car_n
    net = LinearNetwork()
    net.node(car_n, 6)
    bogies, bogie_n = [], []
    for j, xb in enumerate(bogie_x):
        bo, bo_n = b.rigid_body(v.m_bogie, v.i_bogie_roll, v.i_bogie_pitch, [xb, 0, Z_BOGIE],
                                free=("z", "roll", "pitch"))
        bogies.append(bo)
        bogie_n.append(bo_n)
        model.bodies[f"bogie{j}"], model.nodes[f"bogie{j}"] = bo, bo_n

    # secondary suspension (and FDAs) -------------------------------------------
    for j, xb in enumerate(bogie_x):
        for side, sy in SIDES:
            name = f"sec_{j}{side[0]}"
            m_low = b.point(bogies[j], [0, sy * bs, 0])
            car_local = [xb, sy * bs, 0]
            # the flexible car body's point starts at its static sag u0 (the spring is
            # preloaded there, so the car starts at rest)
            m_up = b.point(car, car_local) if flex is None else flex.marker(b, name)
            u0 = 0.0 if flex is None else flex.static_offset(name)
            car_global = [xb, sy * bs, Z_CARBODY + u0]
            car_row = net.rigid_row(car_n, xb, sy * bs)
            if flex is not None:
                o = net.node(flex.modal_node, flex.fe.n_modes)
                for i, a in enumerate(flex.z_row(name)):
                    car_row[o + i] = float(a)
            bogie_row = net.rigid_row(bogie_n[j], 0.0, sy * bs)
            net.element(bogie_row, car_row, v.k_secondary,
                        v.c_secondary, loads.secondary, u0)
            bogie_local = [0, sy * bs, 0]
            k = len(model.fda_points)
            model.fda_points.append({"car_local": car_local, "car_global": car_global,
                                     "bogie": j, "bogie_local": bogie_local,
                                     "bogie_global": [xb, sy * bs, Z_BOGIE],
                                     "car_marker": m_up, "bogie_marker": m_low,
                                     "car_modal_row": None if flex is None else flex.z_row(name),
                                     "car_static_offset": u0,
                                     "car_terms": net.terms(car_row),
                                     "bogie_terms": net.terms(bogie_row),
                                     "name": name})
            if fda_mode == "native":
                model.fdas.append(add_native_fda(
                    b, car, car_local, car_global, bogies[j], bogie_local,
                    [xb, sy * bs, Z_BOGIE], fda, symbolic, name=f"fda{k}",
                    sensors=("damper_disp", "spring_force"), car_marker=m_up,
                    bogie_marker=m_low, network=net, car_row=car_row))

    # track model B: one linear GenericODE2 ----------------------------------------
    M, K, D, f0 = track_matrices(params, loads)
    tnodes = [mbs.AddNode(Node1D(referenceCoordinates=[0.0])) for _ in range(16)]
    model.track_nodes = tnodes
    net.blocks.append(([net.node(n, 1) for n in tnodes], M, K, D, f0))
    bc, bp, r = v.contact_semi_width, v.primary_semi_width, v.wheel_radius
    rail_markers = []
    for i, xw in enumerate(wheel_x):
        for si, (_, sy) in enumerate(SIDES):
            rb = mbs.AddObject(ObjectMass1D(mass=0.0, nodeNumber=tnodes[4 * i + si],
                                            referencePosition=[xw, sy * bc, Z_SLEEPER],
                                            referenceRotation=ROT_X_TO_Z))
            rail_markers.append(mbs.AddMarker(MarkerBodyPosition(bodyNumber=rb,
                                                                 localPosition=[0, 0, 0])))

    # wheelsets, primary suspension, contact -------------------------------------------
    for i, xw in enumerate(wheel_x):
        j = 0 if i < 2 else 1
        ws, ws_n = b.rigid_body(v.m_wheelset, v.i_wheelset_roll, v.i_wheelset_roll,
                                [xw, 0, r], free=("z", "roll"), constrained=())
        model.bodies[f"wheelset{i}"], model.nodes[f"wheelset{i}"] = ws, ws_n
        for si, (side, sy) in enumerate(SIDES):
            tag = f"{i}{side[0]}"
            # primary spring between the axle box and the bogie frame
            net.element(net.rigid_row(ws_n, 0.0, sy * bp),
                        net.rigid_row(bogie_n[j], xw - bogie_x[j], sy * bp),
                        v.k_primary, v.c_primary, loads.primary)
            # wheel-rail contact with the rail height as input
            var = prefix + f"w{tag}"
            rate_var = prefix + f"dw{tag}" if with_rate else None
            for name in (var, rate_var):
                if name is not None:
                    ESYM.variables.Add(name, 0.0)
                    mbs.variables[name] = 0.0
            model.var_names.append(var)
            model.rate_names.append(rate_var)
            uf = displacement_input_law(b, var, rate_var, symbolic)
            co = b.vertical_spring(rail_markers[2 * i + si], b.point(ws, [0, sy * bc, 0]),
                                   ct.k_contact, ct.c_contact, loads.contact, r - Z_SLEEPER,
                                   user_function=uf)
            b.sensor_object(f"contact_{tag}", co, OVT.Force)

    net.add_to(mbs)
    model.network = net

    if fda_mode == "fmu":
        model.fmu_vars = add_fmu_coordinate_loads(
            b, [(pt["car_terms"], pt["bogie_terms"]) for pt in model.fda_points])

    # sensors (the rest of the series comes from these by exact kinematics) -------------
    # front/centre/rear are sensors; the points along the car come from the coordinates
    # with the exact kinematics (eleven mesh-node sensors would cost 3 % of the run)
    floor = [(f"acc_{pos}", f"floor_{pos}", xf) for pos, xf in model.floor_x.items()]
    for sensor, point, xf in floor:
        if flex is None:
            b.sensor_body(sensor, car, [xf, 0, zf], OVT.Acceleration)
        else:
            flex.sensor(b, sensor, point, OVT.Acceleration)
    b.sensor_node("carbody_coords", car_n, OVT.Coordinates)
    if flex is not None:
        for tag, ovt in (("", OVT.Coordinates), ("_t", OVT.Coordinates_t), ("_tt", OVT.Coordinates_tt)):
            b.sensor_node(f"carbody_modal{tag}", flex.modal_node, ovt)
            if tag:
                b.sensor_node(f"carbody_coords{tag}", car_n, ovt)
    for j in range(2):
        b.sensor_node(f"bogie{j}_coords", model.nodes[f"bogie{j}"], OVT.Coordinates)
    return model
