"""Ablations and sensitivity: what each part of CSMTPE, and each open choice,
is worth. Every one compares settings on the same seeds (paired), each is an
experiment of its own (``uavsearch reproduce ablation-...``), and
``uavsearch reproduce ablations`` runs them all."""

from __future__ import annotations

import numpy as np

from ..plots.experiments import plot_grouped_bars, save
from ..stats import mean_interval
from .common import Config, Outputs, compare, markdown_table, small_n_note, write_csv, write_markdown
from .missions import _rows, _select, _steps
from .report import detail_table

#: The legacy motion-cost matrix: turn angle / 180 degrees between moves, a
#: start or a stop 0.5, a stay after a stay free (the default before the fix).
def legacy_motion_cost() -> list[list[float]]:
    steps = np.array([(1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1)])
    ang = np.arctan2(steps[:, 1], steps[:, 0])
    d = np.abs(ang[:, None] - ang[None, :])
    c = np.full((9, 9), 0.5)
    c[:8, :8] = np.round(np.minimum(d, 2 * np.pi - d) / np.pi * 4) / 4
    c[8, 8] = 0.0
    return c.tolist()


def _ablation(cfg: Config, name: str, title: str, variants: dict[str, tuple[str, dict]], baseline: str | dict,
              presets: tuple[str, ...] = ("3v2",), note: str = "", by_seed=False) -> Outputs:
    """Missions of each variant (method, options) on each preset and seed, compared with `baseline` (a
    variant, or per variant the variant it is compared with). The options may be a function of the preset's name.
    by_seed: run seed by seed (every setting of seed 0, then of seed 1, ...), so that a sweep stopped part way
    leaves whole paired seeds in the store; a function of (variant, seed) gives the order instead."""
    specs = {(p, v, seed): cfg.spec(p, m, seed, options=opts(p) if callable(opts) else opts) for p in presets
             for v, (m, opts) in variants.items() for seed in cfg.seeds}
    if by_seed:
        order = by_seed if callable(by_seed) else (lambda v, seed: seed)
        specs = dict(sorted(specs.items(), key=lambda kv: order(kv[0][1], kv[0][2])))
    res = cfg.sweep(name, list(specs.values()))
    out = Outputs(name)
    rows = _rows(cfg, res, specs, ("preset", "variant", "seed"))
    out.files.append(write_csv(cfg.out / name / f"{name}.csv", rows))
    body, bars, groups, base, nts = [], {}, {}, {}, {}
    last = _steps(cfg)[-1]
    for p in presets:
        nt = cfg.scenario(p).n_targets
        for v in variants:
            sel = _select(rows, preset=p, variant=v)
            locks = mean_interval([x["false_locks"] for x in sel], 0, warn=False)
            body.append([p, v] + [compare(out, f"{name} {p} {v} step {k}", [x[f"found_{k}"] for x in sel], None, 0, nt)
                                  for k in _steps(cfg)] + [locks.fmt()])
            bars.setdefault(p, {})[v] = mean_interval([x[f"found_{last}"] for x in sel], 0, nt, warn=False)
            key = f"{p} {v}"
            b = baseline if isinstance(baseline, str) else baseline.get(v)
            groups[key], base[key], nts[key] = sel, (f"{p} {b}" if b else None), nt
    main = markdown_table(["scenario", "setting", *[f"found at step {k}" for k in _steps(cfg)], "false locks"], body)
    what = f"'{baseline}'" if isinstance(baseline, str) else "the setting named in the note"
    detail, _ = detail_table(groups, base, nts, last, f"{what} on the same scenario")
    out.markdown = main + "\n" + detail
    out.files.append(write_markdown(cfg.out / name / f"{name}.md", f"{title}, {cfg.runs} runs",
                                    small_n_note(cfg) + out.markdown, note))
    out.files.append(save(plot_grouped_bars(bars, f"targets found at step {last}", title), cfg.out / name / f"{name}.png"))
    return out


def lambda_r(cfg: Config) -> Outputs:
    return _ablation(cfg, "ablation-lambda-r", "Ablation: without the detection response term (lambda_R = 0)",
                     {"CSMTPE": ("csmtpe", {}), "lambda_R = 0": ("csmtpe", {"planner.lambda_r": 0.0})}, "CSMTPE",
                     ("3v2", "6v4"))


def lambda_h(cfg: Config) -> Outputs:
    return _ablation(cfg, "ablation-lambda-h", "Ablation: without the uncertainty term (lambda_H = 0)",
                     {"CSMTPE": ("csmtpe", {}), "lambda_H = 0": ("csmtpe", {"planner.lambda_h": 0.0})}, "CSMTPE",
                     ("3v2", "6v4"))


def prediction(cfg: Config) -> Outputs:
    return _ablation(cfg, "ablation-prediction", "Ablation: without motion prediction (Eq 10 off)",
                     {"CSMTPE": ("csmtpe", {}), "no prediction": ("csmtpe", {"maps.predict": False})}, "CSMTPE",
                     ("3v2", "6v4"))


