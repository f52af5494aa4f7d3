"""The scheduled active FDA and its time-domain search (docs/model/scheduled_fda.md,
docs/active_robust.md).

References: the z-transform of the estimator's first-order recursions (the exact
steady-state gains of a sampled tone), the hysteresis band by hand, the band-limited
synthesis of the plain track (a mixed track shares its phases), and a synthetic
"car" whose best alpha per scenario is known, for the search, the oracle and the
verification (no Exudyn). The FMU and the native element meet the reference under
prescribed motion in tests/test_fda_variants.py, and on the full car there too.
"""

from __future__ import annotations

import cmath
import json
import math
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from ngt_fullcar import fda as F
from ngt_fullcar.errors import ParameterError
from ngt_fullcar.fda import ControllerState, preset
from ngt_fullcar.studies import active_robust as A
from ngt_fullcar.studies import optimization as O

CASE5 = preset("case5")


def scheduled(**kw):
    return CASE5.replace(variant="active", controller="scheduled", alpha=11.8, **kw)


# --------------------------------------------------------------------------
# the estimator and the switching
# --------------------------------------------------------------------------

def _gains(f_hz: float, fs: float, h: float) -> tuple[float, float]:
    """|H_low|^2 and |H_high|^2 of lp[k+1] = lp[k] + c (u[k] - lp[k]), high = u - lp (after
    the update), at a sampled tone of f_hz: by the z-transform, lp = c z/(z - 1 + c) u
    when lp is read after its update."""
    c = 1 - math.exp(-2 * math.pi * fs * h)
    z = cmath.exp(1j * 2 * math.pi * f_hz * h)
    hl = c * z / (z - (1 - c))
    return abs(hl) ** 2, abs(1 - hl) ** 2


def test_estimator_two_tone_energies_and_share():
    # u = a1 sin(2 pi f1 t) + a2 sin(2 pi f2 t): in steady state the running mean squares
    # are the tones' powers a^2/2 times the recursions' gains (cross terms average out
    # over the 5 s window: their ripple at f2 - f1 is under 0.5 %)
    f = scheduled(sched_split_hz=2.0, sched_window=5.0)
    h, f1, f2, a1, a2 = 1e-3, 0.7, 8.0, 0.02, 0.01
    st = ControllerState.start(f)
    lows, highs = [], []
    for k in range(40000):
        t = k * h
        u = a1 * math.sin(2 * math.pi * f1 * t) + a2 * math.sin(2 * math.pi * f2 * t)
        F.schedule_update(f, st, u, h)
        if k >= 20000:
            lows.append(st.e_low[0])
            highs.append(st.e_high[0])
    l1, h1 = _gains(f1, 2.0, h)
    l2, h2 = _gains(f2, 2.0, h)
    e_low = 0.5 * a1 ** 2 * l1 + 0.5 * a2 ** 2 * l2
    e_high = 0.5 * a1 ** 2 * h1 + 0.5 * a2 ** 2 * h2
    # the tolerance is the exponential window's leftover ripple (measured 0.2 %): 1 %
    assert_allclose(np.mean(lows), e_low, rtol=0.01, err_msg="low-frequency energy")
    assert_allclose(np.mean(highs), e_high, rtol=0.01, err_msg="high-frequency energy")
    assert_allclose(st.low_share()[0], e_low / (e_low + e_high), rtol=0.02, err_msg="share")
    # and the sampled gains are the continuous first-order ones within 2 pi f h (0.4 % at
    # 0.7 Hz, 5 % at 8 Hz; measured 0.2 % and 1.3 %): the low-pass 1/(1 + (f/fs)^2) at
    # 0.7 Hz, the high-pass (f/fs)^2/(1 + (f/fs)^2) at 8 Hz
    assert_allclose(l1, 1 / (1 + (f1 / 2.0) ** 2), rtol=0.004)
    assert_allclose(h2, (f2 / 2.0) ** 2 / (1 + (f2 / 2.0) ** 2), rtol=0.02)


def test_estimator_window_is_h_over_window():
    # a constant input after the low-pass has settled: e_low follows (h/window) steps
    f = scheduled(sched_window=2.0)
    st = ControllerState.start(f)
    st.low[:] = 1.0                               # settled: u = low, no high part
    F.schedule_update(f, st, 1.0, 0.01)
    assert_allclose(st.e_low, 0.01 / 2.0, rtol=1e-12)
    assert_allclose(st.e_high, 0.0, atol=1e-15)


