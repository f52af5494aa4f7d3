"""Tests of the FDA FMU (fda_fmu/), its build (ngt_fullcar.fmu_build), the FMU bank
(ngt_fullcar.model.fda_fmu) and the ``ngt-fullcar fmu`` command.

Relative errors of time histories are measured against the peak of the reference
signal, max |FMU - ref| / max |ref|, because pointwise relative errors are
meaningless where a signal crosses zero.
"""

from __future__ import annotations

import math
import multiprocessing
import re
import shutil
import subprocess
import sys
import zipfile
from ctypes import c_double, c_uint
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

import fmpy
import fmpy.validation
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Model, FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
from fmpy import fmi2 as fmpy_fmi2

from ngt_fullcar import fmu_build
from ngt_fullcar.fda import PRESETS, outputs, reference_response
from ngt_fullcar.model.fda_fmu import (INPUT_NAMES, OUTPUT_NAMES, FDAFmuBank, FMUError,
                                       harmonic_with_rates)

REPO = Path(__file__).resolve().parents[1]
CASES = [f"case{i}" for i in range(1, 6)]
MODES = ("exact", "atan")
CONFIGS = [(c, m) for m in MODES for c in CASES]
REF_KEYS = ("force_car", "force_bogie", "z_pi", "s_rel", "dp")


@pytest.fixture(scope="session")
def fmu() -> Path:
    return fmu_build.fmu_path()


@pytest.fixture(scope="session")
def md(fmu):
    return fmpy.read_model_description(str(fmu))


@pytest.fixture(scope="session")
def unzipdir(fmu, tmp_path_factory):
    return fmpy.extract(str(fmu), unzipdir=tmp_path_factory.mktemp("fda_unzip"))


def _vr(md, names):
    by_name = {v.name: v.valueReference for v in md.modelVariables}
    return [by_name[n] for n in names]


class _Log:
    """fmi2 callbacks that collect (status, message)."""

    def __init__(self):
        self.messages: list[tuple[int, str]] = []
        self._cb = fmi2CallbackLoggerTYPE(self._log)
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = self._cb
        self.callbacks.allocateMemory = fmpy_fmi2.defaultCallbacks.allocateMemory
        self.callbacks.freeMemory = fmpy_fmi2.defaultCallbacks.freeMemory

    def _log(self, env, inst, status, cat, msg):
        self.messages.append((status, msg.decode()))

    def errors(self):
        return [m for s, m in self.messages if s >= 3]


def _slave(md, unzipdir, log=None, name="t", fda=None):
    s = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    s.instantiate(callbacks=log.callbacks if log is not None else None)
    s._keep_log = log  # the callbacks must outlive the instance
    if fda is not None:
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        _set_params(s, md, fda)
    return s


def _set_params(s, md, fda):
    names = ["alpha", "R", "stroke", "beta", "rho", "m_pi", "k_pi", "atf"]
    s.setReal(_vr(md, names), [float(getattr(fda, n)) for n in names])
    s.setInteger(_vr(md, ["sign_mode"]), [0 if fda.sign_mode == "exact" else 1])


def _sum_of_sines(seed=7, n=4):
    """A smooth 'random' motion of both points with its rates (da_c/dt, dv_b/dt)."""
    rng = np.random.default_rng(seed)
    terms = [(2 * math.pi * f, a_c, a_b, p_c, p_b) for f, a_c, a_b, p_c, p_b in zip(
        rng.uniform(0.5, 6.0, n), rng.uniform(0.5e-3, 3e-3, n), rng.uniform(1e-3, 6e-3, n),
        rng.uniform(0, 2 * np.pi, n), rng.uniform(0, 2 * np.pi, n))]

    def full(t):  # plain math: the reference integrator calls this ~1e5 times
        zc = vc = ac = zb = vb = jc = abb = 0.0
        for w, a_c, a_b, p_c, p_b in terms:
            sc, cc = math.sin(w * t + p_c), math.cos(w * t + p_c)
            sb, cb = math.sin(w * t + p_b), math.cos(w * t + p_b)
            zc += a_c * sc
            vc += a_c * w * cc
            ac -= a_c * w * w * sc
            jc -= a_c * w ** 3 * cc
            zb += a_b * sb
            vb += a_b * w * cb
            abb -= a_b * w * w * sb
        return zc, vc, ac, zb, vb, jc, abb
    return full


