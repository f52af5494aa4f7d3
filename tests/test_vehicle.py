"""The vehicle as data: the description, and its two interpreters against independent references.

References: the car's weight (masses x g, by hand), rotation matrices of scipy (for the
linear interpreter's point kinematics), Exudyn's own markers (for the Exudyn
interpreter), and the rules of a well-formed description.
"""

import exudyn as exu
import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.spatial.transform import Rotation

from ngt_fullcar import linear as L
from ngt_fullcar.constants import G_ACC
from ngt_fullcar.fda import PRESETS
from ngt_fullcar.model._exu import OVT
from ngt_fullcar.model.fullcar import build_vehicle
from ngt_fullcar.parameters import CarbodyParams, ModelParams
from ngt_fullcar.vehicle import (Body, FdaElement, Point, SpringDamper, TrackModelB, Vehicle,
                                 WheelRailContact, describe)


def test_the_static_preloads_carry_the_car():
    """Sum of the contact preloads = the car's weight; secondary = the car body's; primary =
    car body plus bogie frames (masses of VehicleParams times g, by hand)."""
    p = ModelParams()
    v = p.vehicle
    veh = describe(p)
    sec = [e for e in veh.of_kind(SpringDamper) if e.group == "secondary"]
    prim = [e for e in veh.of_kind(SpringDamper) if e.group == "primary"]
    contacts = veh.of_kind(WheelRailContact)
    assert (len(sec), len(prim), len(contacts)) == (4, 8, 8)
    weight = (v.m_carbody + 2 * v.m_bogie + 4 * v.m_wheelset) * G_ACC
    assert_allclose(sum(e.preload for e in contacts), weight, rtol=1e-12)
    assert_allclose(sum(e.preload for e in sec), v.m_carbody * G_ACC, rtol=1e-12)
    assert_allclose(sum(e.preload for e in prim), (v.m_carbody + 2 * v.m_bogie) * G_ACC,
                    rtol=1e-12)


def test_the_description_has_the_layout_of_the_car():
    p = ModelParams(fda=PRESETS["case5"])
    v = p.vehicle
    veh = describe(p)
    assert [b.name for b in veh.bodies] == ["carbody", "bogie1", "bogie2", "ws1", "ws2", "ws3",
                                           "ws4"]
    assert [i.x for i in veh.inputs[0::2]] == list(v.wheelset_x)
    assert [i.side for i in veh.inputs[:2]] == [1.0, -1.0]
    assert veh.positions == ("front", "centre", "rear")
    fdas = veh.of_kind(FdaElement)
    assert [f.tag for f in fdas] == ["FL", "FR", "RL", "RR"]
    # each FDA sits beside a secondary spring, between the same two points
    sec = [e for e in veh.of_kind(SpringDamper) if e.group == "secondary"]
    assert [(f.car, f.bogie) for f in fdas] == [(s.upper, s.lower) for s in sec]
    # the secondary points in the global frame: (+-a, +-b_s) on the car body
    a, bs = v.bogie_semi_distance, v.secondary_semi_width
    xy = [veh.global_point(s.upper)[:2] for s in sec]
    assert xy == [(a, bs), (a, -bs), (-a, bs), (-a, -bs)]
    # every body is a wheelset, a bogie or the car body; every element names known points
    for e in veh.elements:
        for name in ("lower", "upper", "car", "bogie", "wheel"):
            if hasattr(e, name):
                veh.point(getattr(e, name))
    assert len(veh.of_kind(TrackModelB)) == 4


def test_a_malformed_description_is_refused():
    b = Body("b", "carbody", 1.0, (1.0, 1.0, 1.0), (0.0, 0.0, 0.0), ("z",))
    with pytest.raises(ValueError, match="unknown coordinates"):
        Body("c", "carbody", 1.0, (1.0, 1.0, 1.0), (0.0, 0.0, 0.0), ("heave",))
    with pytest.raises(ValueError, match="unknown body"):
        Vehicle("v", "vertical", (b,), (Point("p", "nobody", (0, 0, 0)),), (), (), ())
    with pytest.raises(ValueError, match="body names must be unique"):
        Vehicle("v", "vertical", (b, b), (), (), (), ())
    with pytest.raises(ValueError, match="point names must be unique"):
        Vehicle("v", "vertical", (b,), (Point("p", "b", (0, 0, 0)), Point("p", "b", (1, 0, 0))),
                (), (), ())


