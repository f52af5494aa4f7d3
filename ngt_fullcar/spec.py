"""What one run is: a frozen ``RunSpec``, built from defaults, then TOML, then flags.

A ``RunSpec`` holds everything that determines a run's numbers: the model
parameters (vehicle, track model, contact, excitation, solver, run settings and the
FDA), how the FDA enters (``none``, ``native``, ``fmu``) and the FMU file. Its
``RunSpec.key`` hashes all of that together with the source code that computes
the numbers, so a cached run is reused only while neither changed.

The command line and the studies build specs with ``build_spec``, which applies
three layers in this order (each later one wins):

1. the defaults: ``ngt_fullcar.parameters.ModelParams`` and the FDA preset of the
   case (Table 5.1);
2. a TOML file of overrides (tables ``[vehicle]``, ``[track]``, ..., ``[fda]``);
3. explicit flags (``--speed-kmh``, ``--duration-s``, ``--seed``, ...), given as a nested
   dict of SI values.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import exudyn

from . import fmu_build
from .constants import CASES, FDA_MODES
from .errors import ParameterError
from .fda import FDAParams, preset
from .parameters import ModelParams, load_toml
from .paramtools import check_choice

#: the package folder; its numerical sources enter every run's key
PACKAGE_DIR = Path(__file__).resolve().parent
#: package parts that do not change a run's numbers (presentation and orchestration)
NON_NUMERIC = ("cli.py", "commands", "render", "studies", "bench.py", "results.py",
               "__main__.py")


def normalize_case(case: str | int) -> str:
    """'baseline' or 'case1'..'case5'; accepts 0..5, '1'..'5', 'base', 'none'.

    Raises
    ------
    ParameterError
        For anything else, with a suggestion.
    """
    c = str(case).strip().lower()
    if c in ("0", "base", "none"):
        c = "baseline"
    if c in ("1", "2", "3", "4", "5"):
        c = "case" + c
    check_choice("case", c, CASES)
    return c


@lru_cache(maxsize=1)
def code_version() -> str:
    """SHA-256 (16 hex digits) over the package's numerical source files and exudyn's version.

    Presentation code (commands, render, studies, the CLI) is left out, so that a new
    plot does not invalidate cached runs; a change of the model does.
    """
    h = hashlib.sha256(f"exudyn {exudyn.__version__}\n".encode())
    for path in sorted(PACKAGE_DIR.rglob("*.py")):
        rel = path.relative_to(PACKAGE_DIR)
        if rel.parts[0] in NON_NUMERIC:
            continue
        data = path.read_bytes()
        h.update(f"{rel.as_posix()}\0{len(data)}\0".encode())
        h.update(data)
    return h.hexdigest()[:16]


def file_digest(path: str | Path) -> str:
    """SHA-256 (16 hex digits) of a file's bytes."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:16]


