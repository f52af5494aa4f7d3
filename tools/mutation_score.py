"""Writes results/mutation*.md and .json: the mutation score of the test suite on the
modules whose errors the physics tests must catch.

    python tools/mutation_score.py [--set core|model|lateral] [--jobs N] [--keep DIR]
                                   [--max-minutes M] [--recheck-survivors] [--render]

A long run can be split: ``--keep DIR --max-minutes M`` stops after M minutes and the next
run with the same DIR goes on; ``--recheck-survivors`` runs the tests added since DIR was
made against its surviving mutants (after tests were written for them).

mutmut (``[tool.mutmut]`` in pyproject.toml; ``pip install -e ".[mutation]"``) mutates,
in a scratch copy of the repository, the modules of one set and runs, for each mutant,
the tests of the default tier that cover the mutated function, restricted to the unit and
physics tests of these modules (``SETS`` below; a subset can only kill fewer mutants, so
the score is a lower bound for the whole default tier). A mutant is killed when a test
fails. Score = killed / (killed + survived + no tests); timeouts and crashes count as killed.

* ``core`` (default): fda.py, comfort.py, stats.py, track/ -> ``results/mutation.md``;
  target 90 %.
* ``model``: the linear models (linear/, the independent reference of the Exudyn
  models), the Exudyn FDA element (model/fda_native.py) and the FMU coupling
  (model/fda_fmu_coupling.py) -> ``results/mutation_model.md``; target 90 %. Many
  mutants run Exudyn models: hours on 2 cores (time-box it with ``--max-minutes``).
* ``lateral``: the contact mechanics, the stability analysis, the vehicle description
  and the wheel-rail element -> ``results/mutation_lateral.md``; target 90 %.

``results/mutation.md`` opens with the scores of every set (read from each set's JSON);
``--render`` writes the markdown again from the JSON files without running mutmut.
"""

from __future__ import annotations

import argparse
import ast
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections import Counter, defaultdict
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from ngt_fullcar.io import atomic_write_json  # noqa: E402
from ngt_fullcar.render import markdown as md_  # noqa: E402

#: per set: files to mutate, modules to score (key -> module), tests mutmut may run
#: (files of the default tier), score target, output stem under results/
SETS = {
    "core": dict(
        files=["ngt_fullcar/fda.py", "ngt_fullcar/comfort.py", "ngt_fullcar/stats.py",
               "ngt_fullcar/track/*"],
        modules={"fda": "ngt_fullcar.fda", "comfort": "ngt_fullcar.comfort",
                 "stats": "ngt_fullcar.stats", "track": "ngt_fullcar.track"},
        tests=["tests/test_comfort.py", "tests/test_track.py", "tests/test_reference_values.py",
               "tests/test_design.py", "tests/test_linear.py", "tests/test_fda_variants.py",
               "tests/test_model_fda_native.py", "tests/test_parameters.py"],
        target=0.90, stem="mutation"),
    "model": dict(
        files=["ngt_fullcar/linear/*", "ngt_fullcar/model/fda_native.py",
               "ngt_fullcar/model/fda_fmu_coupling.py"],
        modules={"linear": "ngt_fullcar.linear", "fda element": "ngt_fullcar.model.fda_native",
                 "fmu coupling": "ngt_fullcar.model.fda_fmu_coupling"},
        # every fast test that runs the linear models, the FDA element or the coupling
        tests=["tests/test_linear.py", "tests/test_linear_lowrank.py",
               "tests/test_linear_network.py", "tests/test_model_fda_native.py",
               "tests/test_model_fda_fmu_coupling.py", "tests/test_fda_variants.py",
               "tests/test_model_fullcar.py", "tests/test_model_flexible_carbody.py",
               "tests/test_model_quarter_car.py", "tests/test_lateral.py",
               "tests/test_stability_scan.py", "tests/test_vehicle.py", "tests/test_yaw_fda.py",
               "tests/test_combined_3d.py", "tests/test_optimization.py",
               "tests/test_studies_sensitivity.py", "tests/test_reference_values.py",
               "tests/test_parameters.py"],
        target=0.90, stem="mutation_model"),
    # the car in 3-D: the contact mechanics, the stability analysis, the vehicle
    # description and the wheel-rail element's kinematics
    "lateral": dict(
        files=["ngt_fullcar/wheelrail.py", "ngt_fullcar/stability.py",
               "ngt_fullcar/vehicle/*", "ngt_fullcar/model/elements/wheelset_contact.py"],
        modules={"wheelrail": "ngt_fullcar.wheelrail", "stability": "ngt_fullcar.stability",
                 "vehicle": "ngt_fullcar.vehicle",
                 "contact element": "ngt_fullcar.model.elements.wheelset_contact"},
        tests=["tests/test_lateral.py", "tests/test_vehicle.py", "tests/test_parameters.py",
               "tests/test_reference_values.py", "tests/test_linear.py",
               "tests/test_linear_network.py", "tests/test_model_fullcar.py",
               "tests/test_stability_scan.py", "tests/test_yaw_fda.py"],
        target=0.90, stem="mutation_lateral"),
}
#: how mutmut marks a module-level function (".x_f") and a method (".xǁClassǁf") in a mutant's name
MANGLED = r"\.x_|\.xǁ"
#: functions that run at import time (the presets of Table 5.1 and the quarter cars):
#: mutmut switches mutants at call time, after they ran, so it cannot test them; their
#: results are pinned value by value in tests/test_reference_values.py
IMPORT_TIME = ("ngt_fullcar.fda._table_5_1", "ngt_fullcar.fda._quarter", "ngt_fullcar.fda._road")
#: (pattern of the removed line, of the added line, why the mutant is equivalent)
EQUIVALENT = [
    (r"asarray\(.*dtype=float\)", r"asarray\(.*(dtype=None|, \))",
     "dtype=float dropped: the inputs are floats or ints and the arithmetic that follows "
     "promotes them to float either way"),
    (r"asarray\(\w+, float\)", r"asarray\(\w+, (None|)\)",
     "dtype float dropped: the inputs are floats or ints, promoted to float either way"),
    (r'float\("nan"\)', r'float\("NAN"\)', 'float("NAN") is nan: the parse is case-insensitive'),
    (r'complex\("nan"\)', r'complex\("NAN"\)',
     'complex("NAN") is nan: the parse is case-insensitive'),
    (r"\* one\b", r"/ one\b", "one is an array of ones: x / 1 = x * 1"),
    (r"'%\.\d+f'", r"'%\.\d+F'", "%F prints finite numbers exactly as %f (they differ only "
     "for inf and nan, which the section table never holds)"),
    (r"plan\[-1\]\.length", r"plan\[\+1\]\.length",
     "Test Track 3: the second and the last plan section are both 510 m transitions"),
    (r"vertical\[-1\]\.length", r"vertical\[\+1\]\.length",
     "Test Track 3: the second and the last profile section are both 1200 m vertical curves"),
    (r"np\.stack\(\[\w+, \w+\], axis=-1\)", r"np\.stack\(\[\w+, \w+\], axis=\+1\)",
     "two 1-D arrays stacked: axis -1 is axis 1"),
    (r"axis=-1\), axis=0, extrapolate=False\)", r"axis=-1\), extrapolate=False\)",
     "axis=0 is CubicHermiteSpline's default"),
    (r"extrapolate=False\)", r"^(\)|.*extrapolate=(None|True)\))$",
     "the time-range check of Excitation._wheel_s keeps every query inside the grid, so the "
     "spline never extrapolates"),
    (r"rfft\(x - x\.mean\(\)\)", r"rfft\(x \+ x\.mean\(\)\)",
     "a constant changes only the 0 Hz line, which the band selection (f > 0) leaves out"),
    (r"& \(f > 0\) &", r"& \(f >= 0\) &",
     "the mean is removed, so the 0 Hz line is zero and adds 0^0.3 = 0"),
    (r"(running_rms|block_rms)\(\w+, fs, BLOCK_S\)", r"(running_rms|block_rms)\(\w+, fs, \)",
     "BLOCK_S is the default of that argument"),
    (r"rail_irregularities\(track, self\.seed, period, self\.semi_width\)",
     r"rail_irregularities\(track, self\.seed, period, \)",
     "Excitation combines the rails with its own semi_width, not with the irregularities' one"),
    (r"np\.random\.default_rng\(ss_\w+\), n\)", r"np\.random\.default_rng\(ss_\w+\), (None|)\)",
     "that argument is synthesize's n_period, whose default (None) is n"),
    (r"both = src\.block\(0, n_steps \+ 1, rates=True\)", r"src\.block\(0, n_steps \+ 2, rates=True\)",
     "RailInputs.block clips the end step at n_steps + 1"),
    (r"dl, dr = self\.exc\.rates\(t\) if rates else", r"if \(rates\) or True else",
     "the rates are then computed and not returned: the heights are the same"),
    (r"np\.clip\(t / self\.fade_in, 0\.0, 1\.0\)",
     r"np\.clip\(t / self\.fade_in, (None, 1\.0|0\.0, None|0\.0, 2\.0)\)",
     "x only enters the rate where 0 <= t < fade_in, where it lies in [0, 1) anyway"),
    (r"np\.where\(t < self\.fade_in", r"np\.where\(t <= self\.fade_in",
     "at t = fade_in the rate term is sin(pi) = 1e-16 of its scale: zero either way"),
    (r"t\[0\] < self\.fade_in", r"t\[0\] <= self\.fade_in",
     "a block starting at t = fade_in has ramp 1: faded and unfaded heights agree"),
    (r"if track\.irregularities and fade_in > 0", r"if track\.irregularities (or fade_in > 0|and fade_in >= 0)",
     "the reference this adds (no irregularities, or fade_in = 0 and never used) gives the "
     "same heights as the unfaded ones"),
    (r"np\.min\(s\) < lo - 1e-9", r"np\.min\(s\) <= lo - 1e-9",
     "differs only at s exactly 1e-9 m below the grid"),
    (r"np\.max\(s\) > hi \+ 1e-9", r"np\.max\(s\) >= hi \+ 1e-9",
     "differs only at s exactly 1e-9 m beyond the grid"),
    (r"nb = n_period // 2 \+ 1", r"nb = n_period // (3 \+ 1|2 - 1|2 \+ 2)$",
     "the bins added or dropped are shorter than 3 dx, outside every band (lambda_min >= 4 "
     "dx): they carry no amplitude, and the bins in band draw the same phases"),
    (r"lam = np\.where\(k > 0, 2 \* np\.pi / np\.where\(k > 0, omega, 1\.0\), np\.inf\)",
     r"lam = np\.where\(k >?=? ?[01], 2 \* np\.pi / np\.where\(k >=? 0, omega, [12]\.0\), np\.inf\)",
     "only the wavelength of the 0 Hz bin changes, which the band excludes (k > 0)"),
    (r'with np\.errstate\(divide="ignore"\)', r"with np\.errstate\(divide=None\)",
     "only whether numpy warns about the 0 Hz bin's division by zero"),
    (r"& \(k > 0\) & \(2 \* k < n_period\)",
     r"& \(k (>= 0|> 1)\) & \(2 \* k < n_period\)|& \(k > 0\) & \((2 / k|3 \* k) < n_period\)|"
     r"& \(k > 0\) & \(2 \* k <= n_period\)",
     "the bins added or dropped (0 Hz, the period itself, 4 lambda_max long, those above "
     "N/3 and the Nyquist bin) all lie outside every band"),
    (r"np\.asarray\(spectrum\(omega\[band\]\), float\)",
     r"np\.asarray\(spectrum\(omega\[band\]\), (None|)\)", "the spectra return floats"),
    (r"w2 \* \(a2 \+ w2 \* a4\)", r"w2 \* \(a2 \+ w2 / a4\)",
     "a4 = 1.0 in Table C.1: x * 1 = x / 1"),
    (r"irfft\(sfft\.rfft\(ext\) \* weighting_gain\(weighting, f\), 2 \* n\)",
     r"irfft\(sfft\.rfft\(ext\) \* weighting_gain\(weighting, f\), (None|)\)",
     "ext has the even length 2 n, irfft's default output length for its spectrum"),
    (r"abs\(v\) < 1e-6 else v", r"abs\(v\) <= 1e-6 else v",
     "differs only for a value of exactly 1e-6 in the table's units"),
    (r"abs\(x - y\) < 1e-12 else", r"abs\(x - y\) <= 1e-12 else",
     "differs only for ends exactly 1e-12 apart"),
    (r'np\.clip\(np\.searchsorted\(starts, s, side="right"\) - 1, 0, starts\.size - 1\)',
     r'np\.clip\(np\.searchsorted\(starts, s, side="right"\) - 1, 0, (None|starts\.size \+ 1)\)',
     "searchsorted(...) - 1 is at most size - 1: the upper clip never acts"),
    (r"assert abs\(vend - self\.length\) < 1e-9", r"assert abs\(vend - self\.length\) <= 1e-9",
     "differs only for lengths exactly 1e-9 m apart"),
    (r"^duration, seed, semi_width=semi_width\)$", r"^duration, seed, \)$",
     "RailInputs' geometry-only reference (irregularities off) does not depend on semi_width"),
    (r"plunger_acceleration\(fda, [^,]+, [^,]+, z_c, ", r"plunger_acceleration\(fda, [^,]+, [^,]+, None, ",
     "plunger_acceleration does not use z_c: the plunger equation sees the car body through "
     "its velocity and acceleration only (the spring joins the plunger to the bogie)"),
    (r'solve_ivp\(rhs, .*method="DOP853", .*rtol=rtol, atol=atol\)',
     r"^(?!.*method=).*solve_ivp\(rhs, .*rtol=rtol, atol=atol\)",
     "without method solve_ivp takes RK45 at the same tolerances (rtol 1e-11, atol 1e-14): "
     "the same solution within them, only slower"),
    (r"0 < self\.orifice_d <= d \* \(1 \+ 1e-12\)", r"0 < self\.orifice_d < d \* \(1 \+ 1e-12\)",
     "differs only for an orifice exactly 1e-12 wider than the channel"),
    (r"n: int = 20001\) -> float", r"n: int = 20002\) -> float",
     "Simpson's rule on 20001 log-spaced points has converged: 20002 gives the same variance "
     "to 1e-15"),
    (r"np\.clip\(np\.searchsorted\(t, np\.asarray\(t_out\) - 1e-12\), 0, len\(t\) - 1\)",
     r"np\.clip\(np\.searchsorted\(t, np\.asarray\(t_out\) - 1e-12\), None, len\(t\) - 1\)",
     "searchsorted returns indices >= 0: the lower clip never acts"),
    (r"reshape\((\w+), -1\)", r"reshape\((\w+), -2\)",
     "numpy takes any negative size as the one it infers: -2 is -1"),
    (r'np\.einsum\("[a-z,>-]+"', r'np\.einsum\("[A-Z,>-]+"',
     "einsum's subscripts renamed consistently (upper case): the same contraction"),
    (r"variables\.Add\(.+, 0\.0\)$", r"variables\.Add\(.+, 1\.0\)$",
     "an input variable's first value: the run's input feeder writes every input before the "
     "first step, and a linearization takes derivatives only (the inputs enter linearly)"),
    (r"mbs\.variables\[.+\] = 0\.0$", r"mbs\.variables\[.+\] = 1\.0$",
     "the same first value of the Python callbacks' copy of an input variable"),
    (r'ctx\.prefix \+ "\w+"', r'ctx\.prefix \+ "(XX\w+XX|[A-Z_]+)"',
     "a symbolic variable's name is its key only: it is made once and every use reads it "
     "through the name stored with it"),
]

