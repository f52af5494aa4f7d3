"""The FMU coupling: exact attachment-point kinematics and the quarter-car cross-check."""

import numpy as np
from numpy.testing import assert_allclose

from ngt_fullcar.model._exu import OVT
from ngt_fullcar.model.fda_fmu_coupling import AttachmentPoint, point_kinematics
from ngt_fullcar.model.fullcar import build_full_car
from ngt_fullcar.parameters import ModelParams
from ngt_fullcar.studies.fmu_vs_native import LIMITS, quarter_car_pairs


def test_point_kinematics_matches_exudyn_markers():
    """Pitched and rolled car body: our closed-form point motion equals Exudyn's markers."""
    p = ModelParams()
    m = build_full_car(p)
    mbs = m.mbs
    mbs.Assemble()
    n = m.nodes["carbody"]
    i = mbs.GetNodeODE2Index(n)
    q = np.zeros(mbs.systemData.ODE2Size())
    qd = np.zeros_like(q)
    q[i + 2:i + 5] = [0.03, 0.05, -0.04]        # bounce, roll, pitch: large, to test exactness
    qd[i + 2:i + 5] = [0.2, -0.3, 0.25]
    mbs.systemData.SetODE2Coordinates(q.tolist())
    mbs.systemData.SetODE2Coordinates_t(qd.tolist())
    assert len(m.secondary) == 4
    for pt in m.secondary:
        ap = AttachmentPoint(n, pt["car_local"][0], pt["car_local"][1])
        ap.index = i
        z, v, _ = ap.read(q, qd, np.zeros_like(q))
        pos = mbs.GetMarkerOutput(pt["car_marker"], OVT.Position)
        vel = mbs.GetMarkerOutput(pt["car_marker"], OVT.Velocity)
        # exact up to round-off (the reference height is added by Exudyn)
        assert_allclose(z, pos[2] - pt["car_global"][2], atol=1e-12, err_msg="position")
        assert_allclose(v, vel[2], atol=1e-12, err_msg="velocity")
        # the small-angle Jacobian would be off by O(angle^2 * arm): visible here
        small = q[i + 2] + pt["car_local"][1] * q[i + 3] - pt["car_local"][0] * q[i + 4]
        assert abs(small - z) > 1e-4


def test_point_acceleration_matches_finite_difference():
    """The acceleration term of point_kinematics against a central difference in time."""
    def state(t):
        q = np.array([0, 0, 0.01 * np.sin(3 * t), 0.04 * np.sin(2 * t + 1), 0.03 * np.cos(5 * t), 0])
        return q
    t, h = 0.7, 1e-5
    qd = (state(t + h) - state(t - h)) / (2 * h)
    qdd = (state(t + h) - 2 * state(t) + state(t - h)) / h ** 2
    z = lambda tt: point_kinematics(state(tt), qd, qdd, 9.5, 1.0)[0]  # noqa: E731
    _, v, a = point_kinematics(state(t), qd, qdd, 9.5, 1.0)
    # central differences: O(h^2) truncation, O(eps/h^2) round-off -> 1e-5 relative
    assert_allclose(v, (z(t + h) - z(t - h)) / (2 * h), rtol=1e-6, err_msg="velocity")
    assert_allclose(a, (z(t + h) - 2 * z(t) + z(t - h)) / h ** 2, rtol=1e-4, err_msg="acceleration")


def test_quarter_car_fmu_matches_native():
    """The short quarter-car cross-check of issue 5 (the full one: scenarios/fmu_vs_native.py)."""
    for r in quarter_car_pairs("ngt", ("case2", "case5"), duration=12.0):
        assert r["rms_rel_diff"] < LIMITS["rms_rel"], r
        assert r["reduction_diff_pp"] < LIMITS["reduction_pp"], r
        assert r["nrms_acc"] < LIMITS["nrms"], r


