"""The NGT full car in Exudyn: the Exudyn interpreter of a vehicle description.

``build_vehicle`` reads a ``ngt_fullcar.vehicle.Vehicle`` (the topology of
``ngt_fullcar.vehicle.ngt``) and builds it; each element kind has its builder in
``ngt_fullcar.model.elements``. ``build_full_car`` does it for a parameter set.

Item layout (the benchmark of ``docs/performance.md`` chose it)
---------------------------------------------------------------
* **car body and two bogie frames**: rigid bodies (``NodeRigidBodyRxyz``), free in bounce,
  roll and pitch; yaw held by one coordinate constraint each (roll and pitch together
  couple into yaw); x and y carry no force in this vertical model and stay at zero by
  themselves.
* **flexible car body** (a body with elastic modes in the description): instead of the
  rigid car body one ``ObjectFFRFreducedOrder`` (``ngt_fullcar.model.carbody_ffrf``):
  the same Tait-Bryan reference node with the same held coordinates, plus the modal
  coordinates of the free-free beam modes; every point on it (the secondary springs,
  the FDAs, the floor sensors) sits on an interface node of its mesh, so it moves with
  the elastic shape. It starts at its static sag between the bogies.
* **four wheelsets**: rigid bodies free in bounce and roll, *without* constraints: no
  force acts on their pitch, yaw, x or y, so they stay at zero (recorded as held for the
  eigen analysis).
* **linear network** (``ngt_fullcar.model.network.LinearNetwork``): the primary
  and secondary suspension, the passive FDAs' fluid inertia and track model B are *one*
  ``ObjectGenericODE2`` with constant sparse M, K, D over the body nodes, the plungers
  and the track coordinates (``ngt_fullcar.model.elements.spring``,
  ``ngt_fullcar.model.elements.track``).
* **wheel-rail contact**: a vertical Cartesian spring-damper per wheel with the rail
  height as input (``ngt_fullcar.model.elements.contact``).
* **FDA**: native or as FMU (``ngt_fullcar.model.elements.fda``), which also brings
  the step work of a run (``FullCarModel.tasks``).

The model starts in static equilibrium: every spring carries its static load in the
reference configuration (the car is symmetric), the irregularities fade in over the
first seconds, and the design geometry starts on a straight at zero height.

The model reads its own sensors: ``FullCarModel.series`` returns the named series
of a run. Strokes and point motions that are not sensors come from the body
coordinates with the exact kinematics of the Tait-Bryan nodes; so do the floor
accelerations along the car (``acc_z_along``: for the rigid car body affine in x between
the sensors, for the flexible one from the frame and modal coordinates).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..constants import G_ACC
from ..parameters import ModelParams
from ..vehicle import Vehicle, describe
from ._exu import OVT, Builder, BuiltModel, eigen_modes
from .carbody_ffrf import FlexibleCarbody, add_flexible_carbody
from .elements import BUILDERS, BuildContext
from .elements import fda as fda_elements
from .elements import profile_contact as profile_elements
from .elements.wheelset_contact import normal_force, wheel_forces
from .fda_fmu_coupling import point_motion
from .network import LinearNetwork


@dataclass
class FullCarModel(BuiltModel):
    """A built full car: the Exudyn system and what a run needs to drive and read it."""

    builder: Builder
    params: ModelParams
    vehicle: Vehicle
    wheel_x: tuple
    floor_x: dict
    var_names: list                     # symbolic variable per contact (wheelset-major, left/right)
    rate_names: list                    # the same for the rail-height rates (contact damping)
    bodies: dict = field(default_factory=dict)
    nodes: dict = field(default_factory=dict)
    secondary: list = field(default_factory=list)   # per secondary spring: its points
    fda_points: list = field(default_factory=list)  # per FDA: car and bogie points and markers
    fdas: list = field(default_factory=list)        # the native FDA elements
    contacts: list = field(default_factory=list)    # the contact sensors, in input order
    fmu_vars: list = field(default_factory=list)    # per FDA: (car load, bogie load) variables
    fda_mode: str = "none"
    track_nodes: list = field(default_factory=list)
    floor_x_along: np.ndarray | None = None     # the floor points along the car [m]
    flex: FlexibleCarbody | None = None         # the flexible car body (None: rigid)
    network: LinearNetwork | None = None        # the linear springs and the track
    # the car in 3-D
    lateral_vars: list = field(default_factory=list)  # per wheelset (y_r, y_r') variables
    kappa_c_var: str | None = None                    # curvature at the car-body centre
    curve_vars: list = field(default_factory=list)    # (variable, x) of the curve loads
    wheels: list = field(default_factory=list)        # per wheel: its contact's data
    yaw_dampers: list = field(default_factory=list)   # (name, node)
    profile_contacts: list = field(default_factory=list)  # real profiles: per wheelset
    contact_bank: object = None                       # their compiled law (ContactBank)

    @property
    def three_d(self) -> bool:
        return self.vehicle.model == "3d"

    def input_names(self) -> list:
        """The symbolic variables of the rail inputs, in the columns of RailInputs.block."""
        names = list(self.var_names)
        if any(n is not None for n in self.rate_names):
            names += [n for n in self.rate_names if n is not None]
        if self.three_d:
            names += [v for pair in self.lateral_vars for v in pair]
            names += [self.kappa_c_var] + [v for v, _ in self.curve_vars]
        return names

    @property
    def positions(self) -> tuple:
        """The floor positions of the summary (``front``, ``centre``, ``rear``)."""
        return self.vehicle.positions

    def tasks(self, fmu, step: float, n_steps: int, symbolic: bool = True) -> list:
        """The step work of one run (``ngt_fullcar.model.elements.StepTask``).

        Parameters
        ----------
        fmu : path or None
            The FDA FMU of an ``fda_mode="fmu"`` run (None: ours).
        step : float
            The time step [s].
        n_steps : int
            Steps of the run.
        symbolic : bool
            Whether the model's user functions are symbolic.
        """
        return (fda_elements.tasks(self, fmu, step, n_steps, symbolic)
                + profile_elements.tasks(self, self.input_names()))

    # ------------------------------------------------------------------ results
    def series(self, exc, inputs=None) -> dict:
        """The named result series of a solved run, over the sensor output times (SI).

        Parameters
        ----------
        exc : ngt_fullcar.track.Excitation
            The run's excitation (for the quasi-static part of the floor acceleration
            and the curvature of the layout).
        inputs : ngt_fullcar.track.RailInputs, optional
            The run's rail inputs (the car in 3-D evaluates its wheel forces with them).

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
        native FDAs ``fda_s_rel`` = z_pi - z_c [m] and ``fda_plunger_force`` [N] (the FMU's
        come from its task, ``tasks``).
        """
        b = self.builder
        floors = self.vehicle.floor_sensors
        acc = {fs.position: b.stored(fs.name) for fs in floors}
        POSITIONS = self.positions
        t = acc[POSITIONS[0]][:, 0]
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
        bogies = [bd.name for bd in self.vehicle.bodies if bd.kind == "bogie"]
        bogie = {nm: b.stored(f"{nm}_coords")[:, 1:] for nm in bogies}
        s["bogie_z"] = np.stack([bogie[nm][:, 2] for nm in bogies], 1)
        # secondary stroke: car-body point minus bogie point (exact point kinematics)
        strokes = []
        for pt in self.secondary:
            pz = None if flex is None else eta @ flex.z_row(pt["car"])
            zc = point_motion(cb, pt["car_local"][0], pt["car_local"][1], pz)
            zb = point_motion(bogie[pt["bogie_body"]], pt["bogie_local"][0], pt["bogie_local"][1])
            strokes.append(zc - zb)
        s["sec_stroke"] = np.stack(strokes, 1)
        s["sec_stroke"] -= s["sec_stroke"][0]
        if self.three_d:
            self._series_3d(s, exc, inputs, cb)
        else:
            # compression positive: the wheel load on the rail
            s["wheel_force"] = np.stack([-b.stored(c)[:, 3] for c in self.contacts], 1)
        if self.fda_mode == "native" and self.fda_points:
            pts = self.fda_points
            s["fda_s_rel"] = np.stack([b.stored(f"{pt['name']}_damper_disp")[:, 1 + pt["axis"]]
                                       for pt in pts], 1)
            # force of the plunger spring on the bogie frame (marker 0 of the spring), + up
            s["fda_plunger_force"] = np.stack([b.stored(f"{pt['name']}_spring_force")[:, 1 + pt["axis"]]
                                               for pt in pts], 1)
        return s

    def _series_3d(self, s: dict, exc, inputs, cb) -> None:
        """The lateral series of the car in 3-D (see ``series``).

        ``acc_y_p`` (absolute lateral acceleration of the floor point), ``acc_y_body_p`` and
        ``acc_z_body_p`` (what floor accelerometers read in the car-body frame: the specific
        force R^T (a + g e_z), less 1 g for z; it includes g sin(roll)), ``acc_y_qs_p`` (the
        design's uncompensated lateral acceleration v^2 kappa cos(theta) - g sin(theta),
        theta the cant angle), ``acc_y_dyn_p`` = ``acc_y_body_p`` - ``acc_y_qs_p``; ``x_m``
        (the car-body centre's track position); ``wheelset_y_m`` (relative to the track
        centre line), ``wheelset_yaw_rad``, ``bogie_y_m`` (n, 2); ``Q_N``, ``Y_N`` (n, 8):
        the forces of the rails on the wheels normal to and in the track plane (its roll
        from the rail heights), wheelset-major, left then right; ``wheel_force`` = ``Q_N``.
        """
        b = self.builder
        t = s["t"]
        speed = self.params.run.speed
        h = self.params.solver.step
        k = np.rint(t / h).astype(int)
        u = inputs.at(k, any(n is not None for n in self.rate_names))
        names = self.input_names()
        col = {nm: i for i, nm in enumerate(names)}
        ph, th, ps = cb[:, 3], cb[:, 4], cb[:, 5]
        for fs in self.vehicle.floor_sensors:
            a = b.stored(fs.name)[:, 1:4].copy()
            p = fs.position
            xf = self.floor_x[p]
            # the frame follows the track: add its centripetal acceleration v^2 kappa
            if self.params.track.geometry:
                a[:, 1] += speed ** 2 * np.asarray(exc.layout.curvature(exc.s(t, xf)), dtype=float)
            s[f"acc_y_{p}"] = a[:, 1]
            f = a + np.array([0.0, 0.0, G_ACC])
            fb = np.einsum("nji,nj->ni", _rotation(ph, th, ps), f)     # R^T f
            s[f"acc_y_body_{p}"] = fb[:, 1]
            s[f"acc_z_body_{p}"] = fb[:, 2] - G_ACC
            if self.params.track.geometry:
                kap = np.asarray(exc.layout.curvature(exc.s(t, xf)), dtype=float)
                zl, zr = exc.layout.rail_heights(exc.s(t, xf))
                # the track's roll (positive: left side up); a canted curve banks toward
                # its centre, so the bank's gravity part has the roll's sign
                roll = np.arcsin(np.clip((zl - zr) / (2 * exc.semi_width), -1, 1))
                qs = speed ** 2 * kap * np.cos(roll) + G_ACC * np.sin(roll)
            else:
                qs = np.zeros_like(t)
            s[f"acc_y_qs_{p}"] = qs
            s[f"acc_y_dyn_{p}"] = s[f"acc_y_body_{p}"] - qs
        s["x_m"] = np.asarray(exc.s(t, 0.0), dtype=float)
        kc = u[:, col[self.kappa_c_var]]
        raw, wy, wyaw = [], {}, {}
        for (e, side, ws_node, rail_node, var, rate_var, yr_var, ydr_var, x_ws) in self.wheels:
            wname = e.wheelset
            if wname not in wy:
                q_ws = b.stored(f"{wname}_coords")[:, 1:]
                qd_ws = b.stored(f"{wname}_coords_t")[:, 1:]
                wy[wname] = (q_ws, qd_ws)
            q_ws, qd_ws = wy[wname]
            zr = b.stored(f"rail{rail_node}_coords")[:, 1]
            zrd = b.stored(f"rail{rail_node}_coords_t")[:, 1]
            q = [q_ws[:, i] for i in range(6)] + [zr]
            qd = [qd_ws[:, i] for i in range(6)] + [zrd]
            wd = u[:, col[rate_var]] if rate_var is not None else 0.0
            # Y: the (linear) creep and lateral normal part; Q: the connector's normal force
            _, _, fy = wheel_forces(e, side, speed, x_ws, q, qd, u[:, col[var]], wd,
                                    u[:, col[yr_var]], u[:, col[ydr_var]], kc, m=np)
            _, N = normal_force(e, side, q, qd, u[:, col[var]], wd, u[:, col[yr_var]],
                                u[:, col[ydr_var]], m=np)
            raw.append((N, fy, zr + u[:, col[var]], e.b0))
            wyaw[wname] = (q_ws[:, 1] - u[:, col[yr_var]], q_ws[:, 5])
        # the forces in the track plane: the rails' roll theta from their heights
        Q, Y = [], []
        for k in range(0, len(raw), 2):
            (nl, fl, zl, b0), (nr, fr, zr_, _) = raw[k], raw[k + 1]
            th = np.arcsin(np.clip((zl - zr_) / (2 * b0), -1.0, 1.0))
            ct, st = np.cos(th), np.sin(th)
            for n_, f_ in ((nl, fl), (nr, fr)):
                Y.append(f_ * ct + n_ * st)
                Q.append(n_ * ct - f_ * st)
        if self.profile_contacts:
            Q, Y, wyaw = self._profile_contact_series(u, col, kc, s)
        s["Q_N"], s["Y_N"] = np.stack(Q, 1), np.stack(Y, 1)
        s["wheel_force"] = s["Q_N"]
        s["wheelset_y_m"] = np.stack([v[0] for v in wyaw.values()], 1)
        s["wheelset_yaw_rad"] = np.stack([v[1] for v in wyaw.values()], 1)
        bogies = [bd.name for bd in self.vehicle.bodies if bd.kind == "bogie"]
        s["bogie_y_m"] = np.stack([b.stored(f"{nm}_coords")[:, 2] for nm in bogies], 1)
        s["carbody_y"], s["carbody_yaw"] = cb[:, 1], cb[:, 5]

    def _profile_contact_series(self, u, col, kc, s):
        """Q and Y per wheel, and per wheelset its lateral shift in the rail plane and yaw,
        from the real-profile law (``ngt_fullcar.model.elements.profile_contact.
        ContactBank``) on the stored coordinates; also ``contact_angle_rad`` (n, 8),
        ``lifted`` (n, 8) and the creepages ``xi_x``, ``xi_y`` (n, 8)."""
        b, bank = self.builder, self.contact_bank
        Q, Y, wyaw, ang, lift, xx, xy, tg, aoa = [], [], {}, [], [], [], [], [], []
        n = len(kc)
        for i, (e, heights, yr, ydr) in enumerate(self.profile_contacts):
            q_ws = b.stored(f"{e.wheelset}_coords")[:, 1:]
            qd_ws = b.stored(f"{e.wheelset}_coords_t")[:, 1:]
            zr = [b.stored(f"rail{node}_coords")[:, 1] for _, _, node in heights]
            zrd = [b.stored(f"rail{node}_coords_t")[:, 1] for _, _, node in heights]
            q = np.column_stack([q_ws, zr[0], zr[1]])
            qd = np.column_stack([qd_ws, zrd[0], zrd[1]])
            (vl, rl, _), (vr, rr, _) = heights
            rate = [u[:, col[r_]] if r_ is not None else np.zeros(n) for r_ in (rl, rr)]
            uu = np.column_stack([u[:, col[vl]], u[:, col[vr]], rate[0], rate[1],
                                  u[:, col[yr]], u[:, col[ydr]], kc])
            _, diag = bank.series(i, q, qd, uu)
            for j in range(2):
                Q.append(diag[:, j, 0])
                Y.append(diag[:, j, 1])
                xx.append(diag[:, j, 2])
                xy.append(diag[:, j, 3])
                lift.append(diag[:, j, 5])
                ang.append(np.arctan(diag[:, j, 7]))
                # the wear number T gamma: creep forces times creepages [N]
                tg.append(-(diag[:, j, 8] * diag[:, j, 2] + diag[:, j, 9] * diag[:, j, 3]))
            wyaw[e.wheelset] = (diag[:, 0, 6], q_ws[:, 5])
            # the angle of attack: the wheelset's yaw against the local track direction
            aoa.append(q_ws[:, 5] - kc * self.vehicle.body(e.wheelset).position[0])
        s["contact_angle_rad"] = np.stack(ang, 1)
        s["wheel_lifted"] = np.stack(lift, 1)
        s["xi_x"], s["xi_y"] = np.stack(xx, 1), np.stack(xy, 1)
        s["t_gamma_N"] = np.stack(tg, 1)
        s["angle_of_attack_rad"] = np.stack(aoa, 1)
        return Q, Y, wyaw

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
    def damped_eigenvalues(self, max_hz: float = 60.0) -> np.ndarray:
        """Eigenvalues [1/s] of Exudyn's own linearization at the initial state, least damped
        first (Im >= 0, |Im| / 2 pi < ``max_hz``).

        ``ComputeLinearizedSystem`` differentiates the residual numerically (the symbolic
        contact forces too) into M, K and D; the held coordinates are taken out.
        """
        mbs = self.mbs
        if not mbs.systemIsConsistent:
            mbs.Assemble()
        M, K, D = (np.asarray(A) for A in mbs.ComputeLinearizedSystem())
        held = {mbs.GetNodeODE2Index(n) + c for n, c in self.builder.held}
        free = [i for i in range(M.shape[0]) if i not in held]
        M, K, D = (A[np.ix_(free, free)] for A in (M, K, D))
        n = len(free)
        A = np.block([[np.zeros((n, n)), np.eye(n)],
                      [-np.linalg.solve(M, K), -np.linalg.solve(M, D)]])
        lam = np.linalg.eigvals(A)
        lam = lam[(lam.imag >= -1e-9) & (np.abs(lam.imag) < 2 * np.pi * max_hz)]
        return lam[np.argsort(-lam.real)]

    def eigenfrequencies(self):
        """Undamped eigenfrequencies [Hz] and mode shapes of the linearized model at rest.

        Returns (freq_hz, shapes, free) of ``ngt_fullcar.model._exu.eigen_modes``.
        """
        if not self.mbs.systemIsConsistent:
            self.mbs.Assemble()
        return eigen_modes(self.builder)

    def dof_index(self, name: str) -> int:
        """ODE2 index of a degree of freedom named as in ``ngt_fullcar.linear.assemble``.

        ``<body>_<coordinate>``: ``carbody_z/roll/pitch``, ``bogie{1,2}_z/roll/pitch``,
        ``ws{1..4}_z/roll``; with the flexible car body ``carbody_bending1``,
        ``carbody_bending2``, ``carbody_torsion1`` (the retained modes).
        """
        if self.flex is not None and name.startswith("carbody_") and \
                name[8:] in self.flex.fe.names:
            return self.mbs.GetNodeODE2Index(self.flex.modal_node) + self.flex.fe.names.index(name[8:])
        body, dof = name.rsplit("_", 1)
        return self.mbs.GetNodeODE2Index(self.nodes[body]) + COORD_INDEX[dof]


#: the coordinate of a Tait-Bryan node of each coordinate name
COORD_INDEX = {"x": 0, "y": 1, "z": 2, "roll": 3, "pitch": 4, "yaw": 5}


def _held(free: tuple, model: str) -> tuple:
    """The held coordinates that need a constraint.

    In the vertical model every element acts along z between points at the bodies'
    centres of mass, so no force reaches a held x, y or yaw, and they stay at zero by
    themselves; only the yaw of a body that rolls *and* pitches must be constrained
    (roll and pitch together couple into yaw).
    """
    if model == "vertical":
        return ("yaw",) if {"roll", "pitch"} <= set(free) and "yaw" not in free else ()
    return tuple(c for c in COORD_INDEX if c not in free)


def build_vehicle(veh: Vehicle, params: ModelParams, fda_mode: str = "none",
                  symbolic: bool = True) -> FullCarModel:
    """Build a vehicle description in Exudyn.

    Parameters
    ----------
    veh : Vehicle
        The description (``ngt_fullcar.vehicle.describe``).
    params : ModelParams
        The parameters it was described from (the run reads them).
    fda_mode : {"none", "native", "fmu"}
        How its FDA elements enter: not at all, as native elements, or as generalized
        loads that an FMU coupling drives (``FullCarModel.tasks``).
    symbolic : bool
        Symbolic (C++) user functions, or Python callbacks (debugging, comparison).

    Returns
    -------
    FullCarModel
    """
    if fda_mode != "none" and not any(isinstance(e, fda_elements.FdaElement) for e in veh.elements):
        raise ValueError(f"fda_mode {fda_mode!r} needs params.fda")
    ctx = BuildContext(veh, params, fda_mode, symbolic)
    b = ctx.b
    floor_x = {s.position: veh.point(s.point).local[0] for s in veh.floor_sensors}
    model = FullCarModel(b, params, veh, tuple(i.x for i in veh.inputs[0::2]), floor_x, [], [],
                         fda_mode=fda_mode)
    model.floor_x_along = np.asarray(veh.floor_x_along, dtype=float)
    ctx.model = model
    ctx.rails = {}
    # bodies -----------------------------------------------------------------------
    for bd in veh.bodies:
        if bd.flexible is not None:
            pts = {p.name: p.local for p in veh.points if p.body == bd.name}
            flex = add_flexible_carbody(b, bd.flexible, list(bd.position), pts)
            obj, node = flex.body, flex.rigid_node
            ctx.flex, ctx.flex_body, model.flex = flex, bd.name, flex
        else:
            obj, node = b.rigid_body(bd.mass, bd.inertia[0], bd.inertia[1], list(bd.position),
                                     free=bd.free, i_yaw=bd.inertia[2],
                                     constrained=_held(bd.free, veh.model))
        ctx.objects[bd.name], ctx.nodes[bd.name] = obj, node
        model.bodies[bd.name], model.nodes[bd.name] = obj, node
        if bd.kind == "carbody":
            ctx.net.node(node, 6)
    # elements, in the description's order -------------------------------------------
    for e in veh.elements:
        BUILDERS[type(e)].build(ctx, e)
    ctx.net.add_to(ctx.mbs)
    model.network = ctx.net
    for mod in dict.fromkeys(BUILDERS.values()):
        if hasattr(mod, "finish"):
            mod.finish(ctx)
    # sensors (the rest of the series comes from these by exact kinematics) -------------
    # front/centre/rear are sensors; the points along the car come from the coordinates
    # with the exact kinematics (eleven mesh-node sensors would cost 3 % of the run)
    car = veh.carbody
    car_n = ctx.nodes[car.name] if car is not None else None
    for fs in veh.floor_sensors:
        if ctx.on_flexible(fs.point):
            ctx.flex.sensor(b, fs.name, fs.point, OVT.Acceleration)
        else:
            b.sensor_body(fs.name, ctx.objects[car.name], ctx.local(fs.point), OVT.Acceleration)
    if car is not None:
        b.sensor_node("carbody_coords", car_n, OVT.Coordinates)
    if model.flex is not None:
        for tag, ovt in (("", OVT.Coordinates), ("_t", OVT.Coordinates_t),
                         ("_tt", OVT.Coordinates_tt)):
            b.sensor_node(f"carbody_modal{tag}", model.flex.modal_node, ovt)
            if tag:
                b.sensor_node(f"carbody_coords{tag}", car_n, ovt)
    for bd in veh.bodies:
        if bd.kind == "bogie":
            b.sensor_node(f"{bd.name}_coords", ctx.nodes[bd.name], OVT.Coordinates)
    if veh.model == "3d":
        if car is not None:
            b.sensor_node("carbody_coords_t", car_n, OVT.Coordinates_t)
        for bd in veh.bodies:
            if bd.kind == "wheelset":
                b.sensor_node(f"{bd.name}_coords", ctx.nodes[bd.name], OVT.Coordinates)
                b.sensor_node(f"{bd.name}_coords_t", ctx.nodes[bd.name], OVT.Coordinates_t)
        for node in ctx.rail_nodes.values():
            b.sensor_node(f"rail{node}_coords", node, OVT.Coordinates)
            b.sensor_node(f"rail{node}_coords_t", node, OVT.Coordinates_t)
    return model


def _rotation(ph, th, ps) -> np.ndarray:
    """R = R_x(phi) R_y(theta) R_z(psi) of Tait-Bryan angles over time, (n, 3, 3)."""
    cx, sx, cy, sy, cz, sz = np.cos(ph), np.sin(ph), np.cos(th), np.sin(th), np.cos(ps), np.sin(ps)
    R = np.empty(ph.shape + (3, 3))
    R[..., 0, 0], R[..., 0, 1], R[..., 0, 2] = cy * cz, -cy * sz, sy
    R[..., 1, 0] = sx * sy * cz + cx * sz
    R[..., 1, 1] = -sx * sy * sz + cx * cz
    R[..., 1, 2] = -sx * cy
    R[..., 2, 0] = -cx * sy * cz + sx * sz
    R[..., 2, 1] = cx * sy * sz + sx * cz
    R[..., 2, 2] = cx * cy
    return R


def build_full_car(params: ModelParams, fda_mode: str = "none",
                   symbolic: bool = True) -> FullCarModel:
    """Build the NGT full car of ``params`` (``ngt_fullcar.vehicle.describe``).

    Parameters
    ----------
    params : ModelParams
        With ``params.fda`` the FDA at each of the four secondary points (needed unless
        ``fda_mode`` is "none").
    fda_mode : {"none", "native", "fmu"}
        "native" adds four native FDA elements; "fmu" adds their forces as generalized
        loads (the run couples the FMU forces, see
        ``ngt_fullcar.model.fda_fmu_coupling``).
    symbolic : bool
        Symbolic (C++) user functions, or Python callbacks (debugging, comparison).
    """
    if fda_mode != "none" and not params.has_fda:
        raise ValueError(f"fda_mode {fda_mode!r} needs an FDA in params")
    veh = describe(params if fda_mode != "none" else params.replace(fda=None))
    return build_vehicle(veh, params, fda_mode, symbolic)


def passive_fda_mode(veh) -> str:
    """``native`` if the description has a yaw or lateral FDA (passive: no step work), else
    ``none``: the fda_mode of a free response on ideal track and of a linearization."""
    return ("native" if any(isinstance(e, fda_elements.FdaElement) and e.group != "secondary"
                            for e in veh.elements) else "none")
