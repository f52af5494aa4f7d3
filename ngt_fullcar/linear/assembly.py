"""Assembly of linear systems: the quarter cars, and the full car from its description.

``assemble`` is the linear interpreter of a ``ngt_fullcar.vehicle.Vehicle``:
it numbers the free coordinates of the bodies, then the internal coordinates of the
elements (track, then plungers), then the modal coordinates of a flexible car body, and
writes each element's M, C, K and input terms with its own, linearized point
kinematics (small rotations about the centre of mass):

* ``u_x = x - y psi + z theta``, ``u_y = y + x psi - z phi``, ``u_z = z + y phi - x theta``
  for a point at body-local (x, y, z), with roll phi, pitch theta and yaw psi;
* a point of a flexible car body also moves by its modal deflection along z.

The Exudyn builder reads the same description with the exact kinematics of its
Tait-Bryan nodes; the tests compare the two (tests/test_model_fullcar.py,
tests/test_vehicle.py).

Conventions: x forward, y left, z up; SI. A wheel at position x_i along the car sees
the track at s = s0 + v t + x_i. Contact: the force on the wheel is
k (r + z_rail - z_wheel) (+ c d/dt of it): the irregularity r lifts the wheel relative
to the rail. FDA: z_pi and z_c absolute; c_fda acts on v_rel = z_pi' - z_c'.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import reference
from ..constants import G_ACC, SECONDARY_POINTS
from ..fda import FDAParams
from ..parameters import (CarbodyParams, ContactParams, ModelParams, TrackModelParams,
                          VehicleParams)
from ..paramtools import check_choice
from ..vehicle import (GROUND, AntiRollBar, Body, BumpStop, CurveLoad, FdaElement, ProfileContact,
                       SpringDamper, TrackModelB, Vehicle, WheelRailContact, WheelsetContact,
                       YawDamper, describe)
from .lti import CFda, LinearSystem, Output, eliminate_dof  # noqa: F401 - eliminate_dof re-exported


# ==========================================================================
# quarter cars (docs/study.md section 3)
# ==========================================================================

@dataclass(frozen=True)
class RoadQuarterCar:
    """Automotive quarter car of the study's Table 3.1 (SI units)."""

    name: str = "road car (Table 3.1)"
    #: car-body (sprung) mass [kg]
    m_c: float = reference.ROAD_CAR["m_c"]
    #: wheel (unsprung) mass [kg]
    m_w: float = reference.ROAD_CAR["m_w"]
    #: tyre stiffness [N/m]
    k_w: float = reference.ROAD_CAR["k_w"]
    #: suspension stiffness [N/m]
    k_c: float = reference.ROAD_CAR["k_c"]
    #: suspension damping [N s/m]
    c_c: float = reference.ROAD_CAR["c_c"]
    #: FDA damping the literature assumed [N s/m] (Table 3.1, "FDA stiffness" 720 Ns/m)
    c_fda_literature: float = reference.ROAD_CAR["c_fda_literature"]


@dataclass(frozen=True)
class RailQuarterCar:
    """Rail quarter car: quarter car body, half bogie frame, one wheelset (SI)."""

    name: str
    #: quarter car-body mass [kg]
    m_c: float
    #: half bogie-frame mass [kg]
    m_b: float
    #: wheelset mass [kg]
    m_w: float
    #: primary stiffness per wheelset [N/m]
    k_p: float
    #: primary damping per wheelset [N s/m]
    c_p: float
    #: secondary stiffness [N/m]
    k_s: float
    #: secondary damping [N s/m]
    c_s: float


def road_car() -> RoadQuarterCar:
    """The automotive quarter car of Table 3.1."""
    return RoadQuarterCar()


def manchester_benchmark_1_quarter() -> RailQuarterCar:
    """Manchester benchmark vehicle 1 as a quarter car, Table 4.3."""
    return RailQuarterCar("Manchester benchmark 1 (Table 4.3)", **reference.MB1_QUARTER)


def ngt_quarter_car() -> RailQuarterCar:
    """NGT running gear quarter car, Table 4.10."""
    return RailQuarterCar("NGT quarter car (Table 4.10)", **reference.NGT_QUARTER)


#: the quarter cars of the study: road car (Table 3.1), Manchester benchmark 1
#: (Table 4.3) and one quarter of the NGT car (Table 4.10)
QUARTER_CARS = ("road", "mb1", "ngt")


def quarter_car_data(car: str) -> RoadQuarterCar | RailQuarterCar:
    """The data set of a quarter car: ``road``, ``mb1`` or ``ngt``."""
    check_choice("car", car, QUARTER_CARS)
    return {"road": road_car, "mb1": manchester_benchmark_1_quarter, "ngt": ngt_quarter_car}[car]()


def _fda_blocks(fda: FDAParams):
    """(M 2x2 over [z_c, z_pi] incl. plunger mass, k_pi)."""
    return fda.M_total, fda.k_pi


