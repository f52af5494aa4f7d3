"""The study's Table 5.2: baseline and FDA cases 1-5 on Test Track 3, with confidence.

For every seed (common random numbers: all cases of one seed see the same track)
the baseline and the five FDA designs of Table 5.1 run, with the FDA native and as
FMU. The first seed gives the row of the table (the study had one realization);
all seeds give the mean and the 95 % confidence interval (Student t) of each case's
reduction of the rms car-body vertical acceleration.

``compute`` returns a ``ngt_fullcar.studies.base.Result`` of kind
``table52``; ``ngt_fullcar.render.table52`` writes ``table_5_2.md``, ``.csv`` and
the comfort report from it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .. import reference
from ..constants import FDA_CASES, KMH, POSITIONS, TABLE_POSITION
from ..errors import ParameterError
from ..fda import FDAParams, preset
from ..parameters import ModelParams
from ..runner import Runner
from ..simulate import software_versions
from ..spec import RunSpec
from ..stats import mean_ci95, reduction
from .base import Result

FDA_IMPLEMENTATIONS = ("native", "fmu")


@dataclass(frozen=True)
class Table52Config:
    """What the study runs.

    Parameters
    ----------
    params : ModelParams
        The run parameters of every case (defaults, then TOML, then flags); its ``fda``
        is ignored: each case takes its Table 5.1 preset.
    fda_overrides : dict, optional
        A TOML ``[fda]`` table: applied to every case's preset.
    seeds : int
        Number of irregularity seeds, starting at ``params.run.seed`` (the table row).
    modes : tuple of str
        FDA implementations of the table seed (native, fmu).
    mc_modes : tuple of str or None
        Implementations of the further seeds (default native; None: all of ``modes``).
    fmu : str, optional
        FMU file (default: ours).
    command : str
        The command line that asked for the study (stated in every output).
    """

    params: ModelParams = field(default_factory=ModelParams)
    fda_overrides: dict | None = None
    seeds: int = 10
    modes: tuple = FDA_IMPLEMENTATIONS
    mc_modes: tuple | None = ("native",)
    fmu: str | None = None
    command: str = "ngt-fullcar table52"

    def __post_init__(self) -> None:
        if not isinstance(self.seeds, int) or isinstance(self.seeds, bool) or self.seeds < 1:
            raise ParameterError(f"seeds = {self.seeds!r} is not allowed: must be an integer >= 1")
        if not self.modes:
            raise ParameterError("modes must name at least one of native, fmu")
        for m in self.modes:
            if m not in FDA_IMPLEMENTATIONS:
                raise ParameterError(f"mode {m!r} is not allowed: must be native or fmu")
        for m in self.mc_modes or ():
            if m not in self.modes:
                raise ParameterError(f"mc mode {m!r} is not allowed: must be one of the modes "
                                     f"{', '.join(self.modes)}")
        for case in FDA_CASES:  # a bad [fda] table fails here, before any computing
            self.fda(case)

    @property
    def report_seed(self) -> int:
        return self.params.run.seed

    @property
    def seed_list(self) -> list[int]:
        return [self.report_seed + k for k in range(self.seeds)]

    def fda(self, case: str) -> FDAParams:
        base = preset(case)
        return FDAParams.from_dict(self.fda_overrides, base, "fda.") if self.fda_overrides else base

    def specs(self) -> list[tuple[RunSpec, bool]]:
        """(spec, keep_series) of every run: the table seed keeps its series (the report)."""
        out = []
        mc = list(self.modes) if self.mc_modes is None else list(self.mc_modes)
        base = self.params.replace(fda=None)
        for seed in self.seed_list:
            p = ModelParams.from_dict({"run": {"seed": seed}}, base)
            keep = seed == self.report_seed
            out.append((RunSpec(p, "baseline", "none"), keep))
            for case in FDA_CASES:
                for mode in (self.modes if keep else mc):
                    out.append((RunSpec(p.replace(fda=self.fda(case)), case, mode,
                                        self.fmu if mode == "fmu" else None), keep))
        return out


def compute(cfg: Table52Config, runner: Runner) -> Result:
    """Run (or read from the cache) every run of the study and analyse them."""
    specs = cfg.specs()
    runs = runner.run([s for s, _ in specs], [k for _, k in specs])
    summaries = [r.summary for r in runs]
    data = analyse(summaries, list(cfg.modes), cfg.report_seed)
    data["report_runs"] = [{"label": s.label, "seed": s.seed, "key": s.key()}
                           for (s, keep) in specs if keep]
    base_summary = next((r.summary for (s, keep), r in zip(specs, runs)
                         if keep and s.case == "baseline"), None)
    tr = cfg.params.track
    meta = {"command": cfg.command, "speed_kmh": cfg.params.run.speed * KMH,
            "duration_s": cfg.params.run.duration, "eval_fraction": cfg.params.run.eval_fraction,
            "step_s": cfg.params.solver.step, "psd_vertical": tr.psd_vertical,
            "psd_crosslevel": tr.psd_crosslevel, "lambda_min_m": tr.lambda_min,
            "lambda_max_m": tr.lambda_max, "layout": tr.layout, "report_seed": cfg.report_seed,
            "modes": list(cfg.modes),
            "mc_modes": list(cfg.modes) if cfg.mc_modes is None else list(cfg.mc_modes),
            "fda_overrides": cfg.fda_overrides, "software": software_versions(),
            "params": cfg.params.replace(fda=None).to_dict(),
            "fda_designs": {c: cfg.fda(c).to_dict() for c in FDA_CASES},
            "carbody": _carbody_meta(cfg.params, base_summary)}
    return Result("table52", data, meta)


def _carbody_meta(params: ModelParams, base_summary: dict | None) -> dict:
    """The car body of the study: its model and, when flexible, the free-free modes."""
    cb = dict((base_summary or {}).get("carbody") or {})
    return {"model": params.carbody.model, "free_modes_hz": cb.get("free_modes_hz", []),
            "mode_names": cb.get("mode_names", []),
            "damping_ratio": params.carbody.damping_ratio,
            "bending_hz": params.carbody.bending_hz}


def stem_for(params: ModelParams) -> str:
    """Output name of the table: table_5_2, or table_5_2_flexible for the flexible car body."""
    return "table_5_2" if params.carbody.model == "rigid" else "table_5_2_flexible"


def analyse(summaries: list[dict], modes: list[str], report_seed: int) -> dict:
    """Rows of the table (the report seed) and the statistics over all seeds.

    Parameters
    ----------
    summaries : list of dict
        The runs' summaries (None entries are skipped).
    modes : list of str
        The FDA implementations of the table ("native", "fmu").
    report_seed : int
        The seed of the table rows.
    """
    by = {(s["case"], s["fda"], s["seed"]): s for s in summaries if s is not None}
    seeds = sorted({k[2] for k in by})
    rows, stats = [], {}
    pos = TABLE_POSITION
    for case in ("baseline",) + FDA_CASES:
        study = reference.TABLE_5_2[case]
        for mode in (["none"] if case == "baseline" else modes):
            s = by.get((case, mode, report_seed))
            base = by.get(("baseline", "none", report_seed))
            if s is None or base is None:
                continue
            row = {"case": case, "fda": mode, "seed": report_seed, "position": pos,
                   "rms_acc_z_m_s2": s["rms_acc_z_m_s2"][pos],
                   "rms_acc_z_dyn_m_s2": s["rms_acc_z_dyn_m_s2"][pos],
                   "rms_acc_z_qs_m_s2": s["rms_acc_z_qs_m_s2"][pos],
                   "rms_acc_z_body_m_s2": s["rms_acc_z_body_m_s2"][pos],
                   "wz": s["wz"][pos], "n_mv_vertical": s["n_mv_vertical"][pos],
                   "reduction_pct": None if case == "baseline" else reduction(
                       base["rms_acc_z_m_s2"][pos], s["rms_acc_z_m_s2"][pos]),
                   "reduction_dyn_pct": None if case == "baseline" else reduction(
                       base["rms_acc_z_dyn_m_s2"][pos], s["rms_acc_z_dyn_m_s2"][pos]),
                   "study_rms_acc_z_m_s2": study["rms"], "study_wz": study["wz"],
                   "study_reduction_pct": study["reduction"]}
            for p in POSITIONS:
                row[f"rms_acc_z_{p}_m_s2"] = s["rms_acc_z_m_s2"][p]
                row[f"rms_acc_z_dyn_{p}_m_s2"] = s["rms_acc_z_dyn_m_s2"][p]
                row[f"wz_{p}"] = s["wz"][p]
            row["diff_rms_acc_z_m_s2"] = row["rms_acc_z_m_s2"] - study["rms"]
            row["diff_wz"] = row["wz"] - study["wz"]
            row["diff_reduction_pp"] = (None if study["reduction"] is None
                                        else row["reduction_pct"] - study["reduction"])
            row["valid"] = s["operating_range"]["valid"]
            row["contact_loss_share"] = s["contact_loss_share"]
            row["max_wheel_force_N"] = s["max_wheel_force_N"]
            row["min_wheel_force_N"] = s["min_wheel_force_N"]
            row["rms_dyn_wheel_force_N"] = s["rms_dyn_wheel_force_N"]
            rows.append(row)
            stats[f"{case}/{mode}"] = _seed_stats(by, case, mode, seeds)
    ranking = {}
    for mode in modes:
        means = {c: stats.get(f"{c}/{mode}", {}).get("reduction_mean_pct") for c in FDA_CASES}
        if all(v is not None for v in means.values()):
            order = sorted(means, key=lambda c: -means[c])
            n = min(stats[f"{c}/{mode}"]["n_seeds"] for c in FDA_CASES)
            ranking[mode] = {"order": order, "n_seeds": n,
                             "study_order_holds": ranking_holds(means)}
    return {"rows": rows, "stats": stats, "seeds": seeds, "ranking": ranking}


def _seed_stats(by: dict, case: str, mode: str, seeds: list[int]) -> dict:
    pos = TABLE_POSITION
    reds, reds_dyn, wzs, rmss = [], [], [], []
    per_pos = {p: [] for p in POSITIONS}
    for seed in seeds:
        sc, sb = by.get((case, mode, seed)), by.get(("baseline", "none", seed))
        if sc is None or sb is None:
            continue
        rmss.append(sc["rms_acc_z_m_s2"][pos])
        wzs.append(sc["wz"][pos])
        if case != "baseline":
            reds.append(reduction(sb["rms_acc_z_m_s2"][pos], sc["rms_acc_z_m_s2"][pos]))
            reds_dyn.append(reduction(sb["rms_acc_z_dyn_m_s2"][pos], sc["rms_acc_z_dyn_m_s2"][pos]))
            for p in POSITIONS:
                per_pos[p].append(reduction(sb["rms_acc_z_m_s2"][p], sc["rms_acc_z_m_s2"][p]))
    st = {"n_seeds": len(rmss)}
    st["rms_mean"], st["rms_ci95"], _ = mean_ci95(rmss)
    st["wz_mean"], st["wz_ci95"], _ = mean_ci95(wzs)
    if reds:
        st["reduction_mean_pct"], st["reduction_ci95_pct"], st["reduction_sd_pct"] = mean_ci95(reds)
        st["reduction_dyn_mean_pct"], st["reduction_dyn_ci95_pct"], _ = mean_ci95(reds_dyn)
        if len(reds) >= 2:
            st["significant"] = bool(st["reduction_mean_pct"] - st["reduction_ci95_pct"] > 0)
        st["reductions_pct"] = reds
        st["reduction_by_position"] = {p: dict(zip(("mean_pct", "ci95_pct"), mean_ci95(v)[:2]))
                                       for p, v in per_pos.items()}
    return st


def ranking_holds(means: dict) -> bool:
    """The study's ranking 5 > 2 > 4 > {3, 1} (3 ~ 1: their order is not tested)."""
    return means["case5"] > means["case2"] > means["case4"] > max(means["case3"], means["case1"])