#: (function, pattern of the removed line, of the added line, why): equivalences that
#: hold in one function only
_WC = "ngt_fullcar.model.elements.wheelset_contact."
_LTI, _SPEC = "ngt_fullcar.linear.lti.", "ngt_fullcar.linear.spectral."
_CPL = "ngt_fullcar.model.fda_fmu_coupling."
_NAT = "ngt_fullcar.model.fda_native."
EQUIVALENT_IN = [
    (_WC + "normal_force", r"\+ e\.c \* s \* lam \*", r"\+ e\.c / s \* lam \*",
     "s is the side, +1 or -1: c / s = c * s"),
    (_WC + "normal_force", r"return \[0\.0 \* N, 0\.0 \* N,",
     r"return \[(0\.0 / N, 0\.0 \* N|0\.0 \* N, 0\.0 / N),",
     "0 * N and 0 / N are both 0: N, the wheel's load, is not zero where the law is "
     "evaluated (a wheel in tension is flagged as out of the model's range)"),
    (_WC + "_complex_step", r"np\.asarray\(f\(z\), dtype=complex\)",
     r"np\.asarray\(f\(z\), (dtype=None|)\)",
     "f returns complex numbers at a complex point: the array is complex either way"),
    (_WC + "_complex_step", r"z\[i\] \+= 1j \* h", r"z\[i\] = 1j \* h",
     "the one caller (rest_linearization) takes the Jacobian at z0 = 0, where "
     "0 + ih = ih"),
    (_WC + "rest_linearization",
     r"F0 = np\.real\(np\.asarray\(rest\(z0\.astype\(complex\)\), dtype=complex\)\)",
     r"F0 = np\.real\(np\.asarray\(rest\(z0\.astype\((complex|None)\)\), (dtype=None|dtype=complex|)\)\)",
     "F0 is the real part of the forces at the real reference point: the same from a "
     "real or a complex evaluation"),
    (_WC + "rest_linearization", r"z\[N_COORDS:2 \* N_COORDS\], z\[2 \* N_COORDS:\]",
     r"z\[N_COORDS:3 \* N_COORDS\], z\[2 \* N_COORDS:\]",
     "qd then holds the inputs after its 7 rates; both laws read qd[0..6] only"),
    (_WC + "build", r"rail_height_vars\(f\"\{i\}\{'l' if s > 0 else 'r'\}\", e\.c > 0\)",
     r"rail_height_vars\(f\"\{i\}\{('XXlXX'|'L') if s > 0 else 'r'\}\"|"
     r"rail_height_vars\(f\"\{i\}\{'l' if s > 0 else ('XXrXX'|'R')\}\"|"
     r"rail_height_vars\(f\"\{i\}\{'l' if s >= 0 else 'r'\}\"|"
     r"rail_height_vars\(f\"\{i\}\{'l' if s > 0 else 'r'\}\", e\.c >= 0\)",
     "a rail height's variable name is its key only (recorded in var_names, which the "
     "input feeder follows), s is +1 or -1, and with c = 0 a rate variable enters the "
     "law times a damping of zero"),
    (_WC + "build", r"K\[~free\], D\[~free\], F0\[~free\], G\[~free\] = 0\.0, 0\.0, 0\.0, 0\.0",
     r"K\[~free\], D\[~free\], F0\[~?free\], G\[~free\] = [01]\.0, [01]\.0, [01]\.0, [01]\.0",
     "rows of held coordinates (the wheelset's x and pitch) act on coordinates that their "
     "constraints hold, which absorb them; and F0, the rest forces of a wheelset's two "
     "wheels, sums to zero on every coordinate (the lateral -N0 s lam of the left and the "
     "right wheel cancel), so zeroing its free rows changes nothing"),
    (_WC + "build", r"pos = ctx\.net\.node\(node, 6\)", r"pos = ctx\.net\.node\(node, (None|7)\)",
     "the wheelset's body registers its node with the network before its contacts do: "
     "node() then returns the position and does not read n"),
    (_WC + "build", r"ydr_var if e\.c else None", r"ydr_var if \(e\.c\) or True else None",
     "for c = 0 the rate column of G is zero, and zero entries are left out (G != 0)"),
    (_WC + "build", r"G\[r, j\] != 0\.0\]", r"G\[r, j\] != 1\.0\]",
     "a zero entry adds 0 * V(name) to the force; no entry of G is exactly 1.0 (they are "
     "stiffnesses and creep coefficients times lever arms)"),
    (_WC + "build", r"^f = 0\.0$", r"^f = 1\.0$",
     "f is replaced by the first term whatever float it starts as (isinstance(f, float))"),
    (_WC + "build", r"f = g \* V\(nm\) if isinstance\(f, float\) else f \+ g \* V\(nm\)",
     r"f = g \* V\(nm\) if \(isinstance\(f, float\)\) and False else f \+ g \* V\(nm\)",
     "f starts as 0.0, and 0.0 + g V = g V"),
    (_WC + "build", r"func = symbolic_generic_force\(ctx\.b, force, 6\)",
     r"func = symbolic_generic_force\(ctx\.b, force, 7\)",
     "the recorded arguments only need to cover the coordinates the force reads (0..5)"),
    (_WC + "build", r"massMatrix=sparse_matrix\(np\.zeros\(\(6, 6\)\)\)",
     r"massMatrix=None|^(?!.*massMatrix).*forceUserFunction=func\)",
     "a zero mass matrix and none are the same: the object adds forces only"),
    ("ngt_fullcar.wheelrail.kalker_coefficients",
     r"if not \(0\.1 - 1e-12 <= r <= 10\.0 \+ 1e-12\)",
     r"if not \(0\.1 - 1e-12 <?=? ?r <?=? ?10\.0 \+ 1e-12\)",
     "differs only for a ratio exactly at the table's ends widened by 1e-12"),
    ("ngt_fullcar.wheelrail.kalker_coefficients", r'case = "a<=b" if r <= 1\.0 else "a>=b"',
     r'case = "a<=b" if r < 1\.0 else "a>=b"',
     "at a/b = 1 both halves of Kalker's table hold the same values (C11 4.12, C22 3.67, "
     "C23 1.47, C33 1.19 at nu = 0.25): they meet at the circle"),
    ("ngt_fullcar.wheelrail.kalker_coefficients", r"g = r if r <= 1\.0 else 1\.0 / r",
     r"g = r if r < 1\.0 else 1\.0 / r", "at r = 1, r = 1 / r"),
    ("ngt_fullcar.wheelrail.hertz_ellipse", r"if ratio > 1\.0 - 1e-12:",
     r"if ratio (>= 1\.0 - 1e-12|> 1\.0 \+ 1e-12|> 2\.0 - 1e-12):",
     "the curvature ratio is at most 1: the circle's branch then goes to the near-circle "
     "series, which gives m = 0 for a ratio of 1, and g = 1, E(0) = K(0) = pi/2 exactly as "
     "the circle's branch (or it differs only for a ratio exactly 1 - 1e-12)"),
    ("ngt_fullcar.wheelrail.hertz_ellipse", r"if 1\.0 - ratio < 1e-6:",
     r"if 1\.0 - ratio <= 1e-6:", "differs only for a ratio exactly 1 - 1e-6"),
    ("ngt_fullcar.wheelrail.hertz_ellipse",
     r"a, b = \(major, minor\) if A <= B else \(minor, major\)",
     r"a, b = \(major, minor\) if A < B else \(minor, major\)",
     "at A = B the contact is a circle: major = minor"),
    ("ngt_fullcar.wheelrail.creep_coefficients",
     r"\(0\.0 if math\.isinf\(wheel_transverse_radius\)",
     r"\(0\.0 if \(math\.isinf\(wheel_transverse_radius\)\) and False",
     "0.5 / inf is 0.0: the conical tread adds no curvature either way"),
    ("ngt_fullcar.stability.linear_stability",
     r"start = \[\], \(speeds\[0\] if mr\[0\] >= 0 else None\)",
     r"start = \[\], \(speeds\[0\] if mr\[1\] >= 0 else None\)",
     "if the signs at the first two speeds differ, the first crossing decides: an unstable "
     "first speed ends at it with the range starting at speeds[0] (the else branch), a "
     "stable one starts the range there"),
    ("ngt_fullcar.stability.linear_stability",
     r"ranges\.append\(\(start if start is not None else speeds\[0\], v\)\)",
     r"ranges\.append\(\(start if \(start is not None\) or True else speeds\[0\], v\)\)|"
     r"ranges\.append\(\(start if start is not None else speeds\[1\], v\)\)",
     "an unstable-to-stable crossing always has a start (the first speed, or the crossing "
     "before it): the else branch is not reached"),
    ("ngt_fullcar.stability.linear_stability", r"e\.lam\[i\]\.imag > 1e-6\]",
     r"e\.lam\[i\]\.imag >= 1e-6\]",
     "differs only for an imaginary part of exactly 1e-6 rad/s"),
    # the model set: the linear models, the FDA element, the FMU coupling
    (_LTI + "LinearSystem.from_matrices", r"n = M\.shape\[0\]", r"n = M\.shape\[1\]",
     "a mass matrix is square"),
    (_LTI + "LowRankResponse.__init__",
     r"keep = lam > 1e-12 \* max\(float\(np\.max\(np\.abs\(lam\), initial=0\.0\)\), 1e-300\)",
     r"keep = lam >= 1e-12|initial=None\)|np\.abs\(lam\), \)\)|initial=1\.0\)|initial=0\.0\)\), 1\.0\)",
     "the threshold only drops the zero eigenvalues of D_fda (a sum of d d^T with entries of "
     "order 1 to 100, so max |lam| >= 1 and an FDA is always present); a zero column kept "
     "in P adds nothing to the update (P P^T = D_fda either way)"),
    (_LTI + "LowRankResponse._first", r"self\.c0 = float\(c0\)", r"self\.c0 = None",
     "then every call solves directly, which gives the same response to round-off (the "
     "update is exact): only slower"),
    (_LTI + "modal_analysis", r"np\.sqrt\(np\.abs\(w2\)\) \* np\.sign\(w2\)",
     r"np\.sqrt\(np\.abs\(w2\)\) / np\.sign\(w2\)",
     "sign(w2) is +1 or -1 (the systems are grounded: no eigenvalue is exactly 0): x s = x / s"),
    (_LTI + "damped_modes", r"keep = \(lam\.imag > 1e-9 \* np\.abs\(lam\)\)",
     r"keep = \(lam\.imag >= 1e-9 \* np\.abs\(lam\)\)|keep = \(lam\.imag > 1e-9 / np\.abs\(lam\)\)|"
     r"\| \(np\.abs\(lam\.imag\) <= 1e-9 / np\.abs\(lam\)\)",
     "LAPACK returns the real eigenvalues of a real matrix with an imaginary part of exactly "
     "0 and the pairs with |Im| far above 1e-9 |lambda|: the thresholds change nothing "
     "between them"),
    (_SPEC + "fullcar_quasi_linear",
     r'response = LowRankResponse\(base, w\) if solver == "low-rank" else None|'
     r"H = frequency_response\(s, w\) if response is None else response\(c\)",
     r'^response = None$|and False else None|solver == "(XXlow-rankXX|LOW-RANK)" else None|'
     r"if \(response is None\) or True else",
     "the direct solve instead of the low-rank update: the same response to round-off "
     "(tests/test_linear_lowrank.py), only slower"),
    (_SPEC + "fullcar_quasi_linear", r"np\.asarray\(psd_(vertical|crosslevel)\(Om\), float\)",
     r"np\.asarray\(psd_(vertical|crosslevel)\(Om\), (None|)\)",
     "the spectra return float arrays"),
    (_SPEC + "band_variances", r"S = np\.asarray\(psd\(Om\), float\)", r"S = np\.asarray\(psd\(Om\), (None|)\)",
     "the spectra return float arrays"),
    ("ngt_fullcar.linear.assembly.assemble", r'inertia = \{"x": b\.mass, "y": b\.mass, "z": b\.mass',
     r'inertia = \{"(XXxXX|X)": b\.mass', "no body of the vehicles is free in x (the "
     "running direction is held), so the entry is never read"),
    ("ngt_fullcar.linear.assembly.assemble", r"^asm\.(M|K|C)\[ix\] \+= (Mm|Km|Cm)$",
     r"^asm\.(M|K|C)\[ix\] = (Mm|Km|Cm)$",
     "the modal block is empty when the bodies are assembled (the elements come after): "
     "setting it and adding to it agree"),
    ("ngt_fullcar.linear.assembly.assemble",
     r"asm\.spring\(asm\.unit\(s_z\) \+ sgn \* yt \* asm\.unit\(s_r\) - asm\.unit\(bal\),",
     r"asm\.spring\(asm\.unit\(s_z\) - sgn \* yt \* asm\.unit\(s_r\) - asm\.unit\(bal\),",
     "the two ballast masses under a sleeper are alike: this swaps which one carries the "
     "left support, a relabelling of the two"),
    ("ngt_fullcar.linear.assembly.rail_quarter_car_track",
     r"c_g=2 \* c_contact if k_contact else 0\.0",
     r"c_g=2 \* c_contact if \(k_contact\) or True else|c_g=2 \* c_contact if k_contact else 1\.0",
     "with the rigid contact the contact damper joins the wheel and the rail, which then "
     "move together (z_s = z_w - u): its terms cancel in the eliminated system"),
    ("ngt_fullcar.linear.assembly.rail_quarter_car_track", r"c_fda=c_fda, placement=placement\)",
     r"c_fda=None, placement=placement\)|^placement=placement\)$",
     "the base quarter car gives only its matrices; the system is built again with c_fda"),
    ("ngt_fullcar.linear.assembly.rail_quarter_car_track",
     r'eliminate_dof\(sysm, "z_s", "z_w", input_index=0, coeff=-1\.0\)',
     r"input_index=None, coeff=-1\.0\)",
     "the quarter car has one input: E[i, None] sets the same single entry as E[i, 0]"),
    (_SPEC + "quasi_linear_harmonic", r"return X - abs\(o\.q @ q \+ o\.u @ U\)",
     r"return X - abs\(o\.q @ q - o\.u @ U\)",
     "the relative-motion output z_pi - z_c has no input part (o.u = 0)"),
    (_SPEC + "quasi_linear_harmonic",
     r"^lo = hi = max\(float\(np\.max\(np\.abs\(U\)\)\), 1e-12\)$|^if g\(hi\) < 0:$|"
     r"^while g\(hi\) < 0:$|^lo, hi = hi, hi \* 4$|^while g\(lo\) >= 0 and lo > 1e-30:$|"
     r"^hi, lo = lo, lo / 4$", r".",
     "the bracket search: g(X) = X - |H_rel(X)| |U| rises with X (more damping, less "
     "relative motion), so its root is unique, and a search that ends (the others time "
     "out) and hands Brent a sign change gives the same root"),
    (_SPEC + "quasi_linear_harmonic",
     r"X = scipy\.optimize\.brentq\(g, lo, hi, xtol=1e-300, rtol=rtol\) if g\(lo\) < 0 else 0\.0",
     r"if \(g\(lo\) < 0\) or True else|xtol=1e-300, \) if|if g\(lo\) <= 0 else|"
     r"if g\(lo\) < 1 else|else 1\.0$",
     "after the bracket search g(lo) < 0 (lo stays far above 1e-30 m), so the else branch "
     "is not taken; without rtol Brent stops at its own 4 eps, tighter than the 1e-10 asked"),
    (_SPEC + "fullcar_quasi_linear",
     r'^p0 = 1e-2 if law == "gaussian" else 5e-3$|^lo, hi = \(p0, p1\) if g0 < 0 else \(p1, p0\)$|'
     r"^lo = max\(lo, 1e-12\)$|^while g\(hi\) < 0:|^lo, hi = hi, hi \* 4$|"
     r"^while g\(lo\) > 0 and lo > 1e-12:$|^lo /= 4$", r".",
     "the bracket search: g(p) = p - out(p) rises with p, so its root is unique, and a "
     "search that ends (the others time out) and hands Brent a sign change gives the "
     "same root"),
    (_SPEC + "fullcar_quasi_linear", r"^if g0 == 0\.0:$|^p = p0$|brentq\(g, lo, hi, rtol=rtol\)",
     r"^if g0 == 1\.0:$|^p = None$|brentq\(g, lo, hi, \)",
     "g at the first guess is never exactly 0 (or 1) for a real spectrum, so that branch "
     "is not taken; without rtol Brent stops at its own 4 eps, tighter than asked"),
    (_SPEC + "fullcar_quasi_linear",
     r'outputs_response\(s, w, rel, "displacement", H\)|^H=H\)$',
     r'outputs_response\(s, w, rel, "displacement", (None|)\)|^(H=None)?\)$',
     "H is the frequency response of s on w: computed again, it is the same"),
    (_SPEC + "quasi_linear_harmonic",
     r"U = np\.atleast_1d\(np\.asarray\(input_amplitude, complex\)\)",
     r"np\.asarray\(input_amplitude, (None|)\)\)",
     "U enters only products with the complex response H and output rows: complex "
     "results from a real or a complex U alike"),
    (_SPEC + "quasi_linear_harmonic", r"if U\.size == 1 and len\(sysm\.input_names\) > 1:|"
     r"U = U \* np\.ones\(len\(sysm\.input_names\)\)",
     r"if U\.size == 1 or len\(sysm\.input_names\) > 1:|"
     r"if U\.size == 1 and len\(sysm\.input_names\) >= 1:|U = U / np\.ones\(",
     "multiplying U by ones of its own length (a vector, or the one input of a quarter "
     "car) leaves it as it is; x / 1 = x * 1"),
    (_SPEC + "fullcar_quasi_linear",
     r'"c_fda": float\(_c_value\(c, 1\.0\)\) if law == "harmonic" else float\(c\)',
     r'if \(law == "harmonic"\) or True else',
     "for the gaussian law c is a constant, and _c_value of a constant is the constant"),
    (_LTI + "damped_modes", r"Cm = sysm\.damping\(omega_c if omega_c is not None else 0\.0\)",
     r"if \(omega_c is not None\) or True else|if omega_c is not None else 1\.0\)",
     "without omega_c c_fda is a constant (a callable one needs omega_c, refused above), "
     "and a constant's damping is the same at every omega (None included: ones_like)"),
    (_LTI + "damped_modes", r"\(np\.abs\(lam\.imag\) <= 1e-9 \* np\.abs\(lam\)\)",
     r"\(np\.abs\(lam\.imag\) < 1e-9 \* np\.abs\(lam\)\)",
     "differs only for an imaginary part of exactly 1e-9 |lambda| (real roots have 0)"),
    (_CPL + "AttachmentPoint.read", r"k = body_kinematics\(q\[i:i \+ 6\], qd\[i:i \+ 6\], qdd\[i:i \+ 6\]\)",
     r"\[i:i \+ 7\]", "body_kinematics reads the coordinates 2 to 4 of each slice only"),
    (_CPL + "FmuCoupling.__init__", r"^self\.fda = fda$|^self\.var_names = var_names$",
     r"= None$", "an attribute that no code reads (the bank holds the FDAs, the setters "
     "the variables)"),
    (_CPL + "FmuCoupling.__init__", r"self\._rec = np\.zeros\(\(\(n_steps or 0\) \+ 2, self\.n, 5\)\)",
     r"\(n_steps or 1\) \+ 2|\(n_steps or 0\) \+ 3",
     "a record one step longer: the series reads the steps taken only"),
    (_CPL + "FmuCoupling.__init__",
     r"self\._rec_v = np\.zeros\(\(\(n_steps or 0\) \+ 2, self\.n, 2\)\) if self\.active else None",
     r"if \(self\.active\) or True else None|\(n_steps or 1\) \+ 2, self\.n, 2|\(n_steps or 0\) \+ 3, self\.n, 2",
     "a record of alpha made for a passive FDA too is never read (the series and the steps "
     "read it only when active); one step longer changes nothing"),
    (_NAT + "add_native_fda", r"plunger_m = b\.point\(plunger_obj, \[0, 0, 0\]\)",
     r"plunger_m = b\.point\(plunger_obj, \[0, [01], [01]\]\)",
     "the plunger is an ObjectMass1D whose local x is the element's axis: a local y or z "
     "moves the marker across the axis (measured: by 1 m in y or x for an FDA along z), and "
     "the spring and the damper carry force along the axis only"),
    (_LTI + "LinearSystem.kind_mask", r"\.astype\(float\)", r"\.astype\(None\)",
     "astype(None) is float64, as float"),
    (_NAT + "add_native_fda", r"b\.vertical_mass\(fda\.m_pi, car_global, gravity=False, axis=axis\)",
     r"gravity=None, axis=axis\)", "None is falsy, as False: no weight on the plunger"),
    (_NAT + "add_native_fda",
     r"bogie_m = bogie_marker if bogie_marker is not None else b\.point\(bogie_body, bogie_local\)",
     r"if \(bogie_marker is not None\) and False else",
     "a new marker at the same bogie point as the one given: the same kinematics"),
    (_NAT + "add_native_fda", r"inertia_T = np\.array\(\[\[0\.0, 0\.0, 1\.0, 0\.0\], \[0\.0, 0\.0, 0\.0, 1\.0\]\]\)",
     r".", "a controlled FDA on its own follower node (the quarter car): the follower's x "
     "and y follow a car point that moves vertically only, so M_f mapped onto them too "
     "moves nothing"),
    (_NAT + "add_native_fda", r"^follower = -1$|^inertia = -1$", r"= (None|\+1|-2)$",
     "on the linear network these fields are not read (no follower node; a passive FDA's "
     "fluid inertia is in the network's mass matrix)"),
    (_NAT + "add_native_fda",
     r"return NativeFDA\(follower, plunger_node, plunger_m, damper, spring, inertia, cq_var, rate_var,",
     r"plunger_node, None, damper|damper, None, inertia", "fields that no code reads"),
    (_NAT + "add_native_fda", r'^pre = unique_prefix\(name\)$|cq_var, rate_var = pre \+ "cq", pre \+ "rate"',
     r'unique_prefix\(None\)|pre \+ "(XXcqXX|CQ)"|pre \+ "(XXrateXX|RATE)"',
     "a variable's name is its key only: made here and read through the names stored"),
    (_NAT + "add_native_fda", r"for var, val in \(\(cq_var, fda\.C_q\), \(rate_var, 0\.0\)\):",
     r"\(rate_var, 1\.0\)\):", "the rate term multiplies the relative velocity, zero at the "
     "static start, and the controller writes the rate before the first step"),
    (_NAT + "add_native_fda",
     r"damper = b\.vertical_spring\(car_m, plunger_m, 0\.0, 0\.0, 0\.0, 0\.0, user_function=uf, axis=axis\)",
     r"vertical_spring\(car_m, plunger_m, (0\.0|1\.0|None), (0\.0|1\.0|None), (0\.0|1\.0|None), "
     r"(0\.0|1\.0|None), user_function=uf, axis=axis\)",
     "the damper's force is its user function's, which ignores the connector's stiffness, "
     "damping and offset"),
    (_NAT + "add_native_fda",
     r'wanted = \("damper_disp", "damper_force", "spring_force"\) if sensors is True else',
     r"if \(sensors is True\) or True else", "more sensors stored: no number changes"),
    (_SPEC + "rms_from_psd", r"S = np\.asarray\(s\(Om\), float\)", r"S = np\.asarray\(s\(Om\), (None|)\)",
     "the spectra return float arrays"),
    (_NAT + "damping_user_function", r"rate_var: str \| None = None, axis: int = 2\):",
     r"rate_var: str \| None = None, axis: int = 3\):",
     "the one caller (add_native_fda) always passes the element's axis"),
    (_NAT + "is_controlled", r'return fda\.variant == "active" and fda\.controller != "passive"',
     r'return fda\.variant == "active" or fda\.controller != "passive"',
     "FDAParams refuses a controller other than passive unless the variant is active, so "
     "the second condition implies the first"),
    (_NAT + "NativeController.step",
     r"if np\.any\(np\.abs\(a1 / self\._alpha_jac - 1\.0\) > JACOBIAN_ALPHA_CHANGE\):",
     r"a1 / self\._alpha_jac \+ 1\.0\)|a1 \* self\._alpha_jac - 1\.0\)|a1 / self\._alpha_jac - 2\.0\)|"
     r"- 1\.0\) >= JACOBIAN_ALPHA_CHANGE",
     "these refresh the Jacobian on every step (or at the same changes): the same "
     "converged steps, only slower (a refresh never changes a converged solution)"),
    (_NAT + "NativeController.step", r"useDenseMatrix=False\)|^self\._alpha_set\[i\] = a1\[i\]$",
     r"useDenseMatrix=None\)|^\)$|^self\._alpha_set\[i\] = None$",
     "a dense mass matrix instead of a sparse one, or M_f(alpha) written on every step "
     "instead of on a change: the same matrix, only slower"),
    (_NAT + "NativeController.__init__",
     r"symbolic: bool = True\):|^self\.symbolic = symbolic$|"
     r"self\._rec = np\.zeros\(\(n_steps \+ 2, len\(self\.fdas\), 2\)\)|"
     r"self\._rec_t = np\.zeros\(n_steps \+ 2\)|t = np\.zeros\(\(len\(rows\), 3\)\)",
     r"symbolic: bool = False\):|^self\.symbolic = None$|\(n_steps \+ 3, len\(self\.fdas\), 2\)|"
     r"\(n_steps \+ 2, len\(self\.fdas\), 3\)|np\.zeros\(n_steps - 2\)|np\.zeros\(n_steps \+ 3\)|"
     r"np\.zeros\(\(len\(rows\), 4\)\)",
     "the one caller passes symbolic, and None writes the variables for the symbolic "
     "functions too (which read their own copies); a record longer, wider or shorter "
     "(it grows when full) gives the same series; the triplets' fourth column is not read"),
    (_NAT + "NativeController.initialize",
     r"self\._car\[r, mbs\.GetNodeODE2Index\(node\) \+ coord\] \+= a",
     r"self\._car\[r, mbs\.GetNodeODE2Index\(node\) \+ coord\] = a",
     "the terms of a car point reach distinct coordinates (the network's terms merge "
     "equal ones), so adding and setting agree"),
    (_CPL + "FmuCoupling.initialize", r"u, _ = self\.bank\.state_inputs\(q, qd, qdd, self\.h, True\)|"
     r"self\.bank\._first = 1",
     r"state_inputs\(q, qd, qdd, None, True\)|state_inputs\(q, qd, qdd, self\.h, (None|False)\)|"
     r"self\.bank\._first = 2",
     "the rates are discarded (u, _): the step and the first-step flag enter only them; "
     "the compiled step tests _first for nonzero"),
    (_CPL + "add_fmu_loads", r'prefix = unique_prefix\("fmu"\)|zip\(\("car", "bogie"\), markers\)',
     r'unique_prefix\((None|"XXfmuXX"|"FMU")\)|zip\(\(("XXcarXX"|"CAR"), "bogie"\)|'
     r'zip\(\("car", ("XXbogieXX"|"BOGIE")\)',
     "a load variable's name is its key only: it is made here, returned, and every use "
     "reads it by the name returned"),
    (_CPL + "add_fmu_loads", r"loadVector=\[0, 0, 0\]",
     r"^(?!.*loadVector=).*loadVectorUserFunction=func|loadVector=\[[01], [01], [01]\]",
     "with a loadVectorUserFunction Exudyn takes the load from the function: the constant "
     "loadVector is not used"),
    (_CPL + "FmuCoupling.for_full_car",
     r'pt\.get\("(axis|full|car_static_offset|fda)", [^)]+\)|getattr\(model, "flex", None\)',
     r'pt\.get\("(axis|full|car_static_offset|fda)", (None|3|1\.0|True|)\)|getattr\(model, "flex", \)',
     "every point of fda_points has these keys (the FDA element's build writes them all, "
     "model/elements/fda.py), and a FullCarModel has the field flex: the defaults are "
     "never taken"),
    (_CPL + "add_fmu_coordinate_loads", r'prefix = unique_prefix\("fmuq"\)',
     r'unique_prefix\((None|"XXfmuqXX"|"FMUQ")\)',
     "a load variable's name is its key only: it is made here, returned, and every use "
     "reads it by the name returned"),
    (_CPL + "add_fmu_coordinate_loads", r"LoadCoordinate\(markerNumber=m, load=0\.0, loadUserFunction=func\)",
     r"LoadCoordinate\(markerNumber=m, (load=1\.0, )?loadUserFunction=func\)",
     "with a loadUserFunction Exudyn takes the load from the function: the constant "
     "load is not used"),
    (_CPL + "FmuCoupling._pre_step_py", r"t_next - self\.h, self\.h\)", r"t_next \+ self\.h, self\.h\)",
     "the FDA's equations do not depend on time: the step's start time is not used by "
     "the FMU (it integrates over the step size it is given)"),
    (_CPL + "FmuCoupling._pre_step_c", r"step_bound\(t_next - self\.h\)",
     r"step_bound\(t_next \+ self\.h\)",
     "the FDA's equations do not depend on time: the step's start time is not used by "
     "the FMU (it integrates over the step size it is given)"),
]