def test_compiled_bank_equals_the_python_loop(monkeypatch):
    """The C step of the coupling (model/fmu_bank.c) against its Python twin: bit for bit.

    Each run counts which step it took: until 2026-12-17 a run's pre-step function held
    the Python step from before the coupling chose the compiled one, so every run (and
    this test) used the Python loop while reporting ``compiled_bank``. Since 2026-12-17
    the compiled run steps through the function the coupling generates (bound getters
    and setters, unrolled), counted here; the general compiled step (``step_bound``) and
    the Python loop (``step_state``) must not be called by it.
    """
    import ngt_fullcar.model.fda_fmu_coupling as C
    from ngt_fullcar.model.fda_fmu import FDAFmuBank
    from helpers import run_case
    calls = {"step_state": 0, "step_bound": 0, "generated": 0}
    for name in ("step_state", "step_bound"):
        orig_step = getattr(FDAFmuBank, name)

        def counted(self, *a, _f=orig_step, _n=name, **k):
            calls[_n] += 1
            return _f(self, *a, **k)
        monkeypatch.setattr(FDAFmuBank, name, counted)
    orig_gen = C.FmuCoupling._generate_step

    def counting_generator(self):
        f = orig_gen(self)

        def step(t_next):
            calls["generated"] += 1
            f(t_next)
        return step
    monkeypatch.setattr(C.FmuCoupling, "_generate_step", counting_generator)
    p = ModelParams.from_dict({"run": {"duration": 6.0}})
    c = run_case("case4", "fmu", p)
    n_steps = round(6.0 / p.solver.step)
    assert calls == {"step_state": 0, "step_bound": 0, "generated": n_steps}, calls
    orig = C.FmuCoupling.__init__

    def python_only(self, *a, **k):
        k["use_c"] = False
        orig(self, *a, **k)
    monkeypatch.setattr(C.FmuCoupling, "__init__", python_only)
    py = run_case("case4", "fmu", p)
    assert calls == {"step_state": n_steps, "step_bound": 0, "generated": n_steps}, calls
    assert c.summary["fmu"]["compiled_bank"] is True and py.summary["fmu"]["compiled_bank"] is False
    for k in ("acc_z_centre", "fda_s_rel", "fda_plunger_force", "wheel_force"):
        assert np.array_equal(c.series[k], py.series[k]), k


def test_generated_step_equals_the_general_compiled_step(monkeypatch):
    """The generated step against the general compiled one (``_pre_step_c``): bit for bit.

    Also when the record is full (a coupling built without ``n_steps``): the generated
    step then hands over to the general one, which grows the record.
    """
    import ngt_fullcar.model.fda_fmu_coupling as C
    from helpers import run_case
    p = ModelParams.from_dict({"run": {"duration": 6.0}})
    fast = run_case("case2", "fmu", p)
    monkeypatch.setattr(C.FmuCoupling, "_generate_step", lambda self: self._pre_step_c)
    general = run_case("case2", "fmu", p)
    orig = C.FmuCoupling.__init__

    def unannounced(self, *a, **k):
        k.pop("n_steps", None)
        orig(self, *a[:6], n_steps=None, **k)
    monkeypatch.undo()
    monkeypatch.setattr(C.FmuCoupling, "__init__", unannounced)
    grown = run_case("case2", "fmu", p)
    for k in ("acc_z_centre", "fda_s_rel", "fda_plunger_force", "fda_car_force", "wheel_force"):
        assert np.array_equal(fast.series[k], general.series[k]), k
        assert np.array_equal(fast.series[k], grown.series[k]), k


def test_input_feeder_set_hook_replaces_the_hook():
    """The pre-step calls the hook given later with the step's end time; without a hook at
    construction there is no call to replace (the generated function has none)."""
    import pytest
    from ngt_fullcar.model._exu import ESYM, InputFeeder, unique_prefix
    name = unique_prefix("feedtest") + "x"
    ESYM.variables.Add(name, 0.0)
    seen = []
    f = InputFeeder([name], np.array([[0.0], [1.5], [2.5]]), 2, 0.5, hook=lambda t: seen.append(("old", t)))
    f.set_hook(lambda t: seen.append(("new", t)))
    f.function(None, 0.5)
    assert seen == [("new", 0.5)]
    assert ESYM.variables.Get(name).Evaluate() == 1.5     # the row of t = 0.5 = step 1
    with pytest.raises(ValueError, match="hook"):
        InputFeeder([name], np.zeros((3, 1)), 2, 0.5).set_hook(print)