MOTIONS = {
    "harmonic": harmonic_with_rates(0.005, 0.010, 2.0, 0.5),
    "sum-of-sines": _sum_of_sines(),
}


# --------------------------------------------------------------------------
# model description and binary
# --------------------------------------------------------------------------

def test_fmpy_validation_reports_no_problems(fmu):
    problems = fmpy.validation.validate_fmu(str(fmu))
    assert len(problems) == 0, problems


def test_value_references_match_config_h(md):
    text = (REPO / "fda_fmu/FDA/config.h").read_text()
    enum = {m.group(1): int(m.group(2)) for m in re.finditer(r"\bvr_(\w+)\s*=\s*(\d+)", text)}
    xml = {v.name.replace("der(", "der_").rstrip(")"): v.valueReference for v in md.modelVariables}
    assert xml == enum
    guid = re.search(r'#define\s+MODEL_GUID\s+"([^"]+)"', text).group(1)
    assert guid == md.guid


def test_every_real_variable_has_a_defined_unit(md):
    units = {u.name for u in md.unitDefinitions}
    reals = [v for v in md.modelVariables if v.type == "Real"]
    assert len(reals) == 46  # all but the Integers sign_mode and controller (no units in FMI 2)
    assert [v.name for v in reals if v.unit not in units] == []
    assert all(u.baseUnit is not None for u in md.unitDefinitions)


def test_binary_needs_old_glibc_and_exports_only_fmi2(fmu, tmp_path):
    objdump = shutil.which("objdump")
    if not objdump:
        pytest.skip("objdump not installed (binutils)")
    with zipfile.ZipFile(fmu) as zf:
        lib = tmp_path / "FDA.so"
        lib.write_bytes(zf.read("binaries/linux64/FDA.so"))
    out = subprocess.run([objdump, "-T", str(lib)], capture_output=True, text=True,
                         check=True).stdout
    versions = {tuple(int(x) for x in v.split(".")) for v in re.findall(r"GLIBC_([\d.]+)", out)}
    # glibc 2.17 is the manylinux2014 / CentOS 7 baseline; we need far less
    assert max(versions) <= (2, 17), versions
    exported = [ln.split()[-1] for ln in out.splitlines()
                if re.search(r"\bg\s+DF\s+\.text", ln)]
    assert len(exported) == 44 and all(n.startswith("fmi2") for n in exported), exported


# --------------------------------------------------------------------------
# FMU against the numpy reference
# --------------------------------------------------------------------------

@pytest.mark.parametrize("motion_name", list(MOTIONS))
def test_cosimulation_matches_reference(fmu, motion_name):
    full = MOTIONS[motion_name]
    dt, duration = 5e-5, 1.0
    t = np.arange(int(round(duration / dt)) + 1) * dt
    m = np.array([full(tk) for tk in t])
    fdas = [PRESETS[c].replace(sign_mode=mode) for c, mode in CONFIGS]
    n = len(fdas)
    y = np.empty((len(t), n, 5))
    with FDAFmuBank(fmu, fdas, internal_step=5e-5) as bank:
        y[0] = bank.initialize(0.0, np.tile(m[0, :5], (n, 1)))
        for k in range(len(t) - 1):
            y[k + 1] = bank.step(t[k], dt, np.tile(m[k, :5], (n, 1)), np.tile(m[k, 5:], (n, 1)))
    motion = lambda tt: full(tt)[:5]  # noqa: E731
    for i, (case, mode) in enumerate(CONFIGS):
        ref = reference_response(fdas[i], motion, t, z_pi0=m[0, 3], v_pi0=m[0, 4])
        for j, key in enumerate(REF_KEYS):
            peak = np.max(np.abs(ref[key]))
            # 1e-6 of the peak: the accuracy target; the error left is the
            # O(dt^2) input extrapolation within a step (~3e-7 at dt = 5e-5 s)
            assert_allclose(y[:, i, j], ref[key], rtol=0, atol=1e-6 * peak,
                            err_msg=f"{motion_name} {case} {mode} {OUTPUT_NAMES[j]}")