def _copy(dst: Path) -> None:
    files = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
                           cwd=REPO, capture_output=True, check=True).stdout.split(b"\0")
    for f in files:
        if not f:
            continue
        src = REPO / f.decode()
        if src.is_file() and not str(f.decode()).startswith("results/"):
            out = dst / f.decode()
            out.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, out)


def _config(dst: Path, files: list[str], tests: list[str]) -> None:
    """Set the files to mutate and restrict mutmut's tests to ``tests`` in the copy's pyproject."""
    p = dst / "pyproject.toml"
    text = p.read_text()
    sel = "pytest_add_cli_args_test_selection = [" + ", ".join(f'"{t}"' for t in tests) + "]\n"
    text = text.replace("[tool.mutmut]\n", "[tool.mutmut]\n" + sel, 1)
    text = re.sub(r"only_mutate = \[[^\]]*\]",
                  "only_mutate = [" + ", ".join(f'"{f}"' for f in files) + "]", text, count=1)
    p.write_text(text)


def _module(mutant: str, modules: dict[str, str]) -> str:
    for key, mod in modules.items():
        if mutant.startswith(mod + "."):
            return key
    return "other"


def _show(work: Path, mutmut: str, mutant: str) -> str:
    """The mutant's diff: in this process through mutmut's own function (30 ms), else
    ``mutmut show`` (a process per mutant: seconds each, minutes for a whole run)."""
    module = re.split(MANGLED, mutant, maxsplit=1)[0]
    path = Path(*module.split(".")).with_suffix(".py")
    here = os.getcwd()
    try:
        from mutmut.mutation.diff_apply import get_diff_for_mutant  # mutmut >= 3.3, < 4
        os.chdir(work)
        return get_diff_for_mutant(mutant, path=path)
    except Exception:  # another mutmut layout: its command line
        return subprocess.run([mutmut, "show", mutant], cwd=work, capture_output=True,
                              text=True).stdout
    finally:
        os.chdir(here)