# --------------------------------------------------------------------------
# AttachmentPoint.read against the rotation matrix (scipy) and finite differences
# --------------------------------------------------------------------------

def _motion(t):
    """A smooth state of 9 ODE2 coordinates and its exact rates: a 1-D node (0), a
    Tait-Bryan body (1..6: x, y, z, roll, pitch, yaw) and two modal coordinates (7, 8)."""
    # large angles (0.3-0.5 rad), so that every term of the exact kinematics shows
    a = np.array([0.02, 0.01, -0.015, 0.03, 0.4, -0.5, 0.3, 0.002, -0.003])
    w = np.array([3.0, 2.0, 5.0, 4.0, 2.5, 3.5, 1.5, 7.0, 11.0])
    p = np.linspace(0.1, 1.7, 9)
    s, c = np.sin(w * t + p), np.cos(w * t + p)
    return a * s, a * w * c, -a * w ** 2 * s


def _ref_height(t, px, py, pz=0.0, row=None, axis=2, yaw=False):
    """The point's global coordinate ``axis`` minus its local one: body offset + R p - p,
    with R the Tait-Bryan xyz rotation (scipy's intrinsic 'XYZ') and the elastic
    deflection row . eta along the body's local z."""
    from scipy.spatial.transform import Rotation
    q, _, _ = _motion(t)
    u = 0.0 if row is None else float(np.dot(row, q[7:9]))
    R = Rotation.from_euler("XYZ", [q[4], q[5], q[6] if yaw else 0.0]).as_matrix()
    local = np.array([px, py, pz + u])
    return q[1 + axis] + (R @ local)[axis] - (pz if axis == 2 else local[axis])


def _rates_by_difference(f, t, h=1e-4):
    # central differences: O(h^2) = 1e-8 relative truncation, round-off 1e-16 / h^2 = 1e-8
    return (f(t + h) - f(t - h)) / (2 * h), (f(t + h) - 2 * f(t) + f(t - h)) / h ** 2


def test_attachment_point_defaults_and_refusals():
    import pytest
    ap = AttachmentPoint(3, 1.5, -0.5)
    assert (ap.node, ap.px, ap.py, ap.rigid, ap.index, ap.modal, ap.row, ap.modal_index) == \
        (3, 1.5, -0.5, True, -1, None, None, -1)
    assert (ap.z0, ap.pz, ap.axis, ap.full) == (0.0, 0.0, 2, False)
    one = AttachmentPoint(4)
    assert one.rigid is False and one.px is None
    el = AttachmentPoint(3, 1.0, 0.0, modal=5, row=(1, 2), z0=0.25, pz=0.5, axis=1)
    assert el.row == [1.0, 2.0] and isinstance(el.row[0], float)
    assert (el.modal, el.z0, el.pz, el.axis) == (5, 0.25, 0.5, 1)
    assert AttachmentPoint(3, 1.0, 0.0, full=True).full is True
    msg = r"^an elastic attachment point needs a rigid node, \(px, py\) and a row$"
    with pytest.raises(ValueError, match=msg):
        AttachmentPoint(3, modal=5, row=[1.0])
    with pytest.raises(ValueError, match=msg):
        AttachmentPoint(3, 1.0, 0.0, modal=5)
    with pytest.raises(ValueError, match=r"^a point of the car in 3-D has no elastic deflection$"):
        AttachmentPoint(3, 1.0, 0.0, modal=5, row=[1.0], full=True)