def _set_share(st: ControllerState, share: float) -> None:
    st.e_low[:] = share
    st.e_high[:] = 1.0 - share
    st.low[:] = 0.0


@pytest.mark.parametrize("share, start, expect", [
    (0.56, 0.0, 1.0),     # above threshold + hysteresis/2 = 0.55: long-wave
    (0.54, 0.0, 0.0),     # inside the band: kept
    (0.54, 1.0, 1.0),
    (0.46, 1.0, 1.0),
    (0.44, 1.0, 0.0),     # below 0.45: short-wave
    (0.44, 0.0, 0.0),
])
def test_switching_with_hysteresis(share, start, expect):
    f = scheduled(sched_threshold=0.5, sched_hysteresis=0.1)
    st = ControllerState.start(f)
    _set_share(st, share)
    st.high[:] = start
    # u = 0 and a tiny step leave the energies where they are (changes ~1e-12)
    F.schedule_update(f, st, 0.0, 1e-12)
    assert st.high[0] == expect
    cmd = F.alpha_command(f, st, 0.0, 0.0)
    assert cmd[0] == (f.alpha_high if expect else f.alpha_low)


def test_switching_follows_the_content_of_a_signal():
    # 20 s of a 0.8 Hz tone (share ~0.86 at fs = 2 Hz), then 20 s at 12 Hz (share ~0.03):
    # long-wave during the first, short-wave within a few windows of the change
    f = scheduled(sched_split_hz=2.0, sched_window=1.0, sched_threshold=0.5)
    st, h = ControllerState.start(f), 1e-3
    regime = []
    for k in range(40000):
        t = k * h
        fr = 0.8 if t < 20 else 12.0
        F.controller_step(f, st, 0.0, 0.01 * math.sin(2 * math.pi * fr * t), 0.0, h)
        regime.append(st.high[0])
    regime = np.array(regime)
    t = np.arange(40000) * h
    assert regime[(t > 5) & (t < 20)].min() == 1.0
    assert regime[t > 25].max() == 0.0
    # the share falls from 0.86 through 0.45 within about ln(0.86/0.45 ...) windows:
    # the switch comes between 0.1 s and 5 s after the change
    first_low = t[(t > 20) & (regime == 0.0)][0]
    assert 20.1 < first_low < 25.0
    assert_allclose(st.alpha[0], f.alpha_low, rtol=1e-9, err_msg="alpha ends at alpha_low")


# --------------------------------------------------------------------------
# bad input: one line naming the parameter and its range
# --------------------------------------------------------------------------

@pytest.mark.parametrize("changes, message", [
    (dict(sched_window=0.1), "sched_window = 0.1 is not allowed: must be in [0.2, 60] s"),
    (dict(sched_split_hz=20.0), "sched_split_hz = 20.0 is not allowed: must be in [0.3, 10] Hz"),
    (dict(sched_threshold=0.02),
     "sched_threshold = 0.02 with sched_hysteresis = 0.1 is not allowed: threshold -+ "
     "hysteresis/2 must lie inside (0, 1), or alpha never switches"),
    (dict(sched_hysteresis=0.6), "sched_hysteresis = 0.6 is not allowed: must be in [0, 0.5] "
                                 "(a share of the stroke-rate energy)"),
    (dict(alpha_low=150.0, alpha_high=100.0),
     "alpha_low = 150.0, alpha_high = 100.0 are not allowed: must be alpha_min <= alpha_low <= "
     "alpha_high <= alpha_max = [10, 200]"),
    (dict(alpha_high=250.0),
     "alpha_low = 11.8, alpha_high = 250.0 are not allowed: must be alpha_min <= alpha_low <= "
     "alpha_high <= alpha_max = [10, 200]"),
])
def test_schedule_checks_are_one_exact_line(changes, message):
    with pytest.raises(ParameterError) as err:
        scheduled(**changes)
    assert str(err.value) == message


def test_schedule_parameters_are_free_for_other_controllers():
    # an out-of-range sched_* does not matter to a controller that does not read it
    CASE5.replace(variant="active", controller="skyhook", sched_window=0.01, alpha_low=500.0)