@pytest.mark.parametrize("motion_name", list(MOTIONS))
def test_model_exchange_matches_reference(md, unzipdir, motion_name):
    from scipy.integrate import solve_ivp
    full = MOTIONS[motion_name]
    t_eval = np.linspace(0.0, 1.0, 201)
    vr_in = (c_uint * 5)(*_vr(md, INPUT_NAMES))
    vr_out = (c_uint * 5)(*_vr(md, OUTPUT_NAMES))
    u, x, dx, y = (c_double * 5)(), (c_double * 2)(), (c_double * 2)(), (c_double * 5)()
    for case, mode in CONFIGS:
        fda = PRESETS[case].replace(sign_mode=mode)
        me = FMU2Model(guid=md.guid, unzipDirectory=unzipdir,
                       modelIdentifier=md.modelExchange.modelIdentifier, instanceName="me")
        me.instantiate()
        me.setupExperiment(startTime=0.0)
        me.enterInitializationMode()
        _set_params(me, md, fda)
        me.exitInitializationMode()
        me.newDiscreteStates()
        me.enterContinuousTimeMode()
        f = me._functions
        set_time, set_real, set_x, get_dx, get_real = (
            f["fmi2SetTime"], f["fmi2SetReal"], f["fmi2SetContinuousStates"],
            f["fmi2GetDerivatives"], f["fmi2GetReal"])
        c = me.component

        def load(t, state):
            u[:] = full(t)[:5]
            x[0], x[1] = state[0], state[1]
            assert set_time(c, t) == 0 and set_real(c, vr_in, 5, u) == 0
            assert set_x(c, x, 2) == 0

        def rhs(t, state):
            load(t, state)
            assert get_dx(c, dx, 2) == 0
            return [dx[0], dx[1]]

        m0 = full(0.0)
        sol = solve_ivp(rhs, (0.0, 1.0), [m0[3], m0[4]], method="DOP853", t_eval=t_eval,
                        rtol=1e-11, atol=1e-14)
        assert sol.success, sol.message
        ys = np.empty((len(t_eval), 5))
        for k, tk in enumerate(t_eval):
            load(tk, sol.y[:, k])
            assert get_real(c, vr_out, 5, y) == 0
            ys[k] = y[:]
        me.terminate()
        me.freeInstance()
        ref = reference_response(fda, lambda tt: full(tt)[:5], t_eval, z_pi0=m0[3], v_pi0=m0[4])
        for j, key in enumerate(REF_KEYS):
            # 1e-6 of the peak (issue target). Measured: 0, the C code repeats fda.py's
            # operations in the same order and DOP853 is deterministic; a 1e-6 change of
            # k_pi already gives 2e-6, so the test is sharp
            assert_allclose(ys[:, j], ref[key], rtol=0, atol=1e-6 * np.max(np.abs(ref[key])),
                            err_msg=f"ME {motion_name} {case} {mode} {OUTPUT_NAMES[j]}")


def test_polynomial_inputs_are_reproduced_over_long_steps(fmu):
    """The documented input model: car acceleration linear in a step (rate given),
    bogie velocity linear, positions their integrals. For inputs that really are such
    polynomials a 10 ms communication step loses nothing but RK4 error."""
    jc, ab = 3.0, 0.4  # car jerk [m/s^3], bogie acceleration [m/s^2]

    def full(t):
        return (jc * t ** 3 / 6, jc * t ** 2 / 2, jc * t, ab * t ** 2 / 2, ab * t, jc, ab)
    dt = 1e-2
    t = np.arange(51) * dt
    fda = PRESETS["case2"]
    with FDAFmuBank(fmu, [fda]) as bank:
        ys = [bank.initialize(0.0, np.array([full(0)[:5]]))[0]]
        for k in range(50):
            ys.append(bank.step(t[k], dt, np.array([full(t[k])[:5]]),
                                np.array([full(t[k])[5:]]))[0])
    ys = np.array(ys)
    ref = reference_response(fda, lambda tt: full(tt)[:5], t)
    for j, key in enumerate(REF_KEYS):
        # RK4 with 1e-4 s substeps on a smooth solution: ~1e-9 of the peak
        assert_allclose(ys[:, j], ref[key], rtol=0, atol=1e-7 * np.max(np.abs(ref[key])),
                        err_msg=OUTPUT_NAMES[j])