def test_attachment_point_read_equals_the_rotated_point_and_its_rates():
    t = 0.37
    q, qd, qdd = _motion(t)
    # a 1-D node: its own coordinate
    one = AttachmentPoint(0)
    one.index = 0
    assert one.read(q, qd, qdd) == (q[0], qd[0], qdd[0])
    cases = {
        "rigid": (AttachmentPoint(1, 9.5, 1.1), dict(px=9.5, py=1.1)),
        "elastic": (AttachmentPoint(1, -4.0, 0.8, modal=7, row=[0.7, -0.4], z0=0.003),
                    dict(px=-4.0, py=0.8, row=[0.7, -0.4])),
        "3-D, vertical": (AttachmentPoint(1, 2.0, -1.2, pz=0.6, full=True),
                          dict(px=2.0, py=-1.2, pz=0.6, yaw=True)),
        "3-D, lateral": (AttachmentPoint(1, 2.0, -1.2, pz=0.6, axis=1, full=True),
                         dict(px=2.0, py=-1.2, pz=0.6, axis=1, yaw=True)),
    }
    for name, (ap, ref) in cases.items():
        ap.index, ap.modal_index = 1, 7
        z0 = ap.z0
        f = lambda tt: _ref_height(tt, **ref) - z0  # noqa: E731
        v_ref, a_ref = _rates_by_difference(f, t)
        z, v, a = ap.read(q, qd, qdd)
        # the position to round-off; the rates to the differences' 1e-7
        assert_allclose(z, f(t), rtol=1e-12, atol=1e-15, err_msg=f"{name}: position")
        assert_allclose(v, v_ref, rtol=1e-6, err_msg=f"{name}: velocity")
        assert_allclose(a, a_ref, rtol=1e-5, err_msg=f"{name}: acceleration")


def test_attachment_point_cache_holds_the_body_terms():
    from ngt_fullcar.model.fda_fmu_coupling import body_kinematics
    q, qd, qdd = _motion(0.9)
    a, b = AttachmentPoint(1, 9.5, 1.1), AttachmentPoint(1, -9.5, -1.1)
    a.index = b.index = 1
    cache = {}
    ra = a.read(q, qd, qdd, cache)
    assert list(cache) == [1]
    assert_allclose(cache[1], body_kinematics(q[1:7], qd[1:7], qdd[1:7]), rtol=0, atol=0,
                    err_msg="the cached body terms")
    assert b.read(q, qd, qdd, cache) == b.read(q, qd, qdd)
    assert ra == a.read(q, qd, qdd)
    # a cached entry is used as it is: the terms of another state give that state's point
    q2, qd2, qdd2 = _motion(0.1)
    other = {1: body_kinematics(q2[1:7], qd2[1:7], qdd2[1:7])}
    assert a.read(q, qd, qdd, other) == a.read(q2, qd2, qdd2)


def test_elastic_kinematics_is_the_rotated_deflection():
    from ngt_fullcar.model.fda_fmu_coupling import elastic_kinematics
    t = 1.3
    q, qd, qdd = _motion(t)
    row = [0.7, -0.4]
    body = ((q[4], q[5]), (qd[4], qd[5]), (qdd[4], qdd[5]))
    got = elastic_kinematics(q, qd, qdd, 7, 2, row, body)

    def f(tt):     # u cos(phi) cos(theta): the local-z deflection's global vertical part
        qq = _motion(tt)[0]
        return np.dot(row, qq[7:9]) * np.cos(qq[4]) * np.cos(qq[5])
    v_ref, a_ref = _rates_by_difference(f, t)
    for k, (g, want, tol) in enumerate(zip(got, (f(t), v_ref, a_ref), (1e-12, 1e-6, 1e-5))):
        assert_allclose(g, want, rtol=tol, err_msg=f"derivative {k} of u h")
    # one modal coordinate of two: only the first term
    one = elastic_kinematics(q, qd, qdd, 7, 1, row, body)[0]
    assert_allclose(one, 0.7 * q[7] * np.cos(q[4]) * np.cos(q[5]), rtol=1e-13, err_msg="m = 1")


def test_fmu_point_loads_are_vertical_and_read_their_variables():
    # add_fmu_loads: per FDA two vertical point loads (car, bogie) whose value is the
    # symbolic variable it returns; Exudyn evaluates the load [0, 0, value]
    from types import SimpleNamespace

    import exudyn as exu
    from exudyn.itemInterface import MarkerNodePosition, NodePoint

    from ngt_fullcar.model._exu import ESYM
    from ngt_fullcar.model.fda_fmu_coupling import add_fmu_loads
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    nodes = [mbs.AddNode(NodePoint(referenceCoordinates=[0, 0, z])) for z in (0.0, 1.0)]
    markers = [mbs.AddMarker(MarkerNodePosition(nodeNumber=n)) for n in nodes]
    b = SimpleNamespace(mbs=mbs, keep_alive=[])
    names = add_fmu_loads(b, [(markers[0], markers[1])])
    assert len(names) == 1 and len(set(names[0])) == 2
    # the symbolic functions are kept with the builder for the run (the loads call them)
    assert len(b.keep_alive) == 2 and all(f is not None for f in b.keep_alive)
    for k, var in enumerate(names[0]):
        ESYM.variables.Get(var).SetValue(1234.5 + k)
    mbs.Assemble()
    for k in range(2):
        assert_allclose(mbs.GetLoadValues(k), [0.0, 0.0, 1234.5 + k], rtol=0, atol=0,
                        err_msg=f"load {k}")
    sc.Reset()