def test_cli_rejects_an_inconsistent_alpha_range_in_one_line(tmp_path, capsys):
    from ngt_fullcar.cli import main
    f = tmp_path / "p.toml"
    f.write_text('[fda]\nvariant = "active"\ncontroller = "scheduled"\nalpha_low = 150.0\n'
                 'alpha_high = 100.0\n')
    assert main(["run", "--case", "5", "--params", str(f), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "alpha_low = 150.0, alpha_high = 100.0 are not allowed" in err
    assert len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("argv, needle", [
    (["--pop-size", "2"], "pop_size = 2 is not allowed: must be an integer in [4, 1000]"),
    (["--n-gen", "0"], "n_gen = 0 is not allowed: must be an integer in [1, 1000]"),
    (["--passive", "nope.json"], "nope.json does not exist: run `ngt-fullcar optimize` first"),
])
def test_active_robust_bad_input_is_one_line(tmp_path, capsys, monkeypatch, argv, needle):
    from ngt_fullcar.cli import main
    monkeypatch.chdir(tmp_path) if argv[0] == "--passive" else None
    assert main(["active-robust", "--out", str(tmp_path / "o"), "--cache",
                 str(tmp_path / "c"), *argv]) == 2
    err = capsys.readouterr().err
    assert needle in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "o").exists() and not (tmp_path / "c").exists()


REF = {"alpha": 11.8, "R": 0.051, "stroke": 0.68, "beta": 1.0, "k_pi": 6e5, "m_pi": 1.0}


@pytest.mark.parametrize("bounds, needle", [
    ({"alpha_low": (10.0, 80.0)}, "bounds.alpha_low = [10.0, 80.0] is not allowed: its top must "
                                  "not exceed the bottom of bounds.alpha_high"),
    ({"alpha_high": (60.0, 300.0)}, "must lie in the wedge's range [10, 200]"),
    ({"sched_threshold": (0.01, 0.5)}, "bounds.sched_threshold = [0.01, 0.5] is not allowed"),
    ({"sched_window": (5.0, 2.0)}, "bounds.sched_window = [5, 2] is not allowed: low must be "
                                   "below high"),
    ({"pid_gain": (0.0, 1.0)}, "bounds.pid_gain is not allowed: unknown variable"),
])
def test_search_bounds_are_checked_in_one_line(bounds, needle):
    with pytest.raises(ParameterError) as err:
        A.ActiveRobustConfig(reference=REF, high_alpha=199.0,
                             bounds={**A.DEFAULT_BOUNDS, **bounds})
    assert needle in str(err.value), str(err.value)


def test_references_are_read_from_the_passive_result():
    # the committed passive optimization: pareto1 is the best robust design, and pareto0
    # (R 51.5 mm, k_pi 600 kN/m, within 10 % of pareto1) has the largest alpha at its geometry
    ref, high = A.references(A.PASSIVE_RESULT)
    d = json.loads(Path(A.PASSIVE_RESULT).read_text())
    best = next(x for x in d["designs"] if x["best_robust"])
    assert ref["alpha"] == best["fda"]["alpha"]
    p0 = next(x for x in d["designs"] if x["label"] == "pareto0")
    assert high == p0["fda"]["alpha"]


# --------------------------------------------------------------------------
# the mixed track
# --------------------------------------------------------------------------

def test_mixed_track_is_short_waves_then_the_plain_band():
    from ngt_fullcar.parameters import TrackParams
    from ngt_fullcar.track.irregularities import rail_irregularities
    start = 3000.0
    mixed = rail_irregularities(TrackParams(long_waves_from=start), 4, 8000.0)
    plain = rail_irregularities(TrackParams(), 4, 8000.0)
    short = rail_irregularities(TrackParams(lambda_max=25.0), 4, 8000.0)
    x = np.arange(mixed.n) * 0.1
    before, after = x < start, x > start + 150.0
    # the phases are drawn for every bin, so the parts are the plain band's own
    # components: equal to rounding
    for name in ("vertical", "crosslevel"):
        m, p, s = (getattr(r, name) for r in (mixed, plain, short))
        assert_allclose(m[after], p[after], rtol=0, atol=1e-12 * np.abs(p).max(), err_msg=name)
        assert_allclose(m[before], s[before], rtol=0, atol=1e-12 * np.abs(p).max(), err_msg=name)
    # the slope is the derivative of the profile, across the fade-in too (central
    # differences at dx = 0.1 m: O(dx^2 / lambda_min^2) = 0.1 % of the slope)
    z, dz = mixed.vertical, mixed.d_vertical
    cd = (z[2:] - z[:-2]) / 0.2
    assert_allclose(cd, dz[1:-1], rtol=0, atol=0.01 * np.abs(dz).max())


def test_long_wave_weight():
    from ngt_fullcar.track.irregularities import long_wave_weight
    w, dw = long_wave_weight(np.array([0.0, 100.0, 175.0, 250.0, 400.0]), 100.0, 150.0)
    assert_allclose(w, [0.0, 0.0, 0.5, 1.0, 1.0], atol=1e-15)
    assert_allclose(dw[2], 0.5 * math.pi / 150.0, rtol=1e-12)   # the raised cosine's peak slope
    with pytest.raises(ParameterError, match="mixed_split = 200.0 is not allowed"):
        from ngt_fullcar.parameters import TrackParams
        TrackParams(long_waves_from=100.0, mixed_split=200.0)


# --------------------------------------------------------------------------
# the search, the verification and the oracle on a synthetic car
# --------------------------------------------------------------------------

#: the synthetic car's best fixed alpha: 200 where the long waves are, 12 elsewhere
def _best_alpha(params) -> float:
    return 200.0 if params.track.lambda_max >= 150 and params.carbody.model == "rigid" else 12.0


def _gain(params, alpha: float) -> float:
    """Reduction [-] of the synthetic car at a fixed alpha: 20 % at its best alpha, falling
    with the square of log alpha's distance from it."""
    return 0.2 - 0.05 * (math.log(alpha) - math.log(_best_alpha(params))) ** 2


class _Res:
    def __init__(self, summary, series=None):
        self.summary, self.series = summary, series or {}


class FakeRunner:
    """A runner whose car is ``_gain``; a scheduled FDA acts at alpha_high when its
    threshold is below 0.3 in the long-wave scenarios, else at alpha_low. Counts runs."""

    jobs, scheduler = 1, None

    def __init__(self, root):
        self.cache = type("C", (), {"root": str(root)})()
        self.n = 0

    def run(self, specs, keep_series=False):
        out = []
        for s in specs:
            self.n += 1
            p, f = s.params, s.params.fda
            seed = p.run.seed
            if f is None:
                val, al = 1.0, None
            elif f.variant == "active":
                long_ = _best_alpha(p) == 200.0
                al = f.alpha_high if (long_ and f.sched_threshold < 0.3) else f.alpha_low
                val = 1 - _gain(p, al)
            else:
                al = f.alpha
                val = 1 - _gain(p, al)
            val *= 1 + 1e-3 * math.sin(seed)          # seed scatter, the same for all designs
            sm = {O.TD_METRIC: {"centre": val}, "fda_max_s_rel_m": 0.01 if f else None}
            if f is not None and f.variant == "active":
                sm["fda_alpha"] = {"mean": al}
                sm["fda_actuator_power_W"] = {"mean_positive_per_fda": 2.0}
            t = np.arange(0, p.run.duration, 0.005)
            series = {"t": t, "acc_z_centre": 0.1 * np.sin(2 * np.pi * 1.0 * t)}
            if f is not None and f.variant == "active":
                series["fda_alpha"] = np.full((t.size, 4), al)
            out.append(_Res(sm, series if keep_series else None))
        return out


def _tiny(**kw):
    return A.ActiveRobustConfig(
        reference=REF, high_alpha=199.0,
        scenarios=O.make_scenarios(((3.0, 25.0), (3.0, 150.0)), (400.0,)),
        pop_size=6, n_gen=2, search_duration_s=10.0, verify_seeds=3, verify_duration_s=10.0,
        n_verify=1, oracle_alphas=(12.0, 40.0, 200.0), mixed_duration_s=20.0,
        mixed_switch_s=10.0, **kw)


def test_pipeline_on_a_synthetic_car(tmp_path):
    from ngt_fullcar.render import active_robust as R
    cfg = _tiny()
    runner = FakeRunner(tmp_path)
    res = A.compute(cfg, runner, checkpoint=tmp_path / "ck.pkl", progress=False,
                    measure_scaling=False)
    d = res.data
    # the reference (robust passive, alpha 11.8): by hand, 100 (0.2 - 0.05 ln(11.8/12)^2)
    ref = d["designs"][0]["time_domain"]["3-25m@400"]["reduction_mean_pct"]
    assert_allclose(ref, 100 * _gain_hand(11.8, 12.0), rtol=2e-3)
    # the oracle picks the grid alpha nearest the known optimum in every scenario
    o = d["oracle"]["per_scenario"]
    assert o["3-25m@400"]["alpha"] == 12.0 and o["3-150m@400"]["alpha"] == 200.0
    assert_allclose(o["3-150m@400"]["reduction_mean_pct"], 20.0, rtol=2e-3)
    # the seeded first population holds a switching design (threshold 0.06 < 0.3): the
    # verified one gains the oracle's 20 % in 3-150 m and loses nothing in 3-25 m
    best = R.best(res)
    m = best["margin_over_reference"]
    assert_allclose(m["3-150m@400"]["margin_mean_pts"],
                    100 * (_gain_hand(199.0, 200.0) - _gain_hand(11.8, 200.0)), rtol=1e-2)
    assert m["3-25m@400"]["margin_mean_pts"] >= -1e-9
    assert best["meets_goal"] and best["never_worse_ci"]
    # the files: verified.json in the passive optimization's format
    files = R.write(res, tmp_path / "out")
    v = json.loads((tmp_path / "out" / "active_robust" / "verified.json").read_text())
    assert [s["name"] for s in v["scenarios"]] == ["3-25m@400", "3-150m@400"]
    e = v["designs"][2]
    assert e["fda"]["controller"] == "scheduled" and "sched_threshold" in e["fda"]
    assert set(e["time_domain"]["3-150m@400"]) == {"reduction_mean_pct", "reduction_ci95_pct",
                                                  "n_seeds"}
    assert e["time_domain"]["3-150m@400"]["n_seeds"] == 3
    assert any(p.name == "mixed_track.png" for p in files)
    md = (tmp_path / "out" / "active_robust" / "active_robust.md").read_text()
    assert "Yes:" in md
    # resumed: the search's checkpoint says it is done, so it evaluates only the front
    # again (the runs are the runner's cache's business), never a new generation
    n1 = runner.n
    res2 = A.compute(cfg, runner, checkpoint=tmp_path / "ck.pkl", progress=False,
                     measure_scaling=False)
    # and its history and cost are the whole search's (kept beside the checkpoint)
    assert res2.data["cost"]["search_runs"] == d["cost"]["search_runs"]
    assert len(res2.data["front"]) == len(d["front"])
    assert res2.data["designs"][2]["fda"] == d["designs"][2]["fda"]
    n_search = len(cfg.scenarios) * (1 + 2)           # baseline + the two references
    assert runner.n - n1 < n1, (n1, runner.n)
    assert runner.n - n1 >= n_search


def _gain_hand(alpha, best):
    return 0.2 - 0.05 * math.log(alpha / best) ** 2


def test_margins_and_the_choice_of_designs():
    scen = O.make_scenarios(((3.0, 25.0), (3.0, 150.0)), (400.0, 440.0))
    red = {s.name: [2.0, 4.0] for s in scen}
    red["3-150m@440"] = [10.0, 12.0]
    ref = {s.name: [1.0, 1.0] for s in scen}
    worst, target, per = A.margins(red, ref, scen)
    # by hand: margins 2, 2 in 3-25 m; 2 at 3-150/400 and 10 at 3-150/440 -> target 6
    assert worst == 2.0 and target == 6.0 and per["3-150m@440"] == 10.0
    hist = [{"worst_margin": -1.5, "target_margin": 9.0}, {"worst_margin": 0.5, "target_margin": 3.0},
            {"worst_margin": 0.0, "target_margin": 4.0}, {"worst_margin": -0.2, "target_margin": 8.0},
            {"worst_margin": 0.02, "target_margin": 3.95}, {"worst_margin": -3.0, "target_margin": 12.0}]
    # the best safe one (2: target 4), the best near-safe one (3: -0.2 >= -1, target 8),
    # then by worst margin: 1 (0.5); 4 is a duplicate of 2 (both margins within 0.1)
    assert A.choose(hist, list(range(6)), 3) == [2, 3, 1]
    assert A.choose(hist, list(range(6)), 5) == [2, 3, 1, 0, 5]
    assert A.choose(hist, [0, 5], 2) == [0, 5]          # nothing safe: by worst margin


def test_first_population_starts_from_the_passive_front():
    cfg = A.ActiveRobustConfig(reference=REF, high_alpha=199.0)
    X = A.initial_population(cfg, 1)
    names = cfg.names
    assert X.shape == (cfg.pop_size, len(names))
    seeded = X[: cfg.pop_size // 2]
    assert_allclose(seeded[:, names.index("alpha_low")], 11.8)
    assert_allclose(seeded[:, names.index("alpha_high")], 199.0)
    assert_allclose(seeded[:, names.index("k_pi")], 6e5)
    lo = np.array([cfg.bounds[n][0] for n in names])
    hi = np.array([cfg.bounds[n][1] for n in names])
    assert np.all(X >= lo) and np.all(X <= hi)


@pytest.mark.slow
def test_quick_study_end_to_end(tmp_path, capsys):
    # the whole chain on the real car, shortened (about a minute on 1 core): the files,
    # the format of verified.json, and the reference's verified reductions against the
    # passive optimization's own verification of pareto1 (10 seeds of 100 s there, 2 of
    # 20 s here: measured 0.03 points apart; 0.3 allows the seeds' scatter)
    from ngt_fullcar.cli import main
    assert main(["active-robust", "--quick", "--jobs", "1", "--out", str(tmp_path / "o"),
                 "--cache", str(tmp_path / "c")]) == 0
    out = capsys.readouterr().out
    assert "wrote 7 files" in out
    d = tmp_path / "o" / "active_robust"
    v = json.loads((d / "verified.json").read_text())
    assert [x["label"] for x in v["designs"]][:2] == ["reference (robust passive)",
                                                     "passive at alpha 198.9"]
    ref = v["designs"][0]["time_domain"]
    passive = json.loads(Path(A.PASSIVE_RESULT).read_text())
    p1 = next(x for x in passive["designs"] if x["best_robust"])["time_domain"]
    for name in ("3-25m@400", "3-150m@400"):
        assert_allclose(ref[name]["reduction_mean_pct"], p1[name]["reduction_mean_pct"],
                        atol=0.3, err_msg=name)
    assert v["designs"][2]["fda"]["controller"] == "scheduled"
    r = json.loads((d / "active_robust.json").read_text())
    assert r["cost"]["scaling"]["wall_s"].keys() == {"1", "2"}
    assert len(r["mixed_track"]["scheduled"]["alpha"]) == 4


def test_fmu_reports_the_estimate_of_the_python_law():
    # the FMU's low_share_out after 2 s of prescribed motion equals the share of
    # schedule_update replayed on the reference's stroke rate (the same law in C and
    # Python; the trajectories agree to 2e-6 of the peak, so the shares to ~1e-5)
    from ngt_fullcar.model.fda_fmu import FDAFmuBank, harmonic_with_rates
    f = CASE5.replace(variant="active", controller="scheduled", sched_window=0.5,
                      sched_threshold=0.3)
    full = harmonic_with_rates(0.004, 0.008, 1.7, 0.4)
    dt = 1e-3
    t = np.arange(0, 2.0 + dt / 2, dt)
    m = np.array([full(x) for x in t])
    with FDAFmuBank(None, [f], internal_step=5e-5) as bank:
        bank.initialize(0.0, m[0:1, :5])
        for k in range(len(t) - 1):
            bank.step(t[k], dt, m[k:k + 1, :5], m[k:k + 1, 5:])
        vr = bank._vars["low_share_out"].valueReference
        share_fmu = bank.slaves[0].getReal([vr])[0]
    ref = F.reference_response(f, lambda x: full(x)[:5], t, z_pi0=m[0, 3], v_pi0=m[0, 4],
                               alpha_hold="end")
    st = ControllerState.start(f)
    for k in range(len(t) - 1):
        F.schedule_update(f, st, ref["v_pi"][k] - m[k, 1], dt)
    assert 0.2 < share_fmu < 0.9
    assert_allclose(share_fmu, st.low_share()[0], rtol=1e-4)