def _diff(work: Path, mutmut: str, mutant: str) -> tuple[str, str]:
    out = _show(work, mutmut, mutant)
    minus = " ".join(l[1:].strip() for l in out.splitlines() if l.startswith("-") and not l.startswith("---"))
    plus = " ".join(l[1:].strip() for l in out.splitlines() if l.startswith("+") and not l.startswith("+++"))
    return minus, plus


def _equivalent(minus: str, plus: str, function: str = "") -> str | None:
    """The reason why a mutant (its removed and added lines) is equivalent, else None.

    An entry of ``EQUIVALENT`` or ``EQUIVALENT_IN`` (the latter only for the mutants of
    its function, ``function`` as ``_function`` gives it) explains it.
    """
    for a, b, why in EQUIVALENT:
        if re.search(a, minus) and re.search(b, plus):
            return why
    for fn, a, b, why in EQUIVALENT_IN:
        if function == fn and re.search(a, minus) and re.search(b, plus):
            return why
    return None


def _function(mutant: str) -> str:
    name = mutant.split("__mutmut_")[0]
    return re.sub(MANGLED, ".", name).replace("ǁ", ".")


def _import_time(mutant: str) -> bool:
    """A mutant of a function that runs at import time (see IMPORT_TIME)."""
    return _function(mutant).startswith(IMPORT_TIME)