def test_outputs_at_a_point_match_fda_outputs(md, unzipdir):
    """Direct feed-through evaluation of the output equations (no integration)."""
    fda = PRESETS["case4"].replace(sign_mode="atan", atf=300.0)
    s = _slave(md, unzipdir, fda=fda)
    z_c, v_c, a_c, z_b, v_b, z_pi, v_pi = 0.003, -0.02, 0.7, 0.011, 0.05, 0.009, 0.04
    s.setReal(_vr(md, INPUT_NAMES + ("z_pi", "v_pi")), [z_c, v_c, a_c, z_b, v_b, z_pi, v_pi])
    s.exitInitializationMode()
    got = s.getReal(_vr(md, OUTPUT_NAMES + ("der(v_pi)", "m_F", "C_q", "m_eff")))
    ref = outputs(fda, z_pi, v_pi, z_c, v_c, a_c, z_b)
    want = [ref[k] for k in REF_KEYS] + [ref["a_pi"], fda.m_F, fda.C_q, fda.plunger_effective_mass]
    s.terminate()
    s.freeInstance()
    # same equations, same operation order: equal to rounding (a few ulp)
    assert_allclose(got, want, rtol=1e-12, err_msg="FMU vs fda.outputs")


# --------------------------------------------------------------------------
# robustness
# --------------------------------------------------------------------------

def _run(s, md, t0, n, dt=1e-3, seed=0):
    rng = np.random.default_rng(seed)
    vr_in, vr_out = _vr(md, INPUT_NAMES), _vr(md, OUTPUT_NAMES)
    out = []
    for k in range(n):
        s.setReal(vr_in, list(rng.normal(0, [0.005, 0.05, 1.0, 0.01, 0.1])))
        s.doStep(t0 + k * dt, dt)
        out.append(s.getReal(vr_out))
    return np.array(out)


def test_fmu_state_round_trip_is_bit_exact(md, unzipdir):
    s = _slave(md, unzipdir, fda=PRESETS["case1"])
    s.exitInitializationMode()
    _run(s, md, 0.0, 20, seed=1)
    state = s.getFMUstate()
    y1 = _run(s, md, 0.02, 30, seed=2)
    s.setFMUstate(state)
    y2 = _run(s, md, 0.02, 30, seed=2)
    # get/set of the full instance data: identical bits
    assert_array_equal(y1, y2)
    blob = s.serializeFMUstate(state)
    other = _slave(md, unzipdir, fda=PRESETS["case5"], name="other")
    other.exitInitializationMode()
    restored = other.deSerializeFMUstate(blob)
    other.setFMUstate(restored)
    y3 = _run(other, md, 0.02, 30, seed=2)
    assert_array_equal(y1, y3)  # serialized in one instance, restored in another
    with pytest.raises(FMICallException) as exc:
        other.deSerializeFMUstate(blob[:-3])
    assert exc.value.status == 3
    for inst, st in ((s, state), (other, restored)):
        inst.freeFMUstate(st)
        inst.terminate()
        inst.freeInstance()
    assert len(blob) > 0


def test_bank_state_snapshot_allows_retrying_a_step(fmu):
    fdas = [PRESETS[c] for c in ("case1", "case2", "case3", "case4")]
    u = np.tile([0.001, 0.02, 0.3, 0.004, -0.01], (4, 1))
    with FDAFmuBank(fmu, fdas) as bank:
        bank.initialize(0.0, u)
        bank.step(0.0, 1e-3, u)
        snap = bank.get_state()
        y1 = bank.step(1e-3, 1e-3, 2 * u)
        bank.set_state(snap)
        assert bank.time == pytest.approx(1e-3, rel=1e-15)
        y2 = bank.step(1e-3, 1e-3, 2 * u)
        bank.get_state(snap)  # overwrite in place
        bank.free_state(snap)
    assert_array_equal(y1, y2)