def road_quarter_car(car: RoadQuarterCar | None = None, fda: FDAParams | None = None,
                     c_fda: CFda | None = None) -> LinearSystem:
    """Road quarter car, Eq. 2.44 with the (1 - alpha)^2 correction.

    DOFs [z_c, z_pi, z_w] with an FDA, [z_c, z_w] without. The FDA frame is on
    the car body, its plunger spring k_pi goes to the wheel. Input: road height
    z_0 [m] under the tyre (force k_w z_0 on the wheel).

    Parameters
    ----------
    car : RoadQuarterCar, default Table 3.1
    fda : FDAParams, optional
    c_fda : float or callable, optional
        Linear FDA damping [N s/m]; default the literature's 720 N s/m.
    """
    car = car or road_car()
    if fda is None:
        M = np.diag([car.m_c, car.m_w])
        C = np.array([[car.c_c, -car.c_c], [-car.c_c, car.c_c]])
        K = np.array([[car.k_c, -car.k_c], [-car.k_c, car.k_c + car.k_w]])
        names, groups = ["z_c", "z_w"], ["carbody bounce", "wheel bounce"]
        D = np.zeros((2, 2))
    else:
        mf, kpi = _fda_blocks(fda)
        M = np.array([[car.m_c + mf[0, 0], mf[0, 1], 0],
                      [mf[1, 0], mf[1, 1], 0],
                      [0, 0, car.m_w]])
        C = np.array([[car.c_c, 0, -car.c_c], [0, 0, 0], [-car.c_c, 0, car.c_c]])
        K = np.array([[car.k_c, 0, -car.k_c],
                      [0, kpi, -kpi],
                      [-car.k_c, -kpi, car.k_c + kpi + car.k_w]])
        D = np.array([[1.0, -1, 0], [-1, 1, 0], [0, 0, 0]])
        names, groups = ["z_c", "z_pi", "z_w"], ["carbody bounce", "plunger", "wheel bounce"]
    n = len(names)
    B_u = np.zeros((n, 1))
    B_u[-1, 0] = car.k_w
    sysm = LinearSystem(M, C, K, names, groups, ["z_0"], np.zeros(1), np.zeros(1),
                        B_u, np.zeros((n, 1)), np.zeros((n, 1)), D,
                        c_fda=car.c_fda_literature if c_fda is None else c_fda,
                        fda=fda, name=car.name)
    masses = {"z_c": car.m_c, "z_w": car.m_w}
    sysm.gravity = np.array([-G_ACC * masses.get(nm, 0.0) for nm in names])
    _quarter_outputs(sysm, tyre=(names.index("z_w"), car.k_w, 0.0))
    return sysm


def rail_quarter_car(car: RailQuarterCar, fda: FDAParams | None = None, *,
                     k_g: float | None = None, c_g: float = 0.0,
                     c_fda: CFda = 0.0, placement: str = "secondary") -> LinearSystem:
    """Rail quarter car on a ground contact k_g/c_g, Eq. 2.46-2.48 corrected.

    DOFs [z_c, z_pi, z_b, z_w] with an FDA parallel to the secondary suspension
    (Eq. 2.48 as corrected in docs/study.md section 3, K[z_b, z_pi] = -k_pi),
    [z_c, z_b, z_w] without (Eq. 2.46, with the secondary suspension between car
    body and bogie and the primary between bogie and wheelset; the study's print
    of Eq. 2.46 swaps the s/p labels). With ``placement="primary"`` (Eq. 2.47):
    DOFs [z_c, z_b, z_pi, z_w], FDA frame on the bogie, plunger spring to the
    wheelset, c_fda on z_pi - z_b. The input z_0 [m] acts through the contact:
    force k_g z_0 + c_g z_0' on the wheel.

    Parameters
    ----------
    car : RailQuarterCar
    fda : FDAParams, optional
    k_g : float, optional
        Contact stiffness of the wheelset [N/m]; default 2 x ContactParams().k_contact
        (two wheels per wheelset).
    c_g : float
        Contact damping of the wheelset [N s/m].
    c_fda : float or callable
        Linear FDA damping [N s/m].
    placement : "secondary" (default) or "primary"
    """
    k_g = 2 * ContactParams().k_contact if k_g is None else k_g
    mc, mb, mw = car.m_c, car.m_b, car.m_w
    ks, cs, kp, cp = car.k_s, car.c_s, car.k_p, car.c_p
    if placement not in ("secondary", "primary"):
        raise ValueError(f"placement must be 'secondary' or 'primary', not {placement!r}")
    if fda is not None and placement == "primary":
        mf, kpi = _fda_blocks(fda)
        # Eq. 2.47, DOFs [z_c, z_b, z_pi, z_w]
        M = np.array([[mc, 0, 0, 0],
                      [0, mb + mf[0, 0], mf[0, 1], 0],
                      [0, mf[1, 0], mf[1, 1], 0],
                      [0, 0, 0, mw]])
        C = np.array([[cs, -cs, 0, 0],
                      [-cs, cs + cp, 0, -cp],
                      [0, 0, 0, 0],
                      [0, -cp, 0, cp + c_g]])
        K = np.array([[ks, -ks, 0, 0],
                      [-ks, ks + kp, 0, -kp],
                      [0, 0, kpi, -kpi],
                      [0, -kp, -kpi, kp + kpi + k_g]])
        D = np.zeros((4, 4))
        D[np.ix_([1, 2], [1, 2])] = [[1, -1], [-1, 1]]
        names = ["z_c", "z_b", "z_pi", "z_w"]
    elif fda is None:
        M = np.diag([mc, mb, mw])
        C = np.array([[cs, -cs, 0], [-cs, cs + cp, -cp], [0, -cp, cp + c_g]])
        K = np.array([[ks, -ks, 0], [-ks, ks + kp, -kp], [0, -kp, kp + k_g]])
        names = ["z_c", "z_b", "z_w"]
        D = np.zeros((3, 3))
    else:
        mf, kpi = _fda_blocks(fda)
        M = np.array([[mc + mf[0, 0], mf[0, 1], 0, 0],
                      [mf[1, 0], mf[1, 1], 0, 0],
                      [0, 0, mb, 0],
                      [0, 0, 0, mw]])
        C = np.array([[cs, 0, -cs, 0],
                      [0, 0, 0, 0],
                      [-cs, 0, cs + cp, -cp],
                      [0, 0, -cp, cp + c_g]])
        K = np.array([[ks, 0, -ks, 0],
                      [0, kpi, -kpi, 0],
                      [-ks, -kpi, ks + kpi + kp, -kp],   # corrected: -k_pi (study: +k_pi)
                      [0, 0, -kp, kp + k_g]])
        D = np.zeros((4, 4))
        D[np.ix_([0, 1], [0, 1])] = [[1, -1], [-1, 1]]
        names = ["z_c", "z_pi", "z_b", "z_w"]
    n = len(names)
    iw = names.index("z_w")
    B_u, B_v = np.zeros((n, 1)), np.zeros((n, 1))
    B_u[iw, 0], B_v[iw, 0] = k_g, c_g
    groups = [_QC_GROUPS[nm] for nm in names]
    sysm = LinearSystem(M, C, K, names, groups, ["z_0"], np.zeros(1), np.zeros(1),
                        B_u, B_v, np.zeros((n, 1)), D, c_fda=c_fda, fda=fda, name=car.name)
    masses = {"z_c": mc, "z_b": mb, "z_w": mw}
    sysm.gravity = np.array([-G_ACC * masses.get(nm, 0.0) for nm in names])
    _quarter_outputs(sysm, tyre=(iw, k_g, c_g),
                     frame="z_b" if (fda is not None and placement == "primary") else "z_c")
    return sysm