@dataclass(frozen=True)
class RunSpec:
    """One full-car run.

    Parameters
    ----------
    params : ModelParams
        Everything physical and numerical; ``params.fda`` is the FDA of all four points.
    case : str
        Label of the run: ``baseline``, ``case1`` .. ``case5`` (their preset FDA, possibly
        modified) or any other name for a custom FDA.
    fda_mode : {"none", "native", "fmu"}
        How the FDAs enter; "none" exactly when the car has none (``params.has_fda``:
        ``params.fda`` None and no yaw or lateral FDA).
    fmu : str, optional
        The FMU file for ``fda_mode="fmu"``; None uses ours (built when stale).
    """

    params: ModelParams = field(default_factory=ModelParams)
    case: str = "baseline"
    fda_mode: str = "none"
    fmu: str | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.params, ModelParams):
            raise ParameterError(f"params must be ModelParams, not {type(self.params).__name__}")
        check_choice("fda", self.fda_mode, FDA_MODES)
        if not self.params.has_fda and self.fda_mode != "none":
            raise ParameterError(f"case {self.case!r} has no FDA: --fda must be none, "
                                 f"not {self.fda_mode}")
        if self.params.has_fda and self.fda_mode == "none":
            raise ParameterError(f"case {self.case!r} has an FDA: --fda must be native or fmu, "
                                 "not none")
        if self.fmu is not None and self.fda_mode != "fmu":
            object.__setattr__(self, "fmu", None)  # an FMU path only matters in fmu mode
        if self.fmu is not None:
            object.__setattr__(self, "fmu", str(self.fmu))

    # ------------------------------------------------------------------ building
    @classmethod
    def for_case(cls, case: str | int = "baseline", fda_mode: str = "native",
                 params: ModelParams | None = None, fda: FDAParams | None = None,
                 fmu: str | Path | None = None) -> "RunSpec":
        """The run of a Table 5.2 case: its Table 5.1 FDA (or ``fda``) in ``params``.

        Parameters
        ----------
        case : str or int
            ``baseline`` or ``case1`` .. ``case5`` (also 0..5, ``normalize_case``).
        fda_mode : {"native", "fmu"}
            How the FDAs enter; ignored for the baseline (it has no FDA) unless ``params``
            has a yaw or lateral FDA.
        params : ModelParams, optional
            The parameters; default ``ModelParams()`` (its ``fda`` is replaced).
        fda : FDAParams, optional
            The FDA instead of the case's Table 5.1 preset.
        fmu : str or Path, optional
            The FMU file for ``fda_mode="fmu"``; None uses ours.
        """
        case = normalize_case(case)
        params = params or ModelParams()
        if case == "baseline":
            p = params.replace(fda=None)
            if p.has_fda:   # a yaw or lateral FDA in the baseline car
                return cls(p, case, fda_mode, None if fmu is None else str(fmu))
            return cls(p, case, "none", None)
        return cls(params.replace(fda=fda if fda is not None else preset(case)), case,
                   fda_mode, None if fmu is None else str(fmu))

    def with_params(self, changes: dict) -> "RunSpec":
        """A copy with nested parameter ``changes`` (``{"run": {"seed": 3}}``) applied."""
        return RunSpec(ModelParams.from_dict(changes, self.params), self.case, self.fda_mode,
                       self.fmu)

    def with_seed(self, seed: int) -> "RunSpec":
        """The same run on the irregularity realization ``seed``."""
        return self.with_params({"run": {"seed": seed}})

    # ------------------------------------------------------------------ identity
    @property
    def seed(self) -> int:
        return self.params.run.seed

    @property
    def label(self) -> str:
        """``case/mode``, e.g. ``case2/native``, ``baseline/none``."""
        return f"{self.case}/{self.fda_mode}"

    def to_dict(self) -> dict:
        """Plain dict of the spec (the FMU as a path)."""
        return {"case": self.case, "fda_mode": self.fda_mode, "fmu": self.fmu,
                "params": self.params.to_dict()}

    @classmethod
    def from_dict(cls, d: dict) -> "RunSpec":
        """Inverse of ``to_dict``."""
        return cls(ModelParams.from_dict(d["params"]), d["case"], d["fda_mode"], d.get("fmu"))

    def key(self) -> str:
        """16-hex-digit hash of the spec, the numerical code and the FMU that is used.

        The FMU enters by content: a given file's bytes, or for ours (``fmu=None``) the
        hash of the ``fda_fmu/`` sources it is built from.
        """
        d = self.to_dict()
        d["code"] = code_version()
        if self.fda_mode == "fmu":
            d["fmu"] = (file_digest(self.fmu) if self.fmu is not None
                        else "ours:" + fmu_build.source_hash())
        return hashlib.sha256(json.dumps(d, sort_keys=True).encode()).hexdigest()[:16]


def build_spec(case: str | int = "baseline", fda_mode: str = "native", *,
               toml: dict | None = None, flags: dict | None = None,
               fmu: str | Path | None = None, base: ModelParams | None = None) -> RunSpec:
    """A spec from the defaults, then the ``toml`` tables, then the ``flags``.

    Parameters
    ----------
    case : str or int
        ``baseline`` or 1..5: the FDA defaults to that case's Table 5.1 preset.
    fda_mode : {"native", "fmu"}
        Ignored for the baseline.
    toml : dict, optional
        Tables read from a parameter file (``ngt_fullcar.paramtools.read_toml``).
        ``[fda]`` changes the case's preset; for the baseline it is an error.
    flags : dict, optional
        Nested SI values from the command line, e.g. ``{"run": {"speed": 111.1}}``.
    fmu : path, optional
        FMU file for ``fda_mode="fmu"``.
    base : ModelParams, optional
        Defaults other than the embedded ones (the FDA of the case replaces its ``fda``).
    """
    case = normalize_case(case)
    params = (base or ModelParams()).replace(fda=None if case == "baseline" else preset(case))
    if flags and case == "baseline" and flags.get("fda"):
        key, val = next(iter(flags["fda"].items()))
        raise ParameterError(f"fda.{key} = {val!r} is not allowed for the baseline: it needs a "
                             "case with an FDA (1..5)")
    if toml:
        # file and flags in one step, the flags winning: the checks across tables (a yaw
        # FDA in the file, --model 3d on the command line) see both
        params = load_toml("<tables>", params, data=_merged(toml, flags or {}))
    elif flags:
        params = ModelParams.from_dict(flags, params)
    if case == "baseline" and not params.has_fda:
        return RunSpec(params, case, "none", None)
    return RunSpec(params, case, fda_mode, None if fmu is None else str(fmu))


def _merged(tables: dict, flags: dict) -> dict:
    """``tables`` with the nested ``flags`` on top (a flag's value wins)."""
    out = dict(tables)
    for sec, vals in flags.items():
        if isinstance(vals, dict) and isinstance(out.get(sec), dict):
            out[sec] = {**out[sec], **vals}
        else:
            out[sec] = vals
    return out