def false_alarms(cfg: Config) -> Outputs:
    return _ablation(cfg, "ablation-false-alarms", "Ablation: false alarms per UAV (default) or per cell",
                     {"per UAV (default)": ("csmtpe", {}),
                      "per cell, the same p^F": ("csmtpe", {"sensing.false_alarm": "per_cell"}),
                      "per cell, p^F / 25, the same filter": ("csmtpe", {"sensing.false_alarm": "per_cell",
                                                                         "sensing.p_false": 0.006,
                                                                         "sensing.p_filter": 0.15})},
                     "per UAV (default)", ("3v2", "3v2-noprior"),
                     "The default: per UAV, p^F = 0.15, the paper's filter with the same p^F. Per cell at p^F / 25 = "
                     "0.006 raises, over a whole 5 x 5 window, as many false alarms a step as per UAV at 0.15, and its "
                     "filter keeps p^F = 0.15 (sensing.p_filter); per cell at 0.15 raises 25 times as many.")


def me_pso_revisits(cfg: Config) -> Outputs:
    return _ablation(cfg, "ablation-me-pso-revisits",
                     "Ablation: ME-PSO that rejects plans revisiting a cell (as Phung and Ha's MPSO)",
                     {"ME-PSO": ("me-pso", {}),
                      "ME-PSO, revisits rejected": ("me-pso", {"baselines.me_reject_revisits": True}),
                      "CSMTPE": ("csmtpe", {})}, "ME-PSO", ("3v2", "6v4"))


def motion_cost(cfg: Config) -> Outputs:
    legacy = {"planner.motion_cost": legacy_motion_cost()}
    variants = {"greedy": ("greedy", {}), "greedy, stay 0.5": ("greedy", {"planner.stay_cost": 0.5}),
                "greedy, stay 0": ("greedy", {"planner.stay_cost": 0.0}), "greedy, old C": ("greedy", legacy),
                "CSMTPE": ("csmtpe", {}), "CSMTPE, stay 0.5": ("csmtpe", {"planner.stay_cost": 0.5}),
                "CSMTPE, old C": ("csmtpe", legacy)}
    return _ablation(cfg, "ablation-motion-cost", "Ablation: the motion cost of a step in place", variants, "greedy",
                     ("3v1", "3v2", "6v2", "3v2-noprior"),
                     "The default charges a step in place 0.25 (the smallest turn) and a start 0. Old C: the default "
                     "before the fix, a stay after a stay free and a start 0.5, so a UAV in place pays to leave. "
                     "Differences are from greedy with the default.")


def rollout(cfg: Config) -> Outputs:
    return _ablation(cfg, "ablation-rollout", "Ablation: shared (default) against rollout evaluation of J",
                     {"shared": ("csmtpe", {}), "rollout": ("csmtpe", {"planner.mode": "rollout"})}, "shared", ("3v2",))


#: The p^F grids: per UAV, and per cell (per cell p equals per UAV 25 p in false alarms a step).
PF = {"per_uav": (0.01, 0.05, 0.15, 0.25, 0.5), "per_cell": (0.0004, 0.002, 0.006, 0.01, 0.05)}


def _pf_variants(method: str, extra: dict | None = None, label: str = "") -> dict[str, tuple[str, dict]]:
    return {f"{label}{model.replace('_', ' ')}, p^F = {p}": (method, {"sensing.false_alarm": model, "sensing.p_false": p,
                                                                    **(extra or {})})
            for model, grid in PF.items() for p in grid}


def pf_sensitivity(cfg: Config) -> Outputs:
    """CSMTPE on 3:2 over p^F, for both false-alarm models."""
    return _ablation(cfg, "pf-sensitivity", "Sensitivity to p^F, both false-alarm models (CSMTPE)", _pf_variants("csmtpe"),
                     "per uav, p^F = 0.15", ("3v2",),
                     "Per UAV, p^F is the chance that a UAV raises one false alarm in its window in a step; per cell, "
                     "the chance for each window cell (25 of them), so per cell 0.006 raises as many as per UAV 0.15, "
                     "and per cell 0.01 as many as per UAV 0.25. The paper's filter takes the same p^F.")


def table3_pf(cfg: Config) -> Outputs:
    """Table 3's lambda_R effect (PE-GA, lambda_H = 0.5) at higher per-UAV false-alarm rates."""
    variants = {f"lambda_R = {r}, p^F = {p}": ("pe-ga", {"planner.lambda_h": 0.5, "planner.lambda_r": r,
                                                          "sensing.p_false": p})
                for p in (0.01, 0.15, 0.3, 0.5) for r in (0.2, 0.8)}
    baseline = {f"lambda_R = 0.2, p^F = {p}": f"lambda_R = 0.8, p^F = {p}" for p in (0.01, 0.15, 0.3, 0.5)}
    return _ablation(cfg, "table3-pf", "Table 3's lambda_R effect against the false-alarm rate (PE-GA, lambda_H = 0.5)",
                     variants, baseline, ("3v2",),
                     "The paper finds 1.28 targets at lambda_R = 0.2 and 1.68 at 0.8 (lambda_H = 0.5). Per-UAV false "
                     "alarms, the paper's filter with the same p^F; each lambda_R = 0.2 is compared with lambda_R = 0.8 "
                     "at the same p^F.")