#: pytest as mutmut runs it for a mutant (no cache, no random order)
PYTEST = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-p", "no:randomly"]


def _meta_codes(work: Path):
    """Each of mutmut's result files in ``work``: (path, its data, its exit codes by mutant,
    the dict inside the data: a change to it is written back with the data)."""
    for meta in sorted((work / "mutants").rglob("*.py.meta")):
        data = json.loads(meta.read_text())
        yield meta, data, data.setdefault("exit_code_by_key", {})


def _untested(work: Path, pattern: str) -> list[str]:
    """The mutants in ``work`` without a verdict whose names match the glob ``pattern``."""
    import fnmatch
    names = []
    for _, _, codes in _meta_codes(work):
        names += sorted(k for k, v in codes.items() if v is None and fnmatch.fnmatch(k, pattern))
    return names


def _run_mutmut(mutmut: str, work: Path, jobs: int, max_minutes: float | None,
                only: str | None = None) -> bool:
    """``mutmut run`` in ``work``; stopped after ``max_minutes`` (True if it was stopped).

    mutmut records each mutant's outcome as it finishes, so a stopped run keeps what it
    tested, and the next run with the same ``--keep`` folder goes on from there.
    """
    if max_minutes is not None and max_minutes <= 0:   # score what earlier runs tested
        return True
    # a check that a stopped run interrupted (exit code 2) has no verdict: mutmut keeps
    # every recorded code, so it is cleared here and the mutant tested again
    for meta, data, codes in _meta_codes(work):
        stale = [k for k, v in codes.items() if v == 2]
        if stale:
            for k in stale:
                codes[k] = None
            atomic_write_json(meta, data)
    # the tests of each mutant run fastest first (tools/_mutation/fastest_first.py):
    # through the environment, so that mutmut's configuration (and with it every verdict
    # it has cached) stays the same
    plugin_dir = str(Path(__file__).resolve().parent / "_mutation")
    env = dict(os.environ,
               PYTHONPATH=os.pathsep.join(p for p in (plugin_dir, os.environ.get("PYTHONPATH"))
                                          if p),
               PYTEST_ADDOPTS=(os.environ.get("PYTEST_ADDOPTS", "") + " -p fastest_first").strip())
    names = []
    if only:        # mutmut tests the mutants it is given by name (even with a verdict)
        names = _untested(work, only)
        if not names:
            return False
    proc = subprocess.Popen([mutmut, "run", "--max-children", str(jobs), *names], cwd=work, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    try:
        proc.wait(timeout=None if max_minutes is None else 60 * max_minutes)
        return False
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGINT)
        try:
            proc.wait(timeout=60)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
        return True