def test_linear_point_rows_are_the_derivative_of_the_rotation():
    """u = R(roll, pitch, yaw) p - p, R from scipy (intrinsic x-y-z, Exudyn's Tait-Bryan):
    the linear interpreter's rows are its first derivative at zero, to O(eps)."""
    b = Body("b", "bogie", 1.0, (1.0, 1.0, 1.0), (0.0, 0.0, 0.0),
             ("x", "y", "z", "roll", "pitch", "yaw"))
    veh = Vehicle("v", "3d", (b,), (Point("p", "b", (1.3, -0.7, 0.45)),), (), (), ())
    asm = L.assembly._Assembly(veh)
    asm.start(0)
    asm.modal = {}
    rows = np.array(asm.point_rows("p"))          # (3, 6): u_x, u_y, u_z per coordinate
    p = np.array([1.3, -0.7, 0.45])
    eps = 1e-7
    for k in range(6):
        q = np.zeros(6)
        q[k] = eps
        R = Rotation.from_euler("XYZ", q[3:]).as_matrix()
        u = q[:3] + R @ p - p
        # first-order: the error is O(eps^2 |p|) = 1e-14, far below 1e-6 eps
        assert_allclose(rows[:, k] * eps, u, atol=1e-6 * eps, err_msg=f"coordinate {k}")


def test_exudyn_points_sit_where_the_description_puts_them():
    """Every marker the Exudyn interpreter made (FDA and secondary points) is at the
    description's global point; the flexible car body's at its static sag."""
    for cb in (CarbodyParams(), CarbodyParams(model="flexible")):
        p = ModelParams(fda=PRESETS["case2"], carbody=cb)
        veh = describe(p)
        m = build_vehicle(veh, p, "native")
        m.mbs.Assemble()
        for pt in m.fda_points:
            for side in ("car", "bogie"):
                pos = m.mbs.GetMarkerOutput(pt[f"{side}_marker"], OVT.Position,
                                            configuration=exu.ConfigurationType.Initial)
                el = next(e for e in veh.of_kind(FdaElement) if e.name == pt["name"])
                ref = np.array(veh.global_point(getattr(el, side)))
                if side == "car":
                    ref[2] += pt["car_static_offset"]
                # the initial configuration (the sag in the modal coordinates): exact
                assert_allclose(pos, ref, atol=1e-12, err_msg=f"{pt['name']} {side} ({cb.model})")
                if side == "car" and cb.model == "flexible":
                    assert abs(pt["car_static_offset"]) > 1e-4    # the sag is really there
        m.release()