def test_four_instances_in_one_process_are_independent(fmu):
    fdas = [PRESETS[c].replace(sign_mode=m) for c, m in
            (("case1", "exact"), ("case2", "atan"), ("case3", "exact"), ("case5", "atan"))]
    rng = np.random.default_rng(3)
    u = rng.normal(0, [0.005, 0.05, 1.0, 0.01, 0.1], size=(60, 4, 5))
    with FDAFmuBank(fmu, fdas) as bank:
        y_all = [bank.initialize(0.0, u[0])]
        for k in range(59):
            y_all.append(bank.step(k * 1e-3, 1e-3, u[k]))
    y_all = np.array(y_all)
    for i, fda in enumerate(fdas):
        with FDAFmuBank(fmu, [fda]) as one:
            y_one = [one.initialize(0.0, u[0, i:i + 1])]
            for k in range(59):
                y_one.append(one.step(k * 1e-3, 1e-3, u[k, i:i + 1]))
        # no shared state: each instance alone gives the same bits
        assert_array_equal(np.array(y_one)[:, 0], y_all[:, i], err_msg=f"instance {i}")
    assert np.ptp(y_all[-1, :, 0]) > 0  # the four really differ


def test_reset_restores_defaults_and_reruns_identically(md, unzipdir):
    s = _slave(md, unzipdir, fda=PRESETS["case3"])
    s.exitInitializationMode()
    y1 = _run(s, md, 0.0, 25, seed=4)
    s.reset()
    # exact: the defaults are stored constants
    assert_allclose(s.getReal(_vr(md, ["alpha", "k_pi", "z_pi"])), [50.0, 40000.0, 0.0],
                    rtol=0, err_msg="defaults after fmi2Reset")
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    _set_params(s, md, PRESETS["case3"])
    s.exitInitializationMode()
    y2 = _run(s, md, 0.0, 25, seed=4)
    s.terminate()
    s.freeInstance()
    assert_array_equal(y1, y2)


BAD_PARAMETERS = [("alpha", 1.0), ("alpha", 0.5), ("R", 0.0), ("stroke", -0.1), ("beta", 0.0),
                  ("rho", 0.0), ("k_pi", -1.0), ("m_pi", -0.2), ("internal_step", 0.0),
                  ("atf", 0.0), ("alpha", math.nan), ("k_pi", math.inf)]


@pytest.mark.parametrize("name,value", BAD_PARAMETERS)
def test_bad_parameter_gives_fmi2error_with_message(md, unzipdir, name, value):
    log = _Log()
    s = _slave(md, unzipdir, log=log)
    s.setupExperiment(startTime=0.0)
    with pytest.raises(FMICallException) as exc:
        s.setReal(_vr(md, [name]), [value])
    assert exc.value.status == 3
    assert len(log.errors()) == 1 and name in log.errors()[0], log.messages
    s.enterInitializationMode()
    s.exitInitializationMode()  # the rejected value was not stored: defaults stay valid
    assert_allclose(s.getReal(_vr(md, ["alpha"])), [50.0], rtol=0,  # stored default, exact
                    err_msg=f"{name} = {value} must not have been stored")
    s.terminate()
    s.freeInstance()


def test_other_misuse_gives_fmi2error_not_a_crash(md, unzipdir):
    log = _Log()
    s = _slave(md, unzipdir, log=log, fda=PRESETS["case1"])
    with pytest.raises(FMICallException):
        s.setInteger(_vr(md, ["sign_mode"]), [2])
    s.exitInitializationMode()
    with pytest.raises(FMICallException):  # fixed parameter after initialization
        s.setReal(_vr(md, ["k_pi"]), [1e5])
    with pytest.raises(FMICallException):
        s.doStep(0.0, 0.0)
    with pytest.raises(FMICallException):
        s.setReal(_vr(md, ["carforce_out"]), [1.0])
    with pytest.raises(FMICallException):
        s.getReal([999])
    errors = log.errors()
    s.terminate()
    s.freeInstance()
    assert len(errors) == 5, log.messages
    assert "sign_mode" in errors[0] and "fixed" in errors[1] and "> 0" in errors[2]