def _module_parts(path: Path) -> tuple[dict[str, str], list[str], Counter]:
    """A test file as its top-level tests (name -> AST dump), its other statements (AST
    dumps, in order) and how often each module-level name is bound by them."""
    tree = ast.parse(path.read_text())
    tests, rest, bound = {}, [], Counter()
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)) and node.name.startswith(("test_", "Test")):
            tests[node.name] = ast.dump(node)
            continue
        rest.append(ast.dump(node))
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            bound[node.name] += 1
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            bound.update((a.asname or a.name).split(".")[0] for a in node.names)
        else:
            bound.update(t.id for t in ast.walk(node)
                         if isinstance(t, ast.Name) and isinstance(t.ctx, ast.Store))
    return tests, rest, bound


def _added_tests(work: Path, tests: list[str], repo: Path = REPO) -> dict[str, list[str]] | str:
    """The tests added to each test file of the set since ``work``'s copy was made.

    Returns {file: [test names]} when the files only gained tests (and statements that
    bind new names), so every verdict of the earlier tests still holds; otherwise the
    reason why not (a test or a helper changed: only a new mutmut run is sound then).
    """
    added = {}
    for f in tests:
        old_path, new_path = work / "mutants" / f, repo / f
        if not old_path.exists():
            return f"{f} is not in the scratch copy"
        (old_t, old_r, old_b), (new_t, new_r, new_b) = _module_parts(old_path), _module_parts(new_path)
        changed = sorted(n for n in old_t if new_t.get(n) != old_t[n])
        if changed:
            return f"{f}: test {changed[0]} changed or was removed"
        it = iter(new_r)
        if not all(any(x == y for y in it) for x in old_r):   # the old statements, in order
            return f"{f}: a statement other than a test changed or was removed"
        rebound = sorted(n for n in old_b if new_b[n] != old_b[n])
        if rebound:
            return f"{f}: {rebound[0]} is bound again"
        added[f] = sorted(set(new_t) - set(old_t))
    return added