def test_the_linear_interpreter_is_the_full_car():
    """full_car() is assemble(describe()): the same system, entry by entry."""
    p = ModelParams(fda=PRESETS["case4"], carbody=CarbodyParams(model="flexible", torsion=True))
    a = L.full_car(p.vehicle, p.track_model, p.contact, p.fda, carbody=p.carbody)
    b = L.assemble(describe(p))
    for name in ("M", "C", "K", "D_fda", "B_u", "B_v"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert a.dof_names == b.dof_names


def test_the_3d_description_follows_its_layout():
    """The car in 3-D as docs/model/lateral.md lays it out, element by element, from the
    parameters (LateralParams, VehicleParams): seat positions (x at the bogie pivots and
    axles, y at the semi-spacings, z at the given heights above the rail), each element's
    stiffness and damping along its axes, the inputs under the wheels, one curve load per
    body with its mass; and with yaw dampers, anti-roll bar and bump stops switched off,
    none of them."""
    from ngt_fullcar.vehicle import AntiRollBar, BumpStop, CurveLoad, WheelsetContact, YawDamper
    p = ModelParams.from_dict({"lateral": {"model": "3d"}})
    v, lt = p.vehicle, p.lateral
    veh = describe(p)
    a, r0 = v.bogie_semi_distance, v.wheel_radius
    g = veh.global_point

    def near(name, xyz):
        assert_allclose(g(name), xyz, atol=1e-12, err_msg=name)
    for j, xb in enumerate((a, -a)):
        for side, sy in (("l", 1.0), ("r", -1.0)):
            t = f"{j}{side}"
            near(f"sec_{t}_car", (xb, sy * v.secondary_semi_width, lt.z_secondary_top))
            near(f"sec_{t}_bogie", (xb, sy * v.secondary_semi_width, lt.z_secondary_bottom))
            near(f"sech_{t}_car", (xb, sy * v.secondary_semi_width, lt.z_secondary_lateral))
            near(f"sech_{t}_bogie", (xb, sy * v.secondary_semi_width, lt.z_secondary_lateral))
            near(f"yd_{t}_car", (xb, sy * lt.yaw_damper_semi_width, lt.z_yaw_damper))
            near(f"yd_{t}_bogie", (xb, sy * lt.yaw_damper_semi_width, lt.z_yaw_damper))
        near(f"bump_{j}_car", (xb, 0.0, lt.z_secondary_lateral))
        near(f"bump_{j}_bogie", (xb, 0.0, lt.z_secondary_lateral))
    zp = lt.z_primary_lateral if lt.z_primary_lateral is not None else r0
    for i, xw in enumerate(v.wheelset_x):
        for side, sy in (("l", 1.0), ("r", -1.0)):
            t = f"{i}{side}"
            near(f"prim_{t}_ws", (xw, sy * v.primary_semi_width, r0))
            near(f"prim_{t}_bogie", (xw, sy * v.primary_semi_width, lt.z_primary_top))
            near(f"primh_{t}_ws", (xw, sy * v.primary_semi_width, zp))
            near(f"primh_{t}_bogie", (xw, sy * v.primary_semi_width, zp))
    for sd in veh.of_kind(SpringDamper):
        want = {"primary": ((0, 0, v.k_primary), (0, 0, v.c_primary)),
                "primary lateral": ((lt.k_px, lt.k_py, 0), (lt.c_px, lt.c_py, 0)),
                "secondary lateral": ((lt.k_sx, lt.k_sy, 0), (lt.c_sx, lt.c_sy, 0))}.get(sd.group)
        if want:
            assert_allclose([sd.k, sd.c], want, rtol=1e-12, err_msg=sd.name)
            if sd.group != "primary":
                assert sd.preload == 0.0
    groups = [sd.group for sd in veh.of_kind(SpringDamper)]
    assert (groups.count("primary"), groups.count("primary lateral"),
            groups.count("secondary lateral")) == (8, 8, 4)
    # one element per side (c_yd, k_yd, m_yd are the sums of the n_yd dampers of a side)
    assert [(e.k, e.c, e.m) for e in veh.of_kind(YawDamper)] == [(lt.k_yd, lt.c_yd, lt.m_yd)] * 4
    assert len(veh.of_kind(AntiRollBar)) == 2 and len(veh.of_kind(BumpStop)) == 2
    assert {e.k for e in veh.of_kind(AntiRollBar)} == {lt.k_arb}
    assert {(e.gap, e.k) for e in veh.of_kind(BumpStop)} == {(lt.bump_stop_gap, lt.k_bump_stop)}
    wi = list(veh.inputs)
    assert [(w.x, w.y) for w in wi] == [(xw, s * v.contact_semi_width) for xw in v.wheelset_x
                                         for s in (1.0, -1.0)]
    assert [t.x for t in veh.track_inputs] == list(v.wheelset_x)
    loads = {e.body: (e.mass, e.x) for e in veh.of_kind(CurveLoad)}
    assert loads == {b.name: (b.mass, b.position[0]) for b in veh.bodies}
    wc = veh.of_kind(WheelsetContact)
    cc = veh.meta["creep"]
    assert [(e.f11, e.f22, e.f23, e.f33, e.spin) for e in wc] == [(cc.f11, cc.f22, cc.f23, cc.f33,
                                                                   p.wheelrail.spin)] * 4
    assert all(e.track == f"track{i}" and e.wheelset == f"ws{i + 1}" for i, e in enumerate(wc))
    assert veh.speed == p.run.speed
    assert_allclose(veh.floor_height, lt.z_floor - lt.z_carbody, rtol=1e-12)
    for fs in veh.floor_sensors:
        assert_allclose(g(fs.point)[2], lt.z_floor, atol=1e-12)
    # switched off, they are not there
    q = ModelParams.from_dict({"lateral": {"model": "3d", "c_yd": 0.0, "k_arb": 0.0,
                                           "k_bump_stop": 0.0}})
    veh0 = describe(q)
    assert not veh0.of_kind(YawDamper) and not veh0.of_kind(AntiRollBar) and not veh0.of_kind(BumpStop)


def test_the_3d_car_has_a_rigid_car_body():
    """The flexible car body is refused for the car in 3-D, in one line that says so."""
    p = ModelParams.from_dict({"lateral": {"model": "3d"}})
    from ngt_fullcar.vehicle.ngt import describe_3d
    with pytest.raises(ValueError, match="the car in 3-D has a rigid car body"):
        describe_3d(p.replace(carbody=CarbodyParams(model="flexible")))


def test_a_car_on_tabulated_contact_carries_each_wheelsets_contact():
    """The NGT car with Polach's creep on the cone's tables (wheelrail.creep = polach):
    each wheelset's ProfileContact has the topology of the conical car's WheelsetContact
    (names, track unit, rail inputs, lateral input, in the same order), the wheel radius
    and contact semi-width of the vehicle, the contact's stiffness and damping, the static
    wheel load, the friction, G = E / (2 (1 + nu)), the creep law and spin flag, the cone
    as its equivalent conicity, and Kalker's coefficients of ``wheelrail.creep_coefficients``
    at the static load (within 1e-9)."""
    from ngt_fullcar.vehicle.elements.profile_contact import ProfileContact
    from ngt_fullcar.vehicle.elements.wheelset_contact import WheelsetContact
    from ngt_fullcar.wheelrail import creep_coefficients
    base = {"lateral": {"model": "3d"}, "contact": {"c_contact": 1.5e5},
            "wheelrail": {"spin": True, "friction": 0.35, "conicity": 0.17}}
    cone = ModelParams.from_dict(base)
    tab = ModelParams.from_dict({**base, "wheelrail": {**base["wheelrail"], "creep": "polach"}})
    lin = [e for e in describe(cone).elements if isinstance(e, WheelsetContact)]
    pcs = [e for e in describe(tab).elements if isinstance(e, ProfileContact)]
    assert len(lin) == len(pcs) == 4
    v, wr, ct = tab.vehicle, tab.wheelrail, tab.contact
    ref = creep_coefficients(lin[0].load, v.wheel_radius, wr.rail_crown_radius, wr.E, wr.nu)
    for a, b in zip(lin, pcs):
        assert (b.name, b.wheelset, b.track, b.inputs, b.lateral) == \
            (a.name, a.wheelset, a.track, a.inputs, a.lateral)
        assert (b.r0, b.b0, b.k, b.c, b.load) == \
            (v.wheel_radius, v.contact_semi_width, ct.k_contact, 1.5e5, a.load)
        assert (b.mu, b.nu, b.creep, b.spin, b.lam_e) == (0.35, wr.nu, "polach", True, 0.17)
        assert_allclose(b.G, wr.E / (2 * (1 + wr.nu)), rtol=1e-15)
        assert_allclose([b.f11, b.f22, b.f23, b.f33], [ref.f11, ref.f22, ref.f23, ref.f33],
                        rtol=1e-9)
        assert b.tables is pcs[0].tables and b.tables.n > 100
    # the static wheel load: the car's weight over eight wheels (a symmetric car), 0.1 %
    assert_allclose(lin[0].load, v.total_mass * G_ACC / 8, rtol=1e-3)


def test_yaw_couplings_are_the_horizontal_springs_at_their_semi_widths():
    """With semi-widths other than the NGT car's 1 m (primary 0.9 m, secondary 1.1 m), the
    linear model's yaw coupling of a wheelset to its bogie is the primary longitudinal
    springs' -2 k_px b_p^2, and of a bogie to the car body the secondary's -2 k_sx b_s^2
    (the only elements that join those yaws: the lateral springs act at the bodies' own
    x), to round-off."""
    p = ModelParams.from_dict({"lateral": {"model": "3d"},
                               "vehicle": {"primary_semi_width": 0.9, "secondary_semi_width": 1.1}})
    s = L.assemble(describe(p), speed=50.0)
    n, lt = s.dof_names, p.lateral
    for w, b in (("ws1", "bogie1"), ("ws2", "bogie1"), ("ws3", "bogie2"), ("ws4", "bogie2")):
        assert_allclose(s.K[n.index(f"{w}_yaw"), n.index(f"{b}_yaw")], -2 * lt.k_px * 0.9 ** 2,
                        rtol=1e-12)
    for b in ("bogie1", "bogie2"):
        assert_allclose(s.K[n.index("carbody_yaw"), n.index(f"{b}_yaw")], -2 * lt.k_sx * 1.1 ** 2,
                        rtol=1e-12)


@pytest.mark.parametrize("model", ["vertical", "3d"])
def test_each_fda_is_named_after_the_corner_it_sits_at(model):
    """The four secondary FDAs of case 5: the tag of each (FL, FR, RL, RR) is the corner of
    its car-body point, front for x > 0 and left for y > 0 (the car's axes), and each
    corner has one FDA."""
    from ngt_fullcar.fda import preset
    p = ModelParams.from_dict({"lateral": {"model": model}}).replace(fda=preset("case5"))
    veh = describe(p)
    fdas = [e for e in veh.elements if isinstance(e, FdaElement)]
    seen = []
    for e in fdas:
        x, y, _ = veh.global_point(e.car)
        assert abs(x) > 5.0 and (model == "vertical" or abs(y) > 0.5), (e.name, x, y)
        corner = ("F" if x > 0 else "R") + ("L" if y > 0 else "R")
        if model == "vertical":      # the vertical car has its points on the centre line
            corner = corner[0]
        assert e.tag.startswith(corner), (e.name, e.tag, x, y)
        seen.append(e.tag)
    assert sorted(seen) == ["FL", "FR", "RL", "RR"]
