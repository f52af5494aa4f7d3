"""The package's public face: a run, a Table 5.2, comfort, in a few lines.

>>> from ngt_fullcar import ModelParams, run_case
>>> res = run_case("case5", params=ModelParams.from_dict({"run": {"duration": 20.0}}))
>>> round(res.summary["rms_acc_z_m_s2"]["centre"], 2)     # doctest: +SKIP
0.24
"""

from __future__ import annotations

from pathlib import Path

from .parameters import ModelParams
from .runner import Runner
from .simulate import RunResult, run
from .spec import RunSpec
from .studies import table52 as _t52
from .studies.base import Result


def run_case(case: str | int = "baseline", fda: str = "native", params: ModelParams | None = None,
             fmu: str | Path | None = None, keep_series: bool = True) -> RunResult:
    """One full-car run of a Table 5.2 case.

    Parameters
    ----------
    case : str or int
        ``baseline`` or 1..5 (``case1`` .. ``case5``): the FDA of Table 5.1.
    fda : {"native", "fmu"}
        The FDA as the native Exudyn element or as the FMU (ignored for the baseline).
    params : ModelParams, optional
        Everything else (default: the study's car at 440 km/h on Test Track 3, 100 s).
    fmu : path, optional
        An FMU of one's own for ``fda="fmu"`` (default: ours, built when needed).
    keep_series : bool
        Keep the time series in the result.

    Returns
    -------
    RunResult
        ``.summary`` (the numbers of summary.json) and ``.series`` (the arrays);
        ``.save(folder)`` writes them.
    """
    return run(RunSpec.for_case(case, fda, params, fmu=fmu), keep_series=keep_series)


def table52(seeds: int = 10, jobs: int | None = None, cache: str | Path | None = ".ngt_cache",
            params: ModelParams | None = None, modes: tuple = ("native", "fmu")) -> Result:
    """The study's Table 5.2: the baseline and the five FDA designs over ``seeds`` seeds.

    Parameters
    ----------
    seeds : int
        Irregularity seeds from ``params.run.seed`` (the table's row is the first).
    jobs : int, optional
        Worker processes (default: all cores).
    cache : path, optional
        The run cache (finished runs are reused; None: keep nothing, one process).
    params : ModelParams, optional
        The run parameters of every case (its ``fda`` is ignored).
    modes : tuple of str
        The FDA implementations of the first seed.

    Returns
    -------
    Result
        ``["rows"]`` (the table), ``["stats"]`` (over seeds); ``ngt_fullcar.render.table52``
        writes it as markdown, CSV and HTML.
    """
    cfg = _t52.Table52Config(params=params or ModelParams(), seeds=seeds, modes=tuple(modes),
                             command="ngt_fullcar.table52()")
    return _t52.compute(cfg, Runner(cache, jobs if cache is not None else 1))


__all__ = ["ModelParams", "RunSpec", "RunResult", "run", "run_case", "table52"]