def test_full_car_coupling_points_follow_exudyns_markers_and_its_fmu(tmp_path):
    """``FmuCoupling.for_full_car`` on the car in 3-D with yaw FDAs (longitudinal, on the
    bogie side at a height): each car and bogie point it builds moves as Exudyn's marker
    of that point along the element's axis (large roll, pitch and yaw of every body:
    position and velocity to round-off), and it loads the FMU file it is given."""
    import shutil

    from ngt_fullcar import fmu_build
    from ngt_fullcar.fda import PRESETS
    from ngt_fullcar.model.fda_fmu_coupling import FmuCoupling
    mine = tmp_path / "users" / "FDA.fmu"
    mine.parent.mkdir()
    shutil.copy(fmu_build.fmu_path(), mine)
    p = ModelParams.from_dict({"lateral": {"model": "3d", "yaw_damper": "fda"}}).replace(
        fda=PRESETS["case5"])
    m = build_full_car(p, "fmu")
    c = None
    try:
        mbs = m.mbs
        mbs.Assemble()
        c = FmuCoupling.for_full_car(m, p.fda, mine, 1e-3, 10)
        d = c.describe()
        assert d["path"] == str(mine) and d["instances"] == 8 == len(m.fda_points)
        assert d["communication_step_s"] == 1e-3 and d["compiled_bank"] is False
        assert d["scheme"] == "explicit, one doStep per Exudyn step, linear input extrapolation"
        # each point's FDA: the yaw FDAs carry their own (the secondary ones case 5's)
        assert [f.alpha for f in c.bank.fdas] == [pt["fda"].alpha for pt in m.fda_points]
        q = np.zeros(mbs.systemData.ODE2Size())
        qd = np.zeros_like(q)
        rng = np.random.default_rng(11)
        for body in {pt["bogie_body"] for pt in m.fda_points} | {"carbody"}:
            i = mbs.GetNodeODE2Index(m.nodes[body])
            q[i:i + 6] = rng.uniform(-0.05, 0.05, 6)
            qd[i:i + 6] = rng.uniform(-0.3, 0.3, 6)
        mbs.systemData.SetODE2Coordinates(q.tolist())
        mbs.systemData.SetODE2Coordinates_t(qd.tolist())
        axes = set()
        for (car, bogie), pt in zip(c.points, m.fda_points):
            ax = pt["axis"]
            axes.add(ax)
            for ap, marker, glob in ((car, pt["car_marker"], pt["car_global"]),
                                     (bogie, pt["bogie_marker"], pt["bogie_global"])):
                ap.index = mbs.GetNodeODE2Index(ap.node)
                z, v, _ = ap.read(q, qd, np.zeros_like(q))
                pos = mbs.GetMarkerOutput(marker, OVT.Position)
                vel = mbs.GetMarkerOutput(marker, OVT.Velocity)
                assert_allclose(z, pos[ax] - glob[ax], atol=1e-12, err_msg=f"{pt['name']} position")
                assert_allclose(v, vel[ax], atol=1e-12, err_msg=f"{pt['name']} velocity")
        assert axes == {0, 2}       # the yaw FDAs along x, the secondary ones along z
        # the initial outputs are recorded at t = 0, each step's at its end, in order
        c.initialize()
        assert c._k == 1 and c._rec_t[0] == 0.0
        step = c.step_function()
        step(1e-3)
        step(2e-3)
        assert c._k == 3
        assert_allclose(c._rec_t[:3], [0.0, 1e-3, 2e-3], rtol=0, atol=0, err_msg="record times")
        got = c.series(np.array([0.0, 1e-3, 2e-3]))["fda_s_rel"]
        assert_allclose(got, c._rec[:3, :, 3], rtol=0, atol=0, err_msg="series at the steps")
    finally:
        if c is not None:
            c.close()
        m.release()


