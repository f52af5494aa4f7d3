"""Parameter sweeps: ``SECTION.NAME=START:STOP:COUNT`` or ``SECTION.NAME=V1,V2,...``.

``parse_set`` reads the grammar and ``apply_setting`` sets one value on a
``ngt_fullcar.spec.RunSpec``. Values keep the type of their field: an integer
field (``run.seed``) takes integers, a float field any number. The size of a sweep is
limited (``MAX_VALUES``), so that a typo cannot start a billion runs.
"""

from __future__ import annotations

import math

import numpy as np

from .errors import ParameterError
from .parameters import ModelParams
from .spec import RunSpec

#: the most values one --set may ask for (raise it with --max-runs)
MAX_VALUES = 1000
#: the largest integer a setting takes: 2^53, above which a float no longer holds it
MAX_INT = 2 ** 53
GRAMMAR = "expected SECTION.NAME=START:STOP:COUNT or SECTION.NAME=V1,V2,..."


def _number(text: str, spec: str) -> float | int:
    t = text.strip()
    try:
        v = int(t)
    except ValueError:
        pass
    else:
        if abs(v) > MAX_INT:
            raise ParameterError(f"--set {spec!r}: {t[:20]}{'...' if len(t) > 20 else ''} is "
                                 f"not allowed: an integer must be within +-{MAX_INT:.2g} "
                                 "(2^53, exact in a float)")
        return v
    try:
        v = float(t)
    except ValueError:
        raise ParameterError(f"--set {spec!r}: {t!r} is not a number ({GRAMMAR})") from None
    if not math.isfinite(v):
        raise ParameterError(f"--set {spec!r}: {t!r} is not a finite number")
    return v


def parse_set(spec: str, max_values: int = MAX_VALUES) -> tuple[str, list]:
    """Parse ``fda.k_pi=20e3:400e3:20`` (COUNT values, linear) or ``a.b=1,2,3``.

    Integers stay integers (``run.seed=1:10:10`` gives 1, 2, ..., 10).

    Raises
    ------
    ParameterError
        With the expected grammar, or when COUNT exceeds ``max_values``.
    """
    if "=" not in spec:
        raise ParameterError(f"--set {spec!r}: {GRAMMAR}")
    name, values = spec.split("=", 1)
    name = name.strip()
    if "." not in name:
        raise ParameterError(f"--set {spec!r}: {GRAMMAR} (e.g. fda.k_pi, run.speed)")
    if ":" in values:
        parts = values.split(":")
        if len(parts) != 3:
            raise ParameterError(f"--set {spec!r}: {GRAMMAR}")
        a, b = _number(parts[0], spec), _number(parts[1], spec)
        n = _number(parts[2], spec)
        if not isinstance(n, int) or n < 1:
            raise ParameterError(f"--set {spec!r}: COUNT = {parts[2].strip()!r} is not allowed: "
                                 "must be an integer >= 1")
        if n > max_values:
            raise ParameterError(f"--set {spec!r}: COUNT = {n} is not allowed: must be <= "
                                 f"{max_values} (raise the limit with --max-runs)")
        vals = list(np.linspace(a, b, n))
        if isinstance(a, int) and isinstance(b, int) and (n == 1 or (b - a) % (n - 1) == 0):
            vals = [int(round(v)) for v in vals]
        else:
            vals = [float(v) for v in vals]
    else:
        vals = [_number(v, spec) for v in values.split(",") if v.strip()]
        if len(vals) > max_values:
            raise ParameterError(f"--set {spec!r}: {len(vals)} values is not allowed: must be "
                                 f"<= {max_values} (raise the limit with --max-runs)")
    if not vals:
        raise ParameterError(f"--set {spec!r}: no values")
    return name, vals


def apply_setting(spec: RunSpec, name: str, value) -> RunSpec:
    """``spec`` with ``SECTION.NAME`` set to ``value`` (checked like a TOML value).

    Parameters
    ----------
    spec : RunSpec
        The run to change.
    name : str
        The parameter as ``SECTION.NAME``, e.g. ``run.seed`` or ``fda.alpha``.
    value : Any
        Its new value, e.g. a number from ``parse_set``.

    Raises
    ------
    ParameterError
        For an unknown section or name, a value of the wrong type or out of range, or an
        ``fda.*`` setting on the baseline.
    """
    section, _, key = name.partition(".")
    if section == "fda" and spec.params.fda is None:
        raise ParameterError(f"{name}: the baseline has no FDA; choose --case 1..5")
    return RunSpec(ModelParams.from_dict({section: {key: value}}, spec.params), spec.case,
                   spec.fda_mode, spec.fmu)
