"""ngt_fullcar: a high-speed railway car with Fluid Dynamic Absorbers, in Exudyn.

Layers (each imports only those below it):

* physics: :mod:`parameters`, :mod:`fda`, :mod:`track`, :mod:`comfort`, :mod:`linear`,
  :mod:`design` (plain numpy/scipy);
* adapters: :mod:`model` (Exudyn builders), :mod:`fmu_build` (the FDA FMU);
* runs: :mod:`simulate`, :mod:`sweep`, :mod:`report`;
* faces: :mod:`cli`, ``scenarios/``.
"""

__version__ = "0.1.0"