def test_fmu_coordinate_loads_sum_coefficient_times_force():
    # add_fmu_coordinate_loads: one generalized load per coordinate reached, the sum over
    # the FDAs of (row coefficient) x (that FDA end's force variable); by hand below
    from types import SimpleNamespace

    import exudyn as exu
    from exudyn.itemInterface import NodePoint

    from ngt_fullcar.model._exu import ESYM
    from ngt_fullcar.model.fda_fmu_coupling import add_fmu_coordinate_loads
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    n0, n1 = (mbs.AddNode(NodePoint(referenceCoordinates=[0, 0, z])) for z in (0.0, 1.0))
    rows = [([(n0, 2, 1.0), (n0, 1, 0.5)], [(n1, 2, -1.0)]),
            ([(n0, 2, 2.0)], [(n1, 2, 3.0), (n1, 0, 1.5)])]
    b = SimpleNamespace(mbs=mbs, keep_alive=[])
    names = add_fmu_coordinate_loads(b, rows)
    assert len(names) == 2 and len({v for pair in names for v in pair}) == 4
    assert len(b.keep_alive) == 4 and all(f is not None for f in b.keep_alive)
    f = {names[0][0]: 10.0, names[0][1]: 20.0, names[1][0]: 30.0, names[1][1]: 40.0}
    for var, val in f.items():
        ESYM.variables.Get(var).SetValue(val)
    mbs.Assemble()
    # loads in the order the coordinates are first reached: (n0, z), (n0, y), (n1, z), (n1, x)
    want = [1.0 * 10 + 2.0 * 30, 0.5 * 10, -1.0 * 20 + 3.0 * 40, 1.5 * 40]
    got = [float(np.ravel(mbs.GetLoadValues(k))[0]) for k in range(4)]
    assert_allclose(got, want, rtol=1e-15, err_msg="generalized loads")
    sc.Reset()


def _bare_coupling(n, k, active=False):
    """An FmuCoupling without an FMU: k recorded steps of n FDAs, the output j of FDA i at
    step s holding 100 s + 10 j + i (the outputs in the FMU's order, fda_fmu.OUTPUT_NAMES:
    car force, frame force, plunger position, s_rel, dp)."""
    from ngt_fullcar.model.fda_fmu_coupling import FmuCoupling
    c = FmuCoupling.__new__(FmuCoupling)
    c.n, c.active, c._k = n, active, k
    s, j, i = np.meshgrid(np.arange(k), np.arange(5), np.arange(n), indexing="ij")
    c._rec = np.transpose(100.0 * s + 10.0 * j + i, (0, 2, 1)).copy()      # (k, n, 5)
    c._rec_t = 1e-3 * np.arange(k)
    if active:
        c._rec_v = np.stack([1.0 + c._rec[:, :, 0], -c._rec[:, :, 1]], axis=2)
    return c


def test_series_takes_each_output_at_the_step_that_ends_at_or_after_the_time():
    from ngt_fullcar.model.fda_fmu import OUTPUT_NAMES
    assert OUTPUT_NAMES == ("carforce_out", "frameforce_out", "plunger_pos_out", "s_rel_out",
                            "dp_out")
    c = _bare_coupling(2, 3)
    # records at 0, 1, 2 ms; times between them take the next record; beyond the last, it
    t_out = np.array([0.0, 0.4e-3, 1e-3, 1.5e-3, 5e-3])
    step = np.array([0, 1, 1, 2, 2])
    out = c.series(t_out)
    assert sorted(out) == ["fda_car_force", "fda_dp", "fda_plunger_force", "fda_s_rel"]
    for key, j in (("fda_car_force", 0), ("fda_plunger_force", 1), ("fda_s_rel", 3), ("fda_dp", 4)):
        want = 100.0 * step[:, None] + 10.0 * j + np.arange(2)[None]
        assert_allclose(out[key], want, rtol=0, atol=0, err_msg=key)
    a = _bare_coupling(2, 3, active=True).series(t_out)
    assert_allclose(a["fda_alpha"], 1.0 + 100.0 * step[:, None] + np.arange(2), rtol=0, atol=0,
                    err_msg="alpha")
    assert_allclose(a["fda_actuator_power"], -(100.0 * step[:, None] + 10.0 + np.arange(2)),
                    rtol=0, atol=0, err_msg="actuator power")
    # only the steps taken count: a record longer than the run is cut at _k
    c2 = _bare_coupling(2, 3)
    c2._k = 2
    assert_allclose(c2.series(np.array([5e-3]))["fda_s_rel"], [[130.0, 131.0]], rtol=0, atol=0,
                    err_msg="the last step taken")