_QC_GROUPS = {"z_c": "carbody bounce", "z_pi": "plunger", "z_b": "bogie bounce",
              "z_w": "wheelset bounce", "z_s": "track sleeper", "z_bal": "track ballast"}


def rail_quarter_car_track(car: RailQuarterCar, fda: FDAParams | None = None, *,
                           track: TrackModelParams | None = None,
                           k_contact: float | None = None, c_contact: float = 0.0,
                           c_fda: CFda = 0.0, placement: str = "secondary") -> LinearSystem:
    """Rail quarter car on moving track model B, as the study's Dymola quarter car.

    The track under the wheelset (docs/study.md section 3): rail + sleeper mass
    m_sleeper + 2 m_rail (690 + 2 x 20 kg) on the sleeper support 2 k23 / 2 c23
    (2 x 1.15e8 N/m, 2 x 1.7e6 N s/m), ballast 2 m_ballast (2 x 15000 kg) on the
    ballast support 2 k3 / 2 c3 (2 x 5.6e9, 2 x 2e6), i.e. both rails of a
    track model B in bounce. The irregularity u [m] is a displacement between the
    wheel and the rail.

    Contact choice: the study's Dymola model inserts the irregularity as a
    relative position between wheel and rail (Fig. 4.7b), i.e. a RIGID contact;
    that is the default here (``k_contact=None``): the rail follows the wheel,
    z_rail = z_w - u, and its mass joins the wheelset DOF. Give ``k_contact``
    (per wheel [N/m], e.g. ContactParams().k_contact = 1.51e9) for a contact
    spring 2 k_contact per wheelset, as in the full car; below 20 Hz the two
    differ by far less than 1 %.

    DOFs: those of ``rail_quarter_car`` (``placement`` as there), then
    ``z_s`` (spring contact only) and ``z_bal``.

    Parameters
    ----------
    car : RailQuarterCar
        The quarter car.
    fda : FDAParams, optional
        The FDA (None: none).
    track : TrackModelParams, optional
        The track model B parameters (default ``TrackModelParams()``).
    k_contact : float, optional
        Contact stiffness per wheel [N/m] (None: rigid contact).
    c_contact : float
        Contact damping per wheel [N s/m] (spring contact only).
    c_fda : float or callable
        Linear FDA damping [N s/m].
    placement : str
        "secondary" (default) or "primary", as in ``rail_quarter_car``.
    """
    track = track or TrackModelParams()
    k_spring = 2 * (ContactParams().k_contact if k_contact is None else k_contact)
    base = rail_quarter_car(car, fda, k_g=k_spring, c_g=2 * c_contact if k_contact else 0.0,
                            c_fda=c_fda, placement=placement)
    n0 = base.n
    n = n0 + 2
    iw, i_s, ib = base.dof("z_w"), n0, n0 + 1
    M = np.zeros((n, n)); C = np.zeros((n, n)); K = np.zeros((n, n))
    M[:n0, :n0], C[:n0, :n0], K[:n0, :n0] = base.M, base.C, base.K
    D = np.zeros((n, n)); D[:n0, :n0] = base.D_fda
    kq, cq = base.B_u[iw, 0], base.B_v[iw, 0]
    # contact spring: wheel - sleeper (the wheel side kq is already in base.K)
    K[iw, i_s] = K[i_s, iw] = -kq
    C[iw, i_s] = C[i_s, iw] = -cq
    m_s = track.m_sleeper + 2 * track.m_rail
    k23, c23 = 2 * track.k_sleeper_support, 2 * track.c_sleeper_support
    k3, c3 = 2 * track.k_ballast_support, 2 * track.c_ballast_support
    M[i_s, i_s], M[ib, ib] = m_s, 2 * track.m_ballast
    K[i_s, i_s] = kq + k23
    C[i_s, i_s] = cq + c23
    K[i_s, ib] = K[ib, i_s] = -k23
    C[i_s, ib] = C[ib, i_s] = -c23
    K[ib, ib], C[ib, ib] = k23 + k3, c23 + c3
    B_u, B_v = np.zeros((n, 1)), np.zeros((n, 1))
    B_u[iw, 0], B_u[i_s, 0] = kq, -kq
    B_v[iw, 0], B_v[i_s, 0] = cq, -cq
    names = base.dof_names + ["z_s", "z_bal"]
    sysm = LinearSystem(M, C, K, names, [_QC_GROUPS[nm] for nm in names], ["u"],
                        np.zeros(1), np.zeros(1), B_u, B_v, np.zeros((n, 1)), D,
                        c_fda=c_fda, fda=fda, name=car.name + " on track B")
    masses = {"z_c": car.m_c, "z_b": car.m_b, "z_w": car.m_w, "z_s": m_s,
              "z_bal": 2 * track.m_ballast}
    sysm.gravity = np.array([-G_ACC * masses.get(nm, 0.0) for nm in names])
    _quarter_outputs(sysm, tyre=None,
                     frame="z_b" if (fda is not None and placement == "primary") else "z_c")
    # contact force on the wheel (+ up): kq (u + z_s - z_w) + cq d/dt(...)
    row = np.zeros(n); row[i_s], row[iw] = 1.0, -1.0
    sysm.outputs["contact_force"] = Output(kq * row, np.array([kq]), cq * row,
                                           np.array([cq]), unit="N")
    if k_contact is None:
        # rigid contact: z_s = z_w - u, eliminate z_s; the contact force on the
        # wheel is then the rail's reaction F = -(m_s z_s'' + k23 (z_s - z_bal)
        # + c23 (z_s' - z_bal')) with z_s = z_w - u
        del sysm.outputs["contact_force"]
        sysm = eliminate_dof(sysm, "z_s", "z_w", input_index=0, coeff=-1.0)
        iww, ibal = sysm.dof("z_w"), sysm.dof("z_bal")
        rk = np.zeros(sysm.n); rk[iww], rk[ibal] = -k23, k23
        rc = np.zeros(sysm.n); rc[iww], rc[ibal] = -c23, c23
        rm = np.zeros(sysm.n); rm[iww] = -m_s
        sysm.outputs["contact_force"] = Output(rk, np.array([k23]), rc, np.array([c23]), "N",
                                               rm, np.array([m_s]))
        sysm.name = car.name + " on track B (rigid contact)"
    return sysm