def test_wrong_guid_fails_at_instantiate(md, unzipdir):
    log = _Log()
    s = FMU2Slave(guid="{00000000-0000-0000-0000-000000000000}", unzipDirectory=unzipdir,
                  modelIdentifier="FDA", instanceName="bad")
    with pytest.raises(Exception, match="Failed to instantiate"):
        s.instantiate(callbacks=log.callbacks)
    s.freeLibrary()
    assert len(log.errors()) == 1 and "GUID" in log.errors()[0]


def test_instantiate_free_1000_times_leaks_nothing(tmp_path):
    valgrind, gcc = shutil.which("valgrind"), shutil.which("gcc")
    if not valgrind or not gcc:
        pytest.skip("valgrind or gcc not installed (CI: apt-get install valgrind)")
    src = REPO / "fda_fmu"
    exe = tmp_path / "leak_check"
    subprocess.run([gcc, "-std=c99", "-g", "-O1", "-Wall", "-Wextra", "-Werror",
                    f"-I{src / 'include'}", f"-I{src / 'FDA'}", f"-I{src / 'src'}",
                    str(REPO / "tests/fmu_leak_check.c"), str(src / "FDA/model.c"),
                    str(src / "src/fmi2_glue.c"), "-lm", "-o", str(exe)], check=True)
    res = subprocess.run([valgrind, "-q", "--leak-check=full", "--show-leak-kinds=all",
                          "--errors-for-leak-kinds=all", "--error-exitcode=1", str(exe), "1000"],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert res.stdout.startswith("ok 1000"), res.stdout


# --------------------------------------------------------------------------
# directional derivatives
# --------------------------------------------------------------------------

@pytest.mark.parametrize("mode", MODES)
def test_directional_derivatives_match_finite_differences(md, unzipdir, mode):
    fda = PRESETS["case2"].replace(sign_mode=mode, atf=200.0)
    me = FMU2Model(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier="FDA",
                   instanceName="dd")
    me.instantiate()
    me.setupExperiment(startTime=0.0)
    me.enterInitializationMode()
    _set_params(me, md, fda)
    known = list(INPUT_NAMES) + ["z_pi", "v_pi"]
    unknown = list(OUTPUT_NAMES) + ["der(z_pi)", "der(v_pi)"]
    vk, vu = _vr(md, known), _vr(md, unknown)
    # v_rel = 0.012 m/s: inside the atan's transition (atf v = 2.4) and away from 0
    x0 = np.array([0.003, -0.02, 0.7, 0.011, 0.05, 0.009, -0.008])

    def set_point(x):
        me.setReal(vk[:5], list(x[:5]))
        me.setContinuousStates((c_double * 2)(*x[5:]), 2)
    me.exitInitializationMode()
    set_point(x0)
    J = np.array([me.getDirectionalDerivative(vu, [vk[j]], [1.0]) for j in range(7)]).T
    scale = np.array([0.005, 0.05, 1.0, 0.005, 0.05, 0.005, 0.05])
    J_fd = np.empty_like(J)
    for j in range(7):
        h = 1e-5 * scale[j]
        xp, xm = x0.copy(), x0.copy()
        xp[j] += h
        xm[j] -= h
        set_point(xp)
        fp = np.array(me.getReal(vu))
        set_point(xm)
        fm = np.array(me.getReal(vu))
        J_fd[:, j] = (fp - fm) / (2 * h)
    set_point(x0)
    d_car_dac = me.getDirectionalDerivative(vu[:1], [vk[2]], [1.0])[0]
    me.terminate()
    me.freeInstance()
    # central differences with h = 1e-5 of each known's scale: truncation (h/v)^2 ~ 1e-8
    # for the quadratic damper and the atan, round-off ~1e-16 |F| / h ~ 1e-9 of the
    # column; 1e-6 relative leaves margin, the atol of 1e-9 * max|J| covers exact zeros
    assert_allclose(J, J_fd, rtol=1e-6, atol=1e-9 * np.max(np.abs(J)), err_msg=mode)
    # dF_car/da_c with the plunger free is minus the car added mass (fda.py)
    # same closed form on both sides, different operation order: rounding only
    assert_allclose(d_car_dac, -fda.car_added_mass, rtol=1e-12, err_msg="dF_car/da_c")


def test_bank_jacobian_matches_directional_derivatives(fmu):
    fdas = [PRESETS["case1"], PRESETS["case4"]]
    with FDAFmuBank(fmu, fdas) as bank:
        bank.initialize(0.0, np.tile([0.0, 0.01, 0.5, 0.002, -0.03], (2, 1)))
        J = bank.jacobian()
    assert J.shape == (2, 5, 5)
    assert_allclose(J[:, 0, 2], [-f.car_added_mass for f in fdas], rtol=1e-12,
                    err_msg="dF_car/da_c = -car added mass")  # same formula, rounding only
    # dF_bogie/dz_b = -k_pi is a stored parameter: exact
    assert_allclose(J[:, 1, 3], [-f.k_pi for f in fdas], rtol=0, err_msg="dF_bogie/dz_b")


# --------------------------------------------------------------------------
# bank API
# --------------------------------------------------------------------------

def test_bank_initial_plunger_relaxed_and_shapes(fmu):
    fdas = [PRESETS["case1"], PRESETS["case2"]]
    u = np.array([[0.0, 0.0, 0.0, 0.01, 0.0], [0.001, 0.0, 0.0, -0.02, 0.0]])
    with FDAFmuBank(fmu, fdas) as bank:
        y0 = bank.initialize(0.0, u)
        with pytest.raises(ValueError, match="shape"):
            bank.step(0.0, 1e-3, u[:1])
        with pytest.raises(FMUError, match="fmi2DoStep"):
            bank.step(0.0, -1e-3, u)
    # default z_pi0 = z_b, v_pi0 = v_b: spring relaxed, no flow -> zero forces
    # all exact: copies of the inputs and products with an exact zero
    assert_allclose(y0[:, 2], u[:, 3], rtol=0, err_msg="z_pi0 = z_b")
    assert_allclose(y0[:, [0, 1, 4]], 0.0, atol=0, err_msg="no force, no pressure at t0")
    assert_allclose(y0[:, 3], u[:, 3] - u[:, 0], rtol=1e-15, err_msg="s_rel = z_pi - z_c")


def test_bank_works_with_another_fmu_having_the_same_names(fmu, tmp_path):
    """'Plug in another FMU': the bank goes by variable names, not by our file."""
    other = tmp_path / "Other.fmu"
    shutil.copy(fmu, other)
    with FDAFmuBank(other, [PRESETS["case1"]]) as bank:
        y = bank.initialize(0.0, np.array([[0, 0, 0, 0.01, 0]]))
    assert_allclose(y[0, 2], 0.01, rtol=0, err_msg="z_pi0 = z_b")  # a copy: exact


# --------------------------------------------------------------------------
# build
# --------------------------------------------------------------------------

def _copy_sources(tmp_path) -> Path:
    src = tmp_path / "fda_fmu"
    shutil.copytree(REPO / "fda_fmu", src, ignore=shutil.ignore_patterns("build"))
    return src


def test_stale_detection_rebuilds_only_on_content_change(tmp_path):
    src = _copy_sources(tmp_path)
    out = tmp_path / "cache" / "FDA.fmu"
    p = fmu_build.fmu_path(out=out, src=src)
    assert p == out.resolve() and not fmu_build.is_stale(out, src)
    st1 = out.stat()
    fmu_build.fmu_path(out=out, src=src)
    assert out.stat().st_mtime_ns == st1.st_mtime_ns  # up to date: no rebuild
    model_c = src / "FDA/model.c"
    model_c.touch()  # new mtime, same content
    assert not fmu_build.is_stale(out, src)
    model_c.write_text(model_c.read_text() + "\n/* changed */\n")
    assert fmu_build.is_stale(out, src)
    fmu_build.fmu_path(out=out, src=src)
    assert not fmu_build.is_stale(out, src)
    info = fmu_build.read_build_info(out)
    assert info["source_sha256"] == fmu_build.source_hash(src)
    assert [p.name for p in out.parent.iterdir() if p.name.startswith(".fda_build")] == []
    # the real cache was not touched by any of this
    assert fmu_build.DEFAULT_SOURCE_DIR.resolve() != src.resolve()


def test_build_errors_are_one_line_user_errors(tmp_path):
    src = _copy_sources(tmp_path)
    xml = src / "FDA/modelDescription.xml"
    xml.write_text(xml.read_text().replace('guid="{', 'guid="{0'))
    with pytest.raises(fmu_build.FMUBuildError, match="GUID mismatch"):
        fmu_build.build_fmu(tmp_path / "x.fmu", src)
    (src / "src/model.h").unlink()
    with pytest.raises(fmu_build.FMUBuildError, match="sources not found"):
        fmu_build.fmu_path(out=tmp_path / "x.fmu", src=src)
    assert not (tmp_path / "x.fmu").exists()


def _build_in_process(args):
    out, src = args
    return str(fmu_build.fmu_path(out=Path(out), src=Path(src)))


def test_two_processes_building_at_once(tmp_path):
    src = _copy_sources(tmp_path)
    out = tmp_path / "cache" / "FDA.fmu"
    ctx = multiprocessing.get_context("spawn" if sys.platform == "darwin" else "fork")
    with ctx.Pool(2) as pool:
        paths = pool.map(_build_in_process, [(str(out), str(src))] * 2)
    assert paths == [str(out.resolve())] * 2
    assert len(fmpy.validation.validate_fmu(str(out))) == 0


def test_fmpy_can_rebuild_the_binary_from_the_shipped_sources(fmu, md, tmp_path):
    if not shutil.which("cmake"):
        pytest.skip("cmake not installed")
    from fmpy.build import build_platform_binary
    unz = Path(fmpy.extract(str(fmu), unzipdir=tmp_path / "unz")).resolve()
    shutil.rmtree(unz / "binaries")
    build_platform_binary(unz)  # fmpy's CMake project over sources/ (as `fmpy compile`)
    assert (unz / "binaries/linux64/FDA.so").is_file()
    res = fmpy.simulate_fmu(str(unz), start_values={"frame_pos_in": 0.01}, stop_time=0.1,
                            output=["frameforce_out"])
    ours = fmpy.simulate_fmu(str(fmu), start_values={"frame_pos_in": 0.01}, stop_time=0.1,
                             output=["frameforce_out"])
    # same sources, other compiler flags (fmpy's CMake): equal to rounding
    assert_allclose(res["frameforce_out"], ours["frameforce_out"], rtol=1e-12,
                    err_msg="fmpy-compiled vs our binary")


def test_cmake_alone_builds_the_fmu(tmp_path):
    cmake = shutil.which("cmake")
    if not cmake:
        pytest.skip("cmake not installed")
    b = tmp_path / "build"
    subprocess.run([cmake, "-S", str(REPO / "fda_fmu"), "-B", str(b)], check=True,
                   capture_output=True)
    subprocess.run([cmake, "--build", str(b)], check=True, capture_output=True)
    assert len(fmpy.validation.validate_fmu(str(b / "FDA.fmu"))) == 0
    res = fmpy.simulate_fmu(str(b / "FDA.fmu"), start_values={"frame_pos_in": 0.01},
                            stop_time=0.05, output=["frameforce_out"])
    assert res["frameforce_out"][0] == pytest.approx(-400.0, rel=1e-12)  # -k_pi * 0.01


# --------------------------------------------------------------------------
# CLI
# --------------------------------------------------------------------------

def test_cli_build_and_check(tmp_path, capsys):
    from ngt_fullcar.cli import main
    out = tmp_path / "cli" / "FDA.fmu"
    assert main(["fmu", "build", "--out", str(out)]) == 0
    assert "built" in capsys.readouterr().out and out.is_file()
    assert main(["fmu", "check", str(out), "--dt", "2e-4", "--duration-s", "0.5"]) == 0
    text = capsys.readouterr().out
    assert "validation: no problems" in text and "case5/atan" in text
    worst = float(re.search(r"max relative error ([\d.e+-]+)", text).group(1))
    assert worst < 1e-5  # O(dt^2) extrapolation error at dt = 2e-4 s: ~1e-6
    assert main(["fmu", "check", str(tmp_path / "missing.fmu")]) == 2
    assert "does not exist" in capsys.readouterr().err