def test_apply_writes_each_fdas_two_forces_and_grows_its_record():
    c = _bare_coupling(2, 1)
    written = []
    c._setters = [lambda v, i=i: written.append((i, v)) for i in range(4)]
    y = np.arange(10.0).reshape(2, 5)        # FDA 0: 0..4, FDA 1: 5..9
    c._apply(0.5, y)                         # the record (1 step) is full: it doubles
    # the load variables in the order of var_names: (car, bogie) of FDA 0, then of FDA 1
    assert written == [(0, 0.0), (1, 1.0), (2, 5.0), (3, 6.0)]
    assert c._k == 2 and len(c._rec_t) == 2 and c._rec.shape == (2, 2, 5)
    assert_allclose(c._rec[1], y, rtol=0, atol=0, err_msg="recorded outputs")
    assert c._rec_t[1] == 0.5


def test_apply_records_alpha_and_power_of_a_controlled_fda():
    # the controlled cross-section: each step also records the bank's (alpha, power) per
    # FDA, and that record grows with the others
    from types import SimpleNamespace
    c = _bare_coupling(2, 1, active=True)
    c._setters = [lambda v: None] * 4
    v = np.array([[12.5, 0.25], [13.5, -0.5]])
    c.bank = SimpleNamespace(get_variant_outputs=lambda: v)
    c._apply(0.5, np.zeros((2, 5)))
    assert c._rec_v.shape == (2, 2, 2)
    assert_allclose(c._rec_v[1], v, rtol=0, atol=0, err_msg="alpha and power recorded")


def test_controlled_fda_through_the_coupling_matches_the_native_element():
    """A skyhook FDA (case 5, 6 s) through the FMU coupling against the native element
    and its Python controller: the cross-section alpha and the actuator power the
    coupling records per step, and the stroke. Measured (6 s): mean alpha 0.12 % apart,
    its minimum (one sample's extreme) 6 %, the maximum at the 200 limit in both, the
    mean actuator power 5 %, the stroke rms 0.24 %; the bounds: 1 %, 15 %, 10 % and
    1.5 % (3 x the 0.5 % of test_fda_variants.py's 20 s comparison)."""
    from ngt_fullcar.fda import preset
    from ngt_fullcar.simulate import run
    from ngt_fullcar.spec import RunSpec
    f = preset("case5").replace(variant="active", controller="skyhook")
    p = ModelParams.from_dict({"run": {"duration": 6.0}}).replace(fda=f)
    res = {m: run(RunSpec(p, "case5", m, None), keep_series=True) for m in ("native", "fmu")}
    a, b = res["native"].summary, res["fmu"].summary
    assert b["fmu"]["instances"] == 4 and b["fmu"]["compiled_bank"] is True
    for k, tol in (("mean", 0.01), ("min", 0.15), ("max", 1e-12)):
        assert_allclose(b["fda_alpha"][k], a["fda_alpha"][k], rtol=tol, err_msg=f"alpha {k}")
    assert f.alpha_min <= b["fda_alpha"]["min"] < b["fda_alpha"]["max"] <= f.alpha_max
    assert_allclose(b["fda_actuator_power_W"]["mean_abs_per_fda"],
                    a["fda_actuator_power_W"]["mean_abs_per_fda"], rtol=0.10, err_msg="power")
    assert_allclose(b["fda_rms_s_rel_m"], a["fda_rms_s_rel_m"], rtol=0.015, err_msg="stroke")
    sa, sb = (res[m].series["fda_alpha"] for m in ("native", "fmu"))
    assert sb.shape == sa.shape and sb.shape[1] == 4
