"""ngt_fullcar: a high-speed railway car with Fluid Dynamic Absorbers, in Exudyn.

The package is layered (``docs/architecture.md``; ``tests/test_architecture.py``
checks it): bottom modules (errors, constants, reference) import nothing of the
package; parameters and physics (fda, track, comfort, linear, design) import only
those; the Exudyn models (model), one run (simulate), many runs (runner), the studies,
the rendering and the command line follow in that order.

Exudyn module: runs use ``exudynCPPfast`` (no range checks, about 10 % faster; the
tests show its results equal the safe module's) unless the environment variable
``NGT_EXUDYN=safe`` asks for the safe one. The choice must precede the first import of
exudyn, so it is made here; a program that imported exudyn before keeps its module.

The public face (loaded on first use, so that ``import ngt_fullcar`` stays light)::

    from ngt_fullcar import ModelParams, run_case
    res = run_case("case5", params=ModelParams.from_dict({"run": {"duration": 20.0}}))
    print(res.summary["rms_acc_z_m_s2"]["centre"])

``run_case``, ``table52`` (``ngt_fullcar.api``), ``run``, ``RunSpec``, ``RunResult``,
``ModelParams`` and the ``comfort`` module.
"""

import contextlib as _contextlib
import io as _io
import os as _os
import sys as _sys

__version__ = "0.2.0"

if "exudyn" not in _sys.modules:
    if not hasattr(_sys, "exudynFast"):
        _sys.exudynFast = _os.environ.get("NGT_EXUDYN", "fast").strip().lower() != "safe"
    with _contextlib.redirect_stdout(_io.StringIO()):  # the fast module announces itself
        import exudyn as _exudyn  # noqa: F401  (imported for its side effect: the module choice)

#: the public names and where they live
_PUBLIC = {"run_case": "api", "table52": "api", "run": "simulate", "RunResult": "simulate",
           "RunSpec": "spec", "ModelParams": "parameters"}
__all__ = ["ModelParams", "RunResult", "RunSpec", "comfort", "run", "run_case", "table52"]


def __getattr__(name: str):
    if name in _PUBLIC:
        import importlib
        return getattr(importlib.import_module(f"ngt_fullcar.{_PUBLIC[name]}"), name)
    if name == "comfort":
        import importlib
        return importlib.import_module("ngt_fullcar.comfort")
    raise AttributeError(f"module 'ngt_fullcar' has no attribute {name!r}")
