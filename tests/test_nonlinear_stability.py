"""The nonlinear critical speed (run-down) against the linear one of the same model.

* the cone with Kalker's linear creep through the profile element: the model is linear,
  so the run-down must find the critical speed of Exudyn's linearization of the same
  model (within 3 %, the issue's bound);
* S1002 on 60E1 with Polach's creep (MB1, dry): the nonlinear critical speed at most the
  linear one of the equivalent cone (a limit cycle exists below it);
* bad input of ``stability``: one line, exit 2.
"""

import pytest
from numpy.testing import assert_allclose

from ngt_fullcar.cli import main as cli_main
from ngt_fullcar.constants import KMH
from ngt_fullcar.studies.nonlinear_stability import NonlinearConfig, exudyn_linear, run_down


def test_run_down_of_a_linear_model_finds_its_critical_speed():
    """MB1 on the cone (lam 0.2), linear creep: Exudyn's linearization crosses at 302 km/h;
    the run-down from 1.06 times that, 2.5 (km/h)/s, finds it within 3 % (measured -1.9 %:
    the speed lost while the decay rate reaches 0.2 1/s and over the 1 s smoothing)."""
    cfg = NonlinearConfig(vehicle="mb1", profile="conical", creep="linear", conicity=0.2,
                          v_start_kmh=320.0, v_end_kmh=250.0, y0=0.5e-3)
    p = cfg.params()
    v_lin = exudyn_linear(p, 250 / KMH, 320 / KMH, n=8)
    assert v_lin is not None
    nl = run_down(cfg)
    assert_allclose(nl["critical_speed_kmh"], v_lin * KMH, rtol=0.03)
    assert nl["critical_speed_kmh"] <= v_lin * KMH          # the lag is one way


@pytest.mark.slow
def test_real_profiles_hunt_below_their_linear_critical_speed():
    """MB1, S1002 on 60E1 1:40, Polach dry, from 400 km/h with 5 mm: a limit cycle survives
    below the linear critical speed of the same data, the linear model with the equivalent
    cone at 3 mm (EN 14363's reference amplitude; MB1 at conicity 0.18: about 280 km/h),
    and its branch starts on the flange (above 6 mm). Exudyn's linearization at the
    centred position is no reference here: the pair's contact point jumps within 0.25 mm
    of the centre, so its slope there depends on how the jump is smoothed."""
    from ngt_fullcar.stability import linear_stability
    from ngt_fullcar.vehicle import describe
    cfg = NonlinearConfig(vehicle="mb1", profile="s1002-60e1", creep="polach", friction=0.4,
                          v_start_kmh=400.0, v_end_kmh=100.0, decel_kmh_s=5.0)
    nl = run_down(cfg)
    lin = linear_stability(describe(cfg.params()), 400 / KMH, 100 / KMH, n=20)
    assert nl["critical_speed_kmh"] is not None and lin.critical_speed is not None
    assert nl["critical_speed_kmh"] < lin.critical_speed * KMH
    assert max(a for _, a in nl["limit_cycle"]) > 6.0


@pytest.mark.parametrize("argv, needle", [
    (["stability", "--profile", "s1002-60e1"], "needs --nonlinear"),
    (["stability", "--creep", "polach"], "needs --nonlinear"),
    (["stability", "--nonlinear", "--friction", "1.5"], "--friction = 1.5"),
    (["stability", "--nonlinear", "--conicity", "0.1", "0.2"], "one --conicity"),
])
def test_stability_bad_input(argv, needle, capsys, tmp_path):
    """One line naming the option, exit 2, before computing (nothing written)."""
    with pytest.raises(SystemExit) as e:
        raise SystemExit(cli_main(argv + ["--out", str(tmp_path / "o")]))
    assert e.value.code == 2
    err = capsys.readouterr().err.strip()
    assert needle in err and len(err.splitlines()) == 1, err
    assert not (tmp_path / "o").exists()