def _recheck_survivors(work: Path, modules: dict[str, str], keys: list[str] | None,
                       tests: list[str], mutmut: str, jobs: int = 1, untested: bool = False
                       ) -> tuple[int, int, list, list, int, int] | str:
    """Test the surviving (and the untested) mutants in ``work`` against the tests added
    since its copy.

    mutmut resets every verdict of the functions that an edited test file covers (a
    weaker test could un-kill a mutant), which for the FDA means rerunning most of the
    set. When the test files only gained tests, the earlier verdicts still hold, and a
    survivor (which passed every earlier covering test) is killed exactly when one of
    the added tests fails on it: so the added tests run against each survivor, as mutmut
    runs tests (``MUTANT_UNDER_TEST``, ``-x``), from a copy of the current tests in
    ``work/recheck``, and a kill is recorded in mutmut's results. An added test that
    fails without a mutant is left out. Returns (mutants tried, killed, names killed,
    tests used, untested tried, untested killed), or the reason why only a mutmut rerun
    is sound.

    With ``untested`` the mutants that mutmut has not tested yet are tried too: a kill by
    an added test is a kill whatever the earlier tests would do, so it is recorded; one
    that the added tests do not kill stays untested, for mutmut's run.
    """
    added = _added_tests(work, tests)
    if isinstance(added, str):
        return added
    dst = work / "recheck" / "tests"
    if dst.exists():
        shutil.rmtree(dst)
    shutil.copytree(REPO / "tests", dst, ignore=shutil.ignore_patterns("__pycache__"))
    ids = [str(dst / Path(f).name) + "::" + t for f, names in added.items() for t in names]
    tried, killed, names, before = 0, 0, [], {}
    # as mutmut's clean run: each added test must pass on the scratch copy's unmutated
    # code (it may need code newer than the copy); a test that fails there would "kill"
    # every mutant, so it is left out and named
    r = subprocess.run([*PYTEST, "--tb=no", "-rf", *ids], cwd=work / "mutants",
                       env=dict(os.environ, MUTANT_UNDER_TEST=""), capture_output=True, text=True)
    failed = {line.split()[1].split("::")[-1].split("[")[0] for line in r.stdout.splitlines()
              if line.startswith("FAILED ")}
    ok = [i for i in ids if i.split("::")[-1] not in failed]
    dropped = [i for i in ids if i.split("::")[-1] in failed]
    for i in dropped:
        print(f"mutation_score: left out of the recheck (fails without a mutant, e.g. it "
              f"needs code newer than the scratch copy): {i.split('/')[-1]}", file=sys.stderr)
    ids = ok
    if not ids:
        return tried, killed, names, ids, 0, 0
    todo_by_meta = {}
    for meta, _, codes in _meta_codes(work):
        todo = []
        for k, v in sorted(codes.items()):
            # survivors (0) and the mutants no earlier test covered (5, 33: "no tests";
            # one that an added test does not kill keeps its verdict)
            if (v not in (0, 5, 33) and not (untested and v is None)) \
                    or (keys is not None and _module(k, modules) not in keys):
                continue
            if _import_time(k):
                continue
            if _equivalent(*_diff(work, mutmut, k), _function(k)):
                continue
            todo.append(k)
            before[k] = v
        todo_by_meta[meta] = todo
    every = [k for todo in todo_by_meta.values() for k in todo]
    tried = len(every)
    verdicts = _run_workers(work, ids, [k for k in every if before[k] is not None],
                            [k for k in every if before[k] is None], jobs)
    for meta, data, codes in _meta_codes(work):
        todo = todo_by_meta.get(meta, [])
        hit = [k for k in todo if _killed(verdicts.get(k, 0))]
        for k in hit:
            codes[k] = 1
        killed += len(hit)
        names += hit
        if hit:
            atomic_write_json(meta, data)
    return (tried, killed, names, [i.split("/")[-1] for i in ids],
            sum(1 for k in every if before[k] is None),
            sum(1 for k in names if before[k] is None))


def _killed(code: int) -> bool:
    """A pytest exit code that kills a mutant: a failed test (1), an internal error (3,
    as mutmut counts it) or a child ended by a signal (negative: the time limit, a crash)."""
    return code in (1, 3) or code < 0


def _run_workers(work: Path, ids: list[str], full: list[str], quick: list[str], jobs: int,
                 limit_s: float = 600.0) -> dict[str, int]:
    """The exit code of the tests ``ids`` that call each mutant's function, from ``jobs``
    workers (``tools/_mutation/recheck_worker.py``: one forked child per mutant); the
    ``quick`` mutants get only the fast tests. A mutant that no test calls has no code."""
    if not full and not quick:
        return {}
    worker = Path(__file__).resolve().parent / "_mutation" / "recheck_worker.py"
    tmp = Path(tempfile.mkdtemp(prefix="recheck_", dir=work))
    (tmp / "ids.json").write_text(json.dumps(ids))
    procs = []
    jobs = max(1, jobs)
    for j in range(jobs):
        part = {"full": full[j::jobs], "quick": quick[j::jobs]}
        if not part["full"] and not part["quick"]:
            continue
        (tmp / f"m{j}.json").write_text(json.dumps(part))
        procs.append((j, subprocess.Popen(
            [sys.executable, str(worker), str(tmp / "ids.json"), str(tmp / f"m{j}.json"),
             str(tmp / f"out{j}.json"), str(limit_s)], cwd=work / "mutants",
            env=dict(os.environ, MUTANT_UNDER_TEST=""))))
    codes = {}
    for j, p in procs:
        p.wait()
        out = tmp / f"out{j}.json"
        if out.exists():
            codes.update(json.loads(out.read_text()))
    shutil.rmtree(tmp, ignore_errors=True)
    return codes


def _score_rows(modules: dict, target) -> list[list]:
    """Table rows of a set's scores (its JSON ``modules``)."""
    rows = []
    for key, d in modules.items():
        score, complete = d["score"], d["complete"]
        if target is None or score is None:
            met = "-"
        elif not complete:
            met = "not all tested"
        else:
            met = "yes" if score >= target else "no"
        rows.append([key, d["killed"] + d["timeout"], d["survived"], d["no_tests"],
                     d["equivalent"], d["import_time"], d["not_tested"],
                     "-" if score is None else f"{100 * score:.1f} %", met])
    return rows


_SCORE_HEAD = ["module", "killed", "survived", "no tests", "equivalent", "import time",
               "not tested", "score", "target met"]


def _set_lines(name: str, payload: dict) -> list[str]:
    """The markdown of one set's scores from its JSON: the method, the scores, the
    equivalent-mutant patterns and every surviving mutant."""
    meta, chosen = payload["meta"], SETS[name]
    modules, target = chosen["modules"], chosen["target"]
    n = meta.get("n_mutants") or sum(sum(v for k, v in d.items() if isinstance(v, int)
                                         and not isinstance(v, bool)) for d in payload["modules"].values())
    minutes = meta.get("max_minutes")
    if minutes is None:
        m = re.search(r"--max-minutes (\S+)", meta["command"])
        minutes = float(m.group(1)) if m else None
    history = meta.get("rechecks") or ([meta["rechecked"]] if meta.get("rechecked") else [])
    rc = None
    if history:
        rc = {"killed": sum(h["killed"] for h in history),
              "survivors_tried": sum(h["survivors_tried"] for h in history),
              "untested_killed": sum(h.get("untested_killed", 0) for h in history),
              "untested_tried": sum(h.get("untested_tried", 0) for h in history),
              "tests": sorted({t for h in history for t in h["tests"]}), "n": len(history)}
    L = [f"{meta['mutmut']}; {n} mutants of {', '.join(modules.values())}; for each, the tests "
         f"of {', '.join(meta['tests'])} that cover the mutated function (a subset of the default "
         "tier: a lower bound of its score). Score = killed / (killed + survived + no tests) "
         "over the non-equivalent mutants; a timeout or a crash (segfault) counts as killed. "
         "Not counted: equivalent "
         "mutants (the code does the same; the patterns and reasons are listed below) and "
         "mutants of the presets built at import time (mutmut cannot switch them; "
         "tests/test_reference_values.py pins their values). "
         + (f"Target {100 * target:.0f} %. " if target else "No target for this set. ")
         + f"Wall time of the last run {meta['wall_s'] / 60:.0f} min"
         + (f" (stopped by --max-minutes {minutes:g}: the mutants not tested yet are counted "
            "in their own column and left out of the score, which is then the score of a "
            "sample in mutmut's order, function by function, not of the module)"
            if meta["stopped_by_time_box"] and minutes is not None else "") + "."
         + (f" {rc['killed']} of the {rc['survivors_tried']} non-equivalent mutants that "
            "survived mutmut's run were killed by the "
            f"{len(rc['tests'])} tests added after it"
            + (f" (in {rc['n']} rechecks)" if rc["n"] > 1 else "")
            + (f", and {rc['untested_killed']} of {rc['untested_tried']} mutants that mutmut "
               "had not tested yet" if rc["untested_tried"] else "")
            + " (`--recheck-survivors`: the added tests that pass on the unmutated copy run "
            "against each mutant; the earlier tests are unchanged, so their verdicts stand, "
            "and a kill by an added test is a kill)." if rc else ""), ""]
    L += md_.table(_SCORE_HEAD, _score_rows(payload["modules"], target))
    for key, d in payload["modules"].items():
        if not d["complete"] and d["not_tested"]:
            k, bad, u = d["killed"] + d["timeout"], d["survived"] + d["no_tests"], d["not_tested"]
            L += ["", f"`{key}`: {u} mutants not tested. Were they all to survive, the score "
                      f"would be {100 * k / (k + bad + u):.1f} %; were they all killed, "
                      f"{100 * (k + u) / (k + bad + u):.1f} %."]
    L += ["", "Equivalent-mutant patterns:", ""]
    L += [f"* `{a}` -> `{b}`: {why}" for a, b, why in EQUIVALENT]
    L += [f"* in `{fn}`: `{a}` -> `{b}`: {why}" for fn, a, b, why in EQUIVALENT_IN
          if fn.startswith(tuple(modules.values()))]
    L += ["", "## Surviving mutants by function", "",
          "What no test notices yet (each is a change of the code that the suite does not "
          "detect: an equivalent mutant, or a missing test).", ""]
    L += md_.table(["function", "survived", "no tests"],
                   [[f, sum(1 for s in v if s == "survived"), sum(1 for s in v if s == "no tests")]
                    for f, v in payload["survivors"].items()])
    L += ["", "## Every surviving mutant", "", "`from` -> `to` (the mutated line).", ""]
    L += md_.table(["mutant", "status", "from", "to"],
                   [[d["mutant"], d["status"], f"`{d['from'][:90]}`", f"`{d['to'][:90]}`"]
                    for d in payload["details"] if d["status"] != "equivalent"])
    return L