def _quarter_outputs(sysm: LinearSystem, tyre, frame: str = "z_c"):
    """Standard outputs of a quarter car: every DOF, fda_rel (z_pi - frame), contact force."""
    n, n_in = sysm.n, len(sysm.input_names)
    for i, nm in enumerate(sysm.dof_names):
        row = np.zeros(n); row[i] = 1.0
        sysm.outputs[nm] = Output(row, np.zeros(n_in))
    if "z_pi" in sysm.dof_names:
        row = np.zeros(n); row[sysm.dof("z_pi")], row[sysm.dof(frame)] = 1.0, -1.0
        sysm.outputs["fda_rel"] = Output(row, np.zeros(n_in))
    if tyre is not None:
        iw, k, c = tyre
        row = np.zeros(n); row[iw] = -1.0
        sysm.outputs["contact_force"] = Output(k * row, np.array([k]), c * row,
                                               np.array([c]), unit="N")



# ==========================================================================
# the full car: the linear interpreter of a Vehicle
# ==========================================================================

#: linear names of the DOFs of a body's coordinates
_DOF_SUFFIX = {"x": "x", "y": "y", "z": "z", "roll": "roll", "pitch": "pitch", "yaw": "yaw"}
_GROUP = {("carbody", "z"): "carbody bounce", ("carbody", "pitch"): "carbody pitch",
          ("carbody", "roll"): "carbody roll", ("bogie", "z"): "bogie bounce",
          ("bogie", "pitch"): "bogie pitch", ("bogie", "roll"): "bogie roll",
          ("wheelset", "z"): "wheelset bounce", ("wheelset", "roll"): "wheelset roll",
          ("carbody", "y"): "carbody lateral", ("carbody", "yaw"): "carbody yaw",
          ("bogie", "y"): "bogie lateral", ("bogie", "yaw"): "bogie yaw",
          ("wheelset", "y"): "wheelset lateral", ("wheelset", "yaw"): "wheelset yaw"}


