"""Table 5.2 in other wavelength bands: the nonlinear time-domain check of the band sensitivity.

The Table 5.2 study (native FDA) runs with lambda_max = 25 m and 70 m (lambda_min 3 m)
beside the default 150 m band (taken from the Table 5.2 result). The linear
sensitivity study predicts that the FDA designs help only when the band reaches the
car-body modes; this is the check in the nonlinear model.
"""

from __future__ import annotations

from dataclasses import replace

from ..parameters import ModelParams
from ..runner import Runner
from . import table52
from .base import Result

#: the bands run here besides the Table 5.2 band [m]
LAMBDA_MAX_VALUES = (25.0, 70.0)


def compute(runner: Runner, table52_result: Result | None, seeds: int = 3,
            params: ModelParams | None = None, bands=LAMBDA_MAX_VALUES,
            command: str = "python scenarios/band_sensitivity.py") -> Result:
    """The Table 5.2 statistics per band (``table52_result`` supplies its own band).

    Parameters
    ----------
    runner : Runner
        Runs (or reads from the cache) the runs.
    table52_result : Result or None
        The Table 5.2 result (the default band); None: not included.
    seeds : int
        Number of irregularity seeds per band.
    params : ModelParams or None
        The runs' parameters (lambda_max set per band); None: the defaults.
    bands : sequence of float
        The lambda_max values [m] run here.
    command : str
        The command line recorded in the results' meta.
    """
    params = params or ModelParams()
    out = {}
    for lmax in bands:
        p = ModelParams.from_dict({"track": {"lambda_max": float(lmax)}}, params)
        cfg = replace(table52.Table52Config(params=p, seeds=seeds, modes=("native",)),
                      command=command)
        r = table52.compute(cfg, runner)
        out[f"{lmax:g}"] = {"lambda_max_m": float(lmax), "seeds": r["seeds"], "stats": r["stats"],
                            "table": r.data, "table_meta": r.meta}
    if table52_result is not None:
        lm = table52_result.meta["lambda_max_m"]
        out[f"{lm:g}"] = {"lambda_max_m": lm, "seeds": table52_result["seeds"],
                          "stats": table52_result["stats"], "from": "table52"}
    return Result("band_sensitivity", {"bands": out},
                  {"command": command, "seeds": seeds, "lambda_min_m": params.track.lambda_min})
