"""The low-rank (Woodbury) update of the quasi-linear full car against the direct solve.

The search of the optimization (issue 13) evaluates hundreds of designs, each a fixed
point over the FDA damping c; ``linear.LowRankResponse`` solves the dynamic stiffness
once and updates it for every further c with the identity
(Z0 + U V^T)^-1 = Z0^-1 - Z0^-1 U (I + V^T Z0^-1 U)^-1 V^T Z0^-1. The reference here is
the brute force: :func:`linear.frequency_response` solved anew at every c.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from ngt_fullcar import linear as L
from ngt_fullcar.fda import preset
from ngt_fullcar.parameters import CarbodyParams
from ngt_fullcar.track import erri_psd

PV = lambda Om: erri_psd("vertical-high", Om)  # noqa: E731
PC = lambda Om: erri_psd("crosslevel-high", Om)  # noqa: E731


@pytest.mark.parametrize("carbody", [None, CarbodyParams(model="flexible", bending_hz=8.0)],
                         ids=["rigid", "flexible-8Hz"])
def test_update_equals_the_direct_solve_at_every_damping(carbody):
    sysm = L.full_car(fda=preset("case5"), carbody=carbody)
    w = 440 / 3.6 * np.geomspace(2 * math.pi / 150, 2 * math.pi / 3, 120)
    r = L.LowRankResponse(sysm, w)
    # the FDA damping matrix has one term per FDA: rank 4
    assert r.P.shape[1] == 4, r.P.shape
    assert_allclose(r.P @ r.P.T, sysm.D_fda, atol=1e-12 * np.abs(sysm.D_fda).max(),
                    err_msg="D_fda = P P^T")
    # c0 first, then below, far above and zero (the undamped plunger: the update must
    # not go through it); 1e-9: round-off of two solves of a system whose entries span
    # the contact stiffness to the fluid inertia
    for c in (4000.0, 1500.0, 60000.0, 0.0, 4000.0):
        want = L.frequency_response(sysm.with_c_fda(c), w)
        got = r(c)
        assert_allclose(got, want, rtol=0, atol=1e-9 * np.abs(want).max(),
                        err_msg=f"H at c = {c} N s/m")


def test_quasi_linear_fixed_point_is_the_same_with_both_solvers():
    kw = dict(law="gaussian", n=200, rtol=1e-8)
    a = L.fullcar_quasi_linear(None, preset("case3"), PV, PC, 440 / 3.6, 3.0, 150.0, **kw)
    b = L.fullcar_quasi_linear(None, preset("case3"), PV, PC, 440 / 3.6, 3.0, 150.0,
                               solver="low-rank", **kw)
    # both solve the same fixed point to rtol 1e-8: equal within a few times that
    for key in ("sigma_rel", "sigma_vrel", "c_fda"):
        assert_allclose(b[key], a[key], rtol=5e-8, err_msg=key)
    assert_allclose(b["floor"]["floor_centre"]["total"], a["floor"]["floor_centre"]["total"],
                    rtol=5e-8, err_msg="centre floor rms")


@pytest.mark.parametrize("kw, needle", [({"solver": "lu"}, "solver must be"),
                                        ({"solver": "low-rank", "law": "harmonic"}, "constant in w")])
def test_bad_solver_choice_is_refused(kw, needle):
    with pytest.raises(ValueError, match=needle):
        L.fullcar_quasi_linear(None, preset("case1"), PV, PC, 100.0, 3.0, 150.0, n=50, **kw)


def test_update_one_newton_second_per_metre_from_the_first_damping():
    # a step of exactly dc = 1 N s/m from the first damping is an update, not the first
    # response again (reference: the direct solve at that damping)
    sysm = L.full_car(fda=preset("case3"))
    w = 440 / 3.6 * np.geomspace(2 * math.pi / 150, 2 * math.pi / 3, 40)
    r = L.LowRankResponse(sysm, w)
    r(30.0)
    want = L.frequency_response(sysm.with_c_fda(31.0), w)
    # 1e-9: as in the test above
    assert_allclose(r(31.0), want, rtol=0, atol=1e-9 * np.abs(want).max(), err_msg="H at c0 + 1")