class _Assembly:
    """Bookkeeping of ``assemble``: DOF numbering, matrices, point kinematics."""

    def __init__(self, veh: Vehicle):
        self.veh = veh
        self.names: list[str] = []
        self.groups: list[str] = []
        self.index: dict = {}           # (body, coordinate) -> DOF
        for b in veh.bodies:
            for c in b.free:
                self.index[(b.name, c)] = self.add(f"{b.name}_{_DOF_SUFFIX[c]}",
                                                   _GROUP.get((b.kind, c), f"{b.kind} {c}"))

    def add(self, name: str, group: str) -> int:
        self.names.append(name)
        self.groups.append(group)
        return len(self.names) - 1

    def start(self, n_in: int) -> None:
        n = self.n = len(self.names)
        self.M, self.C, self.K, self.D = (np.zeros((n, n)) for _ in range(4))
        self.B_u, self.B_v = np.zeros((n, n_in)), np.zeros((n, n_in))
        self.grav = np.zeros(n)

    def unit(self, i: int) -> np.ndarray:
        g = np.zeros(self.n)
        g[i] = 1.0
        return g

    def body_rows(self, body: Body, local) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(u_x, u_y, u_z) rows of a point at ``local`` on ``body`` (small rotations)."""
        x, y, z = local
        rows = [np.zeros(self.n) for _ in range(3)]
        terms = {"x": ((0, 1.0),), "y": ((1, 1.0),), "z": ((2, 1.0),),
                 "roll": ((1, -z), (2, y)), "pitch": ((0, z), (2, -x)),
                 "yaw": ((0, -y), (1, x))}
        for c, contrib in terms.items():
            i = self.index.get((body.name, c))
            if i is None:
                continue
            for axis, a in contrib:
                rows[axis][i] += a
        if body.flexible is not None:
            rows[2][self.modal[body.name]] += body.flexible.z_row(x, y)
        return tuple(rows)

    def point_rows(self, point: str):
        p = self.veh.point(point)
        if p.body == GROUND:
            return tuple(np.zeros(self.n) for _ in range(3))
        return self.body_rows(self.veh.body(p.body), p.local)

    def geometric_stiffness(self, point: str, fz: float) -> None:
        """K of a constant vertical force ``fz`` at ``point``: -fz times the Hessian of the
        point's height in the body's rotation coordinates (Tait-Bryan x-y-z at zero).

        z_p = z + R[2] . p with R = R_x(phi) R_y(theta) R_z(psi):
        d2/dphi2 = d2/dtheta2 = -z_l, d2/dphi dpsi = x_l, d2/dtheta dpsi = y_l, the rest 0.
        """
        p = self.veh.point(point)
        if p.body == GROUND or fz == 0.0:
            return
        x, y, z = p.local
        idx = {c: self.index.get((p.body, c)) for c in ("roll", "pitch", "yaw")}
        H = {("roll", "roll"): -z, ("pitch", "pitch"): -z, ("roll", "yaw"): x,
             ("yaw", "roll"): x, ("pitch", "yaw"): y, ("yaw", "pitch"): y}
        for (c1, c2), h in H.items():
            if idx[c1] is not None and idx[c2] is not None and h != 0.0:
                self.K[idx[c1], idx[c2]] -= fz * h

    def spring(self, g: np.ndarray, k: float, c: float) -> None:
        self.K += k * np.outer(g, g)
        self.C += c * np.outer(g, g)


def assemble(veh: Vehicle, c_fda: CFda = 0.0, speed: float | None = None) -> LinearSystem:
    """The linear system of a vehicle description.

    Parameters
    ----------
    veh : Vehicle
        A description (``ngt_fullcar.vehicle.describe``).
    c_fda : float or callable
        The FDAs' linear damping [N s/m], constant or a function of omega.
    speed : float, optional
        The running speed [m/s] of the creep forces (the car in 3-D); default the
        description's ``speed``.

    Returns
    -------
    LinearSystem
        DOFs named ``<body>_<coordinate>`` (``carbody_z``, ``bogie1_pitch``, ``ws3_roll``),
        ``plunger_<tag>``, ``sleeper<i>_z``, ``sleeper<i>_roll``, ``ballast<i>_L``/``_R``
        (i = 1..4) and the flexible car body's ``carbody_<mode>``; inputs ``r_L1``,
        ``r_R1``, ... (the rail under each wheel, wheelset-major); outputs
        ``floor_<position>``, ``floor_along<k>``, ``secondary_<tag>``, ``fda_rel_<tag>``,
        ``contact_force_<L|R><i>`` [N] and every DOF.
    """
    asm = _Assembly(veh)
    fdas = veh.of_kind(FdaElement)
    sec_fdas = [e for e in fdas if e.c_linear is None]
    tracks = veh.of_kind(TrackModelB)
    track_dofs = {}
    for t in tracks:
        i = int(t.wheelset[2:])
        track_dofs[t.name] = [asm.add(f"sleeper{i}_z", "sleeper bounce"),
                              asm.add(f"sleeper{i}_roll", "sleeper roll"),
                              asm.add(f"ballast{i}_L", "ballast"),
                              asm.add(f"ballast{i}_R", "ballast")]
    plunger = {e.name: asm.add(f"plunger_{e.tag}", "plunger") for e in fdas}
    yaw_node = {e.name: asm.add(f"{e.name}_x", "yaw damper") for e in veh.of_kind(YawDamper)}
    asm.modal = {}
    for b in veh.bodies:
        if b.flexible is not None:
            fe = b.flexible
            asm.modal[b.name] = np.array([asm.add(f"{b.name}_{m}", f"carbody {md.kind}")
                                          for m, md in zip(fe.names, fe.modes)])
    n_in = len(veh.inputs) + len(veh.track_inputs)
    asm.start(n_in)
    speed = speed if speed is not None else veh.speed
    n = asm.n
    zero_u = np.zeros(n_in)
    outputs: dict[str, Output] = {}
    # bodies
    for b in veh.bodies:
        inertia = {"x": b.mass, "y": b.mass, "z": b.mass, "roll": b.inertia[0],
                   "pitch": b.inertia[1], "yaw": b.inertia[2]}
        for c in b.free:
            i = asm.index[(b.name, c)]
            asm.M[i, i] = inertia[c]
        if (b.name, "z") in asm.index:
            asm.grav[asm.index[(b.name, "z")]] = -G_ACC * b.mass
        if b.flexible is not None:
            Mm, Km, Cm = b.flexible.modal_matrices()
            ix = np.ix_(asm.modal[b.name], asm.modal[b.name])
            asm.M[ix] += Mm
            asm.K[ix] += Km
            asm.C[ix] += Cm
    # track units
    rail = {}
    for t in tracks:
        s_z, s_r, b_l, b_r = track_dofs[t.name]
        tp, bc = t.params, t.contact_semi_width
        yt = tp.support_semi_width
        m_sl = tp.m_sleeper + 2 * tp.m_rail
        i_sl = tp.i_sleeper_roll + 2 * tp.m_rail * yt ** 2   # the rails above the supports
        asm.M[s_z, s_z], asm.M[s_r, s_r] = m_sl, i_sl
        asm.M[b_l, b_l] = asm.M[b_r, b_r] = tp.m_ballast
        asm.grav[s_z] = -G_ACC * m_sl
        asm.grav[b_l] = asm.grav[b_r] = -G_ACC * tp.m_ballast
        for sgn, bal in ((1.0, b_l), (-1.0, b_r)):
            asm.spring(asm.unit(s_z) + sgn * yt * asm.unit(s_r) - asm.unit(bal),
                       tp.k_sleeper_support, tp.c_sleeper_support)
            asm.spring(asm.unit(bal), tp.k_ballast_support, tp.c_ballast_support)
            rail[(t.name, sgn)] = asm.unit(s_z) + sgn * bc * asm.unit(s_r)
    # springs, FDAs, contacts
    inputs = {inp.name: k for k, inp in enumerate(veh.inputs)}
    secondary = [e for e in veh.of_kind(SpringDamper) if e.group == "secondary"]
    for e in veh.elements:
        if isinstance(e, SpringDamper):
            up, low = asm.point_rows(e.upper), asm.point_rows(e.lower)
            for d in range(3):
                if e.k[d] or e.c[d]:
                    asm.spring(up[d] - low[d], e.k[d], e.c[d])
            if e.preload:       # the preload stays vertical: geometric stiffness
                asm.geometric_stiffness(e.upper, e.preload)
                asm.geometric_stiffness(e.lower, -e.preload)
            if e in secondary:
                tag = SECONDARY_POINTS[secondary.index(e)]
                outputs[f"secondary_{tag}"] = Output(up[2] - low[2], zero_u.copy())
        elif isinstance(e, FdaElement):
            ax = np.asarray(e.axis, float)
            g_c = sum(ax[d] * r for d, r in enumerate(asm.point_rows(e.car)))
            g_b = sum(ax[d] * r for d, r in enumerate(asm.point_rows(e.bogie)))
            e_pi = asm.unit(plunger[e.name])
            G = np.vstack([g_c, e_pi])                 # [z_c(point), z_pi]
            asm.M += G.T @ e.fda.M_total @ G
            asm.K += e.fda.k_pi * np.outer(e_pi - g_b, e_pi - g_b)
            if e.c_linear is None:      # the secondary FDAs: c_fda(omega) of the analysis
                asm.D += np.outer(e_pi - g_c, e_pi - g_c)
            else:                       # yaw, lateral: linearized at its stated amplitude
                asm.C += e.c_linear * np.outer(e_pi - g_c, e_pi - g_c)
            outputs[f"fda_rel_{e.tag}"] = Output(e_pi - g_c, zero_u.copy())
            outputs[f"fda_force_{e.tag}"] = Output(-e.fda.k_pi * (e_pi - g_b), zero_u.copy(),
                                                   unit="N")
        elif isinstance(e, WheelRailContact):
            inp = veh.inputs[inputs[e.input]]
            k_in = inputs[e.input]
            g_q = asm.point_rows(e.wheel)[2] - rail[(e.track, 1.0 if inp.side > 0 else -1.0)]
            asm.spring(g_q, e.k, e.c)
            # V = 1/2 k (g_q . q - r)^2 -> Q = -k g_q g_q^T q + k g_q r: +k r on the wheel
            asm.B_u[:, k_in] += e.k * g_q
            asm.B_v[:, k_in] += e.c * g_q
            e_u = np.zeros(n_in)
            e_u[k_in] = 1.0
            outputs[f"contact_force_{_input_label(inp)}"] = Output(
                -e.k * g_q, e.k * e_u, -e.c * g_q, e.c * e_u, unit="N")
        elif isinstance(e, WheelsetContact):
            _wheelset_contact(asm, e, rail, inputs, len(veh.inputs), speed, outputs)
        elif isinstance(e, ProfileContact):
            # real profiles: the equivalent cone of EN 15302 with Kalker's linear creep
            _wheelset_contact(asm, e.as_conical(), rail, inputs, len(veh.inputs), speed, outputs)
        elif isinstance(e, YawDamper):
            g_b = asm.point_rows(e.bogie)[0]
            g_c = asm.point_rows(e.car)[0]
            s_ = asm.unit(yaw_node[e.name])
            asm.M[yaw_node[e.name], yaw_node[e.name]] += e.m
            asm.K += e.k * np.outer(s_ - g_b, s_ - g_b)
            asm.C += e.c * np.outer(g_c - s_, g_c - s_)
            outputs[f"{e.name}_force"] = Output(-e.k * (s_ - g_b), zero_u.copy(), unit="N")
        elif isinstance(e, AntiRollBar):
            g = asm.unit(asm.index[(e.upper, "roll")]) - asm.unit(asm.index[(e.lower, "roll")])
            asm.K += e.k * np.outer(g, g)
        elif isinstance(e, (BumpStop, CurveLoad)):
            pass    # inactive within its clearance / quasi-static design geometry
    for s in veh.floor_sensors:
        rows = asm.point_rows(s.point)
        outputs[s.point] = Output(rows[2], zero_u.copy())
        if "y" in s.axes:
            outputs[f"{s.point}_y"] = Output(rows[1], zero_u.copy())
            # what a lateral floor accelerometer reads (in the car-body frame): y'' + g phi,
            # a "displacement"-kind output (-w^2 y + g phi)
            phi = asm.unit(asm.index[(veh.point(s.point).body, "roll")])
            outputs[f"{s.point}_y_body"] = Output(G_ACC * phi, zero_u.copy(), qdd=rows[1],
                                                  unit="m/s^2")
    car = veh.carbody
    for k, x in enumerate(veh.floor_x_along if car is not None else ()):
        outputs[f"floor_along{k}"] = Output(asm.body_rows(car, (x, 0.0, veh.floor_height))[2],
                                            zero_u.copy())
    for i, nm in enumerate(asm.names):
        outputs[nm] = Output(asm.unit(i), zero_u.copy())
    input_x = np.array([inp.x for inp in veh.inputs] + [t.x for t in veh.track_inputs], float)
    input_side = np.array([inp.side for inp in veh.inputs] + [0.0] * len(veh.track_inputs), float)
    kinds = np.array(["z"] * len(veh.inputs) + ["y"] * len(veh.track_inputs))
    names = ([f"r_{_input_label(inp)}" for inp in veh.inputs]
             + [f"y_{int(t.wheelset[2:])}" for t in veh.track_inputs])
    flexible = car is not None and car.flexible is not None
    name = veh.name + (" (flexible car body)" if flexible else "")
    return LinearSystem(asm.M, asm.C, asm.K, asm.names, asm.groups, names, input_x, input_side,
                        asm.B_u, asm.B_v, np.zeros((n, n_in)), asm.D, c_fda=c_fda,
                        outputs=outputs, gravity=asm.grav, fda=sec_fdas[0].fda if sec_fdas else None,
                        name=name, input_kind=kinds)


def _wheelset_contact(asm: "_Assembly", e: WheelsetContact, rail: dict, inputs: dict,
                      n_heights: int, speed: float | None, outputs: dict) -> None:
    """The linear wheel-rail contact of one wheelset (conical wheels, knife-edge rails).

    Per wheel s = +1 (left), -1 (right), at the contact point (0, s b0, -r0) of the
    wheelset (linear theory, the forces of
    ``ngt_fullcar.vehicle.elements.WheelsetContact``):

    * normal load N = N0 + k d (+ c d'), d = z_rail + w - z - s b0 phi + s lam (y - y_r),
      acting up on the wheelset (z, and roll with the arm s b0), down on the rail;
    * the lateral part of the normal force on the cone, -N0 (s lam + phi): the
      gravitational stiffness W lam / b0 with phi = lam y / b0;
    * creepages xi_x = -s b0 psi'/v - s lam (y - y_r) / r0, xi_y = y'/v - psi and, with
      spin, phi_s = psi'/v - s lam / r0; creep forces F_x = -f11 xi_x,
      F_y = -f22 xi_y - f23 phi_s, M_z = f23 xi_y - f33 phi_s;
    * moments of these forces about the wheelset's centre at the contact point: the roll
      moment r0 F_y of the lateral forces at rail level, the yaw moment -s b0 F_x, and the
      gravitational angular stiffness -2 N0 lam b0 of the lateral normal components;
      the roll term -2 b0 lam N0 of their vertical lever.

    The linear model leaves out the curve's creepage terms (it is about the straight
    track and its irregularities).
    """
    if speed is None or speed <= 0:
        raise ValueError("the car in 3-D needs its speed (Vehicle.speed) for the creep forces")
    ws = e.wheelset
    iy, iz, iphi, ipsi = (asm.index[(ws, c)] for c in ("y", "z", "roll", "yaw"))
    k_yr = n_heights + [t.name for t in asm.veh.track_inputs].index(e.lateral)
    lam, r0, b0, N0, v = e.lam, e.r0, e.b0, e.load, speed
    K, C, Bu, Bv = asm.K, asm.C, asm.B_u, asm.B_v
    for s_, inp in zip((1.0, -1.0), e.inputs):
        k_in = inputs[inp]
        # normal load: its gradient g (over q) and where it acts, a (z, roll, rail)
        g = rail[(e.track, s_)].copy()
        g[iz] -= 1.0
        g[iphi] -= s_ * b0
        g[iy] += s_ * lam
        a = -rail[(e.track, s_)].copy()
        a[iz] += 1.0
        a[iphi] += s_ * b0
        K -= e.k * np.outer(a, g)
        C -= e.c * np.outer(a, g)
        Bu[:, k_in] += e.k * a
        Bv[:, k_in] += e.c * a
        Bu[:, k_yr] += e.k * a * (-s_ * lam)
        Bv[:, k_yr] += e.c * a * (-s_ * lam)
        # lateral part of the normal force, -N0 (s lam + phi), at the contact point
        K[iy, iphi] += N0
        # the static part -s lam N0 on its levers: the contact point rises by s b0 phi
        # (roll) and moves back by s b0 psi (yaw): both destabilizing
        K[iphi, iphi] -= b0 * lam * N0
        K[ipsi, ipsi] -= b0 * lam * N0
        # lateral creep (at rail level: roll moment r0 F_y)
        for row, arm in ((iy, 1.0), (iphi, r0)):
            C[row, iy] += arm * e.f22 / v
            K[row, ipsi] -= arm * e.f22
            if e.spin:
                C[row, ipsi] += arm * e.f23 / v
        # longitudinal creep: yaw moment -s b0 F_x
        C[ipsi, ipsi] += e.f11 * b0 ** 2 / v
        K[ipsi, iy] += e.f11 * b0 * lam / r0
        Bu[ipsi, k_yr] += e.f11 * b0 * lam / r0
        if e.spin:    # spin moment M_z = f23 xi_y - f33 psi'/v (the static parts cancel)
            C[ipsi, iy] -= e.f23 / v
            K[ipsi, ipsi] += e.f23
            C[ipsi, ipsi] += e.f33 / v
            # the static spin force s f23 lam / r0 on the same levers
            K[iphi, iphi] += b0 * e.f23 * lam / r0
            K[ipsi, ipsi] += b0 * e.f23 * lam / r0
        label = f"{'L' if s_ > 0 else 'R'}{int(ws[2:])}"
        e_u = np.zeros(len(asm.B_u[0]))
        e_u[k_in] = 1.0
        e_u[k_yr] = -s_ * lam
        outputs[f"contact_force_{label}"] = Output(e.k * g, e.k * e_u, e.c * g, e.c * e_u,
                                                   unit="N")


def _input_label(inp) -> str:
    """``L1``, ``R1``, ...: the side and the wheelset number of a wheel input."""
    return f"{'L' if inp.side > 0 else 'R'}{int(inp.wheelset[2:])}"


def full_car(vehicle: VehicleParams | None = None, track: TrackModelParams | None = None,
             contact: ContactParams | None = None, fda: FDAParams | None = None,
             c_fda: CFda = 0.0, carbody: CarbodyParams | None = None) -> LinearSystem:
    """Linear full car: car body on two bogies, four wheelsets, track model B under each.

    The NGT car's description (``ngt_fullcar.vehicle.describe``, vertical model) read
    by ``assemble``. With ``carbody`` flexible the car body's modal coordinates
    ``carbody_bending1``, ... are added; ``fda`` puts an FDA at each secondary point
    (plungers ``plunger_FL``, ``_FR``, ``_RL``, ``_RR``).

    Parameters
    ----------
    vehicle, track, contact, carbody : parameter sets (default: the NGT defaults)
    fda : FDAParams, optional
    c_fda : float or callable
        The FDAs' linear damping [N s/m], constant or a function of omega.

    Returns
    -------
    LinearSystem
        See ``assemble`` for its DOFs, inputs and outputs.
    """
    p = ModelParams(vehicle=vehicle or VehicleParams(), track_model=track or TrackModelParams(),
                    contact=contact or ContactParams(), fda=fda,
                    carbody=carbody or CarbodyParams())
    return assemble(describe(p), c_fda)