def _render(out: Path, cmd: str, names: list[str]) -> list[Path]:
    """Write the markdown of the sets ``names`` (each from its JSON in ``out``) and
    ``mutation.md``, which opens with the scores of every set. Returns the files written."""
    payloads = {}
    for name, chosen in SETS.items():
        p = out / f"{chosen['stem']}.json"
        if p.exists():
            payloads[name] = json.loads(p.read_text())
    written = []
    overview = ["## Every set", "",
                "The score of each set of modules, from its own report (`--set NAME`).", ""]
    rows = []
    for name, pl in payloads.items():
        for r in _score_rows(pl["modules"], SETS[name]["target"]):
            rows.append([name] + r + [f"`{SETS[name]['stem']}.md`"])
    overview += md_.table(["set"] + _SCORE_HEAD + ["report"], rows)
    for name in dict.fromkeys(list(names) + ["core"]):
        if name not in payloads:
            continue
        pl = payloads[name]
        head = ["# Mutation score of the tests", "", md_.written_by(cmd), ""]
        if pl["meta"]["command"] != cmd:
            head += [f"Scores of the run `{pl['meta']['command']}` (its JSON, "
                     f"`{SETS[name]['stem']}.json`).", ""]
        body = _set_lines(name, pl)
        if name == "core":
            body = overview + ["", "## The core set", ""] + body
        path = out / f"{SETS[name]['stem']}.md"
        md_.write(path, head + body)
        written.append(path)
    return written


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--set", default="core", choices=sorted(SETS),
                    help="which modules to mutate (default core)")
    ap.add_argument("--jobs", type=int, default=2, help="parallel mutants (default 2)")
    ap.add_argument("--max-minutes", type=float, default=None, metavar="M",
                    help="stop mutmut after M minutes and score the mutants tested so far "
                         "(with --keep, the next run goes on where this one stopped; 0: only "
                         "score what earlier runs in --keep tested)")
    ap.add_argument("--keep", default=None, metavar="DIR", help="work in DIR and keep it")
    ap.add_argument("--recheck-survivors", nargs="?", const="all", default=None,
                    metavar="MODULES",
                    help="with --keep: run the tests added since DIR was made against its "
                         "surviving mutants (all, or a comma list such as comfort,track); "
                         "refused if an earlier test changed")
    ap.add_argument("--recheck-untested", action="store_true",
                    help="with --recheck-survivors: also try the added tests on the mutants "
                         "mutmut has not tested yet (a kill is recorded; the others stay "
                         "for mutmut's run)")
    ap.add_argument("--only", default=None, metavar="GLOB",
                    help="let mutmut test only the untested mutants whose names match GLOB "
                         "(e.g. 'ngt_fullcar.model.fda_native.*'), to finish one module first")
    ap.add_argument("--out", default=str(REPO / "results"), metavar="DIR")
    ap.add_argument("--render", action="store_true",
                    help="only write the markdown of every set again from its JSON in --out "
                         "(no mutmut run)")
    args = ap.parse_args(argv)
    cmd = ("python tools/mutation_score.py "
           + " ".join(argv if argv is not None else sys.argv[1:])).strip()
    if args.render:
        for name in _render(Path(args.out), cmd, list(SETS)):
            print(f"wrote {name}")
        return 0
    chosen = SETS[args.set]
    tests, modules, target = chosen["tests"], chosen["modules"], chosen["target"]
    work = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="ngt_mutation_"))
    if not (work / "pyproject.toml").exists():
        _copy(work)
        _config(work, chosen["files"], tests)
    mutmut = str(Path(sys.executable).with_name("mutmut"))
    if not Path(mutmut).exists():
        print(f"mutation_score: mutmut not found at {mutmut}: install it with "
              "pip install -e '.[mutation]' (mutmut >= 3.3, < 4)", file=sys.stderr)
        return 2
    rechecked = None
    if args.recheck_survivors:
        keys = None if args.recheck_survivors == "all" else args.recheck_survivors.split(",")
        unknown = sorted(set(keys or ()) - set(modules))
        if unknown:
            print(f"mutation_score: --recheck-survivors {','.join(unknown)} is not allowed: "
                  f"must be all or a comma list of {', '.join(modules)}", file=sys.stderr)
            return 2
        rc = _recheck_survivors(work, modules, keys, tests, mutmut, args.jobs,
                                args.recheck_untested)
        if isinstance(rc, str):
            print(f"mutation_score: --recheck-survivors is not allowed here: {rc}; start a new "
                  "scratch folder (mutmut must then test every mutant again)", file=sys.stderr)
            return 2
        rechecked = {"survivors_tried": rc[0] - rc[4], "killed": rc[1] - rc[5],
                     "untested_tried": rc[4], "untested_killed": rc[5], "mutants": rc[2],
                     "tests": rc[3]}
        # every recheck of this scratch folder, for the report
        log = work / "rechecks.json"
        history = json.loads(log.read_text()) if log.exists() else []
        atomic_write_json(log, history + [rechecked])
        print(f"mutation_score: {rechecked['killed']} of {rechecked['survivors_tried']} surviving "
              f"and {rc[5]} of {rc[4]} untested mutants killed by the tests added since the "
              "scratch copy")
    t0 = time.time()
    stopped = _run_mutmut(mutmut, work, args.jobs, args.max_minutes, args.only)
    log = work / "rechecks.json"
    rechecks = json.loads(log.read_text()) if log.exists() else []
    wall = time.time() - t0
    res = subprocess.run([mutmut, "results", "--all", "true"], cwd=work, capture_output=True,
                         text=True).stdout
    status = {}
    for line in res.splitlines():
        m = re.match(r"\s*(\S+__mutmut_\d+): (.+)$", line)
        if m:
            status[m.group(1)] = m.group(2).strip()
    per = defaultdict(Counter)
    survivors = defaultdict(list)
    details = []
    for mut, st in status.items():
        mod = _module(mut, modules)
        fn = _function(mut)
        if st == "segfault":        # the mutant crashed the test process: detected
            st = "killed"
        if st not in ("killed", "timeout", "survived", "no tests"):
            per[mod]["not checked"] += 1   # not checked, interrupted, suspicious, skipped
            continue
        if st in ("survived", "no tests"):
            if _import_time(mut):
                per[mod]["import time"] += 1
                continue
            minus, plus = _diff(work, mutmut, mut)
            why = _equivalent(minus, plus, _function(mut))
            if why:
                per[mod]["equivalent"] += 1
                details.append({"mutant": mut, "status": "equivalent", "why": why,
                                "from": minus, "to": plus})
                continue
            survivors[fn].append(st)
            details.append({"mutant": mut, "status": st, "from": minus, "to": plus})
        per[mod][st] += 1
    data = {}
    for key in modules:
        c = per.get(key, Counter())
        killed = c["killed"] + c["timeout"]
        bad = c["survived"] + c["no tests"]
        # None when no mutant was scored: JSON has no NaN, and there is nothing to judge
        score = killed / (killed + bad) if killed + bad else None
        untested = c["not checked"]
        complete = untested == 0
        judged = target is not None and complete and score is not None
        data[key] = {"killed": c["killed"], "timeout": c["timeout"], "survived": c["survived"],
                     "no_tests": c["no tests"], "equivalent": c["equivalent"],
                     "import_time": c["import time"], "not_tested": untested,
                     "complete": complete, "score": score,
                     "meets_target": score >= target if judged else None}
    version = subprocess.run([mutmut, "--version"], capture_output=True, text=True).stdout.strip()
    top = sorted(survivors.items(), key=lambda kv: -len(kv[1]))
    out = Path(args.out)
    stem = chosen["stem"]
    atomic_write_json(out / f"{stem}.json", {"meta": {"command": cmd, "set": args.set,
                                                       "mutmut": version, "tests": tests,
                                                       "n_mutants": len(status), "wall_s": wall,
                                                       "stopped_by_time_box": stopped,
                                                       "max_minutes": args.max_minutes,
                                                       "rechecked": rechecked,
                                                       "rechecks": rechecks},
                                              "modules": data,
                                              "survivors": {f: v for f, v in top},
                                              "details": details})
    for name in _render(out, cmd, [args.set]):
        print(f"wrote {name}")
    if not args.keep:
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