def false_lock(cfg: Config) -> Outputs:
    old = {"sensing.likelihood": "consistent", "sensing.p_false": 0.01}
    variants = {"detach (default)": ("csmtpe", {}), "resume": ("csmtpe", {"mission.false_lock": "resume"}),
                "consistent filter, p^F = 0.01, detach": ("csmtpe", old),
                "consistent filter, p^F = 0.01, resume": ("csmtpe", {**old, "mission.false_lock": "resume"})}
    baseline = {"resume": "detach (default)",
                "consistent filter, p^F = 0.01, resume": "consistent filter, p^F = 0.01, detach"}
    return _ablation(cfg, "ablation-false-lock", "A false lock: detach and hold the cell (convention iv) or search on",
                     variants, baseline, ("3v2", "6v4", "3v2-noprior", "6v4-noprior"),
                     "Detach: a UAV that locks on an empty cell cannot tell, flies to it, holds it and searches no "
                     "more (Section 2.3, convention iv). Resume: it is told and searches on. Each resume setting is "
                     "compared with detach under the same filter; the consistent filter at p^F = 0.01 (the default "
                     "before) makes false locks, the paper's filter at the default p^F hardly any.")


def _uniform_targets(preset: str, cfg: Config) -> dict:
    return {"targets": [{"kind": "uniform"}] * cfg.scenario(preset).n_targets}


def noprior_start(cfg: Config) -> Outputs:
    """Table 8: the maps start uniform; do the targets start from Table 7's priors or uniformly?"""
    from . import paper_values as P

    methods = ("greedy", "parallel", "csmtpe")
    starts = {"targets from the priors": lambda p: {}, "targets uniform": lambda p: _uniform_targets(p, cfg)}
    variants = {f"{m}, {st}": (m, (lambda p, f=f: {"maps.prior": "uniform", **f(p)})) for m in methods
                for st, f in starts.items()}
    out = _ablation(cfg, "ablation-noprior-start",
                    "Table 8: maps uniform, targets from Table 7's priors or uniform", variants,
                    "csmtpe, targets from the priors", P.CONFIGS,
                    "Every variant starts the UAVs' maps uniform (maps.prior = \"uniform\"); the targets start from "
                    "the priors of Table 7 (the same presets with a prior) or uniformly over the area.")
    rows = _rows_of(cfg, out)
    last = _steps(cfg)[-1]
    body = []
    for st in starts:
        cells, all_d = [], []
        for m in methods:
            d = [np.mean([x[f"found_{last}"] for x in _select(rows, preset=c, variant=f"{m}, {st}")]) - P.TABLE8[c][m]
                 for c in P.CONFIGS]
            all_d += d
            cells.append(f"{np.sqrt(np.mean(np.square(d))):.3f}")
        body.append([st] + cells + [f"{np.sqrt(np.mean(np.square(all_d))):.3f}"])
    dist = markdown_table(["targets start", *[f"{m}: RMS to Table 8" for m in methods], "all three"], body)
    note = (f"Distance to the paper's Table 8 (its step 100; ours at step {last}): root mean square over the five configurations of our mean "
            "minus the paper's. Parallel search does not read the maps, so its numbers depend only on where the "
            "targets start.")
    out.markdown += "\n" + dist + "\n" + note + "\n"
    md = cfg.out / "ablation-noprior-start" / "ablation-noprior-start.md"
    md.write_text(md.read_text() + "\n" + dist + "\n" + note + "\n")
    return out


def _rows_of(cfg: Config, out: Outputs) -> list[dict]:
    """The per-run rows an ablation wrote to its CSV."""
    import csv

    path = next(f for f in out.files if f.suffix == ".csv")
    with path.open() as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        for k, v in r.items():
            if k.startswith("found_") or k in ("seed",):
                r[k] = int(v)
    return rows


ABLATIONS = {
    "ablation-lambda-r": (lambda_r, "CSMTPE without J_R"),
    "ablation-lambda-h": (lambda_h, "CSMTPE without J_H"),
    "ablation-prediction": (prediction, "CSMTPE without Eq 10"),
    "ablation-false-alarms": (false_alarms, "per-UAV against per-cell false alarms"),
    "ablation-me-pso-revisits": (me_pso_revisits, "ME-PSO rejecting revisits, as Phung and Ha"),
    "ablation-motion-cost": (motion_cost, "the old motion cost with a free stay"),
    "ablation-rollout": (rollout, "shared against rollout evaluation (slow: rollout plans in seconds)"),
    "pf-sensitivity": (pf_sensitivity, "p^F for both false-alarm models"),
    "table3-pf": (table3_pf, "Table 3's lambda_R effect at higher false-alarm rates"),
    "ablation-false-lock": (false_lock, "a false lock: detach (convention iv) or resume"),
    "ablation-noprior-start": (noprior_start, "Table 8: targets from the priors or uniform, maps uniform"),
}
