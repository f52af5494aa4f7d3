"""Comfort against one parameter: the runs of ``ngt-fullcar sweep`` and their table."""

from __future__ import annotations

from ..constants import TABLE_POSITION
from ..runner import Runner
from ..spec import RunSpec
from ..stats import reduction
from ..sweep import apply_setting
from .base import Result


def specs(spec: RunSpec, name: str, values: list) -> list[RunSpec]:
    """The runs of the sweep (each value checked for type and range).

    Parameters
    ----------
    spec : RunSpec
        The run the sweep varies.
    name : str
        The parameter, ``SECTION.NAME``.
    values : list
        Its values.
    """
    return [apply_setting(spec, name, v) for v in values]


def compute(spec: RunSpec, name: str, values: list, runner: Runner,
            command: str = "ngt-fullcar sweep") -> Result:
    """One run of ``spec`` per value of ``name`` (SECTION.NAME), plus the baseline of that seed.

    Every value is checked (type and range) before any run starts.

    Parameters
    ----------
    spec : RunSpec
        The run the sweep varies.
    name : str
        The parameter, ``SECTION.NAME``.
    values : list
        Its values.
    runner : Runner
        Runs (or reads from the cache) the runs.
    command : str
        The command line recorded in the result's meta.
    """
    runs = specs(spec, name, values)
    base = RunSpec(spec.params.replace(fda=None), "baseline", "none")
    res = runner.run([base] + runs)
    b = res[0].summary
    pos = TABLE_POSITION
    rows = []
    for v, r in zip(values, res[1:]):
        s = r.summary
        rows.append({name: v, "rms_acc_z_m_s2": s["rms_acc_z_m_s2"][pos],
                     "rms_acc_z_dyn_m_s2": s["rms_acc_z_dyn_m_s2"][pos], "wz": s["wz"][pos],
                     "reduction_pct": reduction(b["rms_acc_z_m_s2"][pos], s["rms_acc_z_m_s2"][pos]),
                     "max_wheel_force_N": s["max_wheel_force_N"],
                     "fda_max_s_rel_m": s.get("fda_max_s_rel_m")})
    data = {"name": name, "rows": rows, "baseline": {"rms_acc_z_m_s2": b["rms_acc_z_m_s2"][pos],
                                                     "wz": b["wz"][pos]}}
    return Result("sweep", data, {"command": command, "case": spec.case, "fda": spec.fda_mode,
                                  "position": pos, "spec": spec.to_dict()})
