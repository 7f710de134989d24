"""The experiments built from whole missions: Table 3, 4, 6, 7, 8 and Fig 12, 13, 14, 16.

Each writes a CSV with one row per run (found counts, censored times to find,
all found, the windows' coverage), a markdown table of our means beside the
paper's, a second table with paired differences, times, Wilson shares and
coverage (experiments.report), and a picture whose error bars are the
table's intervals.
"""

from __future__ import annotations

import numpy as np

from ..plots.experiments import (plot_configurations, plot_found_curve, plot_grouped_bars, plot_heatmap,
                                 plot_steps_bars, save)
from ..stats import mean_interval
from . import paper_values as P
from .common import STEPS, Config, Outputs, compare, markdown_table, small_n_note, write_csv, write_markdown
from .report import detail_table, run_metrics

STAR = "\\* ours differs from the paper (in brackets) by more than the 95% confidence interval."


def _limit(cfg: Config) -> int:
    return cfg.steps if cfg.steps is not None else 100


def _steps(cfg: Config) -> tuple[int, ...]:
    """The report steps 25, 50, 100, shrunk to the step limit in short runs."""
    return tuple(sorted({min(k, _limit(cfg)) for k in STEPS}))


def _paper_at(k: int, values: dict[int, float] | tuple) -> float | None:
    """The paper's value at step k, if the paper reports that step."""
    if isinstance(values, tuple):
        values = dict(zip(STEPS, values))
    return values.get(k)


def _rows(cfg: Config, res, specs: dict, keys: tuple[str, ...]) -> list[dict]:
    """One row per run: the spec's key values (seed last), then run_metrics."""
    rows = []
    for key_vals, sp in specs.items():
        row = dict(zip(keys, key_vals))
        row.update(run_metrics(res[sp.key], _limit(cfg), _steps(cfg)))
        rows.append(row)
    return rows


def _select(rows: list[dict], **match) -> list[dict]:
    return sorted((x for x in rows if all(x[k] == v for k, v in match.items())), key=lambda x: x["seed"])


def _n_targets(cfg: Config, preset: str) -> int:
    return cfg.scenario(preset).n_targets


def _finish(cfg: Config, out: Outputs, name: str, title: str, main: str, detail: str, note: str = "") -> None:
    out.markdown = main + "\n" + detail
    out.files.append(write_markdown(cfg.out / name / f"{name}.md", title, small_n_note(cfg) + out.markdown, note))


def table3(cfg: Config) -> Outputs:
    """The lambda_H x lambda_R sweep with PE-GA (Section 6.2)."""
    grid = [0.2, 0.5, 0.8]
    specs = {(h, r, seed): cfg.spec("3v2", "pe-ga", seed, options={"planner.lambda_h": h, "planner.lambda_r": r})
             for h in grid for r in grid for seed in cfg.seeds}
    res = cfg.sweep("table3", list(specs.values()))
    out = Outputs("table3")
    last = _steps(cfg)[-1]
    rows = _rows(cfg, res, specs, ("lambda_h", "lambda_r", "seed"))
    out.files.append(write_csv(cfg.out / "table3" / "table3.csv", rows))
    nt = _n_targets(cfg, "3v2")
    body, means = [], np.zeros((3, 3))
    for i, h in enumerate(grid):
        cells = []
        for j, r in enumerate(grid):
            vals = [x[f"found_{last}"] for x in _select(rows, lambda_h=h, lambda_r=r)]
            cells.append(compare(out, f"table3 lambda_H={h} lambda_R={r}", vals, P.TABLE3[(h, r)] if last == 100
                                 else None, 0, nt))
            means[i, j] = np.mean(vals)
        body.append([f"lambda_H = {h}"] + cells)
    main = markdown_table(["", *[f"lambda_R = {r}" for r in grid]], body)
    label = lambda h, r: f"lambda_H = {h}, lambda_R = {r}"  # noqa: E731
    groups = {label(h, r): _select(rows, lambda_h=h, lambda_r=r) for h in grid for r in grid}
    detail, _ = detail_table(groups, {k: label(0.5, 0.8) for k in groups}, {k: nt for k in groups}, last,
                             "the paper's choice, lambda_H = 0.5 and lambda_R = 0.8")
    _finish(cfg, out, "table3", f"Table 3: targets found at step {last}, PE-GA, {cfg.runs} runs", main, detail, STAR)
    paper = np.array([[P.TABLE3[(h, r)] for r in grid] for h in grid]) if last == 100 else None
    out.files.append(save(plot_heatmap(means, paper, grid, grid, "lambda_R", "lambda_H",
                                       f"Table 3: targets found at step {last} (PE-GA, mean of {cfg.runs} runs)"),
                          cfg.out / "table3" / "table3.png"))
    return out


def table4(cfg: Config) -> Outputs:
    """CSMTPE on the five configurations of Table 4 (and Fig 12's 3:2 curve)."""
    specs = {(c, seed): cfg.spec(c, "csmtpe", seed) for c in P.CONFIGS for seed in cfg.seeds}
    res = cfg.sweep("table4", list(specs.values()))
    out = Outputs("table4")
    rows = _rows(cfg, res, specs, ("config", "seed"))
    out.files.append(write_csv(cfg.out / "table4" / "table4.csv", rows))
    body, bars = [], {}
    for c in P.CONFIGS:
        sel, nt = _select(rows, config=c), _n_targets(cfg, c)
        cells = []
        for k in _steps(cfg):
            vals = [x[f"found_{k}"] for x in sel]
            cells.append(compare(out, f"table4 {P.LABELS[c]} step {k}", vals, _paper_at(k, P.TABLE4[c]), 0, nt))
            bars.setdefault(P.LABELS[c], {})[f"step {k}"] = mean_interval(vals, 0, nt, warn=False)
        body.append([P.LABELS[c]] + cells)
    main = markdown_table(["N_U:N_T", *[f"step {k}" for k in _steps(cfg)]], body)
    groups = {P.LABELS[c]: _select(rows, config=c) for c in P.CONFIGS}
    detail, _ = detail_table(groups, {}, {P.LABELS[c]: _n_targets(cfg, c) for c in P.CONFIGS}, _steps(cfg)[-1])
    _finish(cfg, out, "table4", f"Table 4: targets found by CSMTPE, {cfg.runs} runs", main, detail, STAR)
    paper = {P.LABELS[c]: {f"step {k}": _paper_at(k, P.TABLE4[c]) for k in _steps(cfg)} for c in P.CONFIGS}
    out.files.append(save(plot_grouped_bars(bars, "targets found", f"Table 4: CSMTPE, {cfg.runs} runs", paper),
                          cfg.out / "table4" / "table4.png"))
    return out


def fig12(cfg: Config) -> Outputs:
    """Targets found against the step, 3:2 (the same runs as Table 4's 3:2)."""
    specs = {("3v2", seed): cfg.spec("3v2", "csmtpe", seed) for seed in cfg.seeds}
    res = cfg.sweep("fig12", list(specs.values()))
    out = Outputs("fig12")
    curves = np.array([res[s.key]["found_per_step"] for s in specs.values()])
    rows = [{"seed": seed, "step": k, "found": int(v)} for (_, seed), curve in zip(specs, curves)
            for k, v in enumerate(curve)]
    out.files.append(write_csv(cfg.out / "fig12" / "fig12.csv", rows))
    nt = _n_targets(cfg, "3v2")
    body = [[f"step {k}", compare(out, f"fig12 step {k}", curves[:, k].tolist(), _paper_at(k, P.FIG12["found"]), 0, nt)]
            for k in _steps(cfg)]
    main = markdown_table(["", "targets found (paper)"], body)
    runs = _rows(cfg, res, specs, ("config", "seed"))
    detail, iv = detail_table({"3:2": runs}, {}, {"3:2": nt}, _steps(cfg)[-1])
    complete = iv["3:2"]["all"]
    note = (f"All targets found by the limit: {complete.fmt(0, percent=True)} (paper {P.FIG12['completion']:.0%}"
            f"{'; *' if complete.differs_from(P.FIG12['completion']) else ''}). " + STAR)
    _finish(cfg, out, "fig12", f"Fig 12: targets found, 3:2, {cfg.runs} runs", main, detail, note)
    bands = [mean_interval(curves[:, k], 0, nt, warn=False) for k in range(curves.shape[1])]
    out.files.append(save(plot_found_curve(curves, bands, P.FIG12["found"]), cfg.out / "fig12" / "fig12.png"))
    return out


def fig13(cfg: Config) -> Outputs:
    """The five configurations, with the positions when all targets were found."""
    specs = {(c, seed): cfg.spec(c, "csmtpe", seed) for c in P.CONFIGS for seed in cfg.seeds}
    res = cfg.sweep("fig13", list(specs.values()))
    out = Outputs("fig13")
    chosen, rows = {}, []
    for c in P.CONFIGS:
        # The first run in which every target was found (else the first run).
        runs = [(seed, res[specs[(c, seed)].key]) for seed in cfg.seeds]
        seed, r = next(((s, r) for s, r in runs if all(f is not None for f in r["found_step"])), runs[0])
        chosen[c] = (seed, r)
        rows.append({"config": c, "seed": seed, "all_found_step": r["steps_run"] if all(
            f is not None for f in r["found_step"]) else None})
    out.files.append(write_csv(cfg.out / "fig13" / "fig13.csv", rows))
    out.markdown = markdown_table(["N_U:N_T", "run shown (seed)", "all targets found at step"],
                                  [[P.LABELS[x["config"]], str(x["seed"]), str(x["all_found_step"] or "-")] for x in rows])
    out.files.append(write_markdown(cfg.out / "fig13" / "fig13.md", "Fig 13: the five configurations", out.markdown))
    out.files.append(save(plot_configurations({c: (cfg.scenario(c), r) for c, (_, r) in chosen.items()}),
                          cfg.out / "fig13" / "fig13.png"))
    return out


def fig14(cfg: Config) -> Outputs:
    """With and without motion prediction (Eq 10) on the five configurations."""
    specs = {(c, pred, seed): cfg.spec(c, "csmtpe", seed, options={"maps.predict": pred})
             for c in P.CONFIGS for pred in (True, False) for seed in cfg.seeds}
    res = cfg.sweep("fig14", list(specs.values()))
    out = Outputs("fig14")
    rows = _rows(cfg, res, specs, ("config", "prediction", "seed"))
    out.files.append(write_csv(cfg.out / "fig14" / "fig14.csv", rows))
    last = _steps(cfg)[-1]
    body, bars, groups, base, nts = [], {}, {}, {}, {}
    for c in P.CONFIGS:
        cells, nt = [], _n_targets(cfg, c)
        for pred, what in ((True, "with prediction"), (False, "without prediction")):
            sel = _select(rows, config=c, prediction=pred)
            vals = [x[f"found_{last}"] for x in sel]
            paper = P.TABLE4[c][-1] if pred and last == 100 else None
            cells.append(compare(out, f"fig14 {P.LABELS[c]} prediction={pred}", vals, paper, 0, nt))
            bars.setdefault(P.LABELS[c], {})[what] = mean_interval(vals, 0, nt, warn=False)
            key = f"{P.LABELS[c]} {what}"
            groups[key], base[key], nts[key] = sel, f"{P.LABELS[c]} with prediction", nt
        body.append([P.LABELS[c]] + cells)
    main = markdown_table(["N_U:N_T", "with Eq 10 (paper)", "without Eq 10"], body)
    detail, _ = detail_table(groups, base, nts, last, "the same configuration with prediction")
    _finish(cfg, out, "fig14", f"Fig 14: targets found at step {last}, with and without motion prediction, "
            f"{cfg.runs} runs", main, detail, "The paper gives Fig 14 as bars only; it reports that without "
            "prediction fewer targets are found. " + STAR)
    out.files.append(save(plot_grouped_bars(bars, f"targets found at step {last}",
                                            "Fig 14: with and without motion prediction"), cfg.out / "fig14" / "fig14.png"))
    return out


def _methods_table(cfg: Config, name: str, methods: tuple[str, ...], paper: dict, noprior: bool, title: str) -> Outputs:
    configs = tuple(f"{c}-noprior" if noprior else c for c in P.CONFIGS)
    specs = {(c, m, seed): cfg.spec(c, m, seed) for c in configs for m in methods for seed in cfg.seeds}
    res = cfg.sweep(name, list(specs.values()))
    out = Outputs(name)
    rows = _rows(cfg, res, specs, ("config", "method", "seed"))
    for x in rows:
        x["evaluations_per_step"] = int(np.mean(res[specs[(x["config"], x["method"], x["seed"])].key]["evaluations"] or [0]))
    out.files.append(write_csv(cfg.out / name / f"{name}.csv", rows))
    last = _steps(cfg)[-1]
    body, bars, marks, groups, base, nts = [], {}, {}, {}, {}, {}
    for c, b in zip(configs, P.CONFIGS):
        cells, nt = [], _n_targets(cfg, c)
        for m in methods:
            sel = _select(rows, config=c, method=m)
            vals = [x[f"found_{last}"] for x in sel]
            ref = paper[b].get(m) if last == 100 else None
            cells.append(compare(out, f"{name} {P.LABELS[b]} {m}", vals, ref, 0, nt))
            bars.setdefault(P.LABELS[b], {})[m] = mean_interval(vals, 0, nt, warn=False)
            marks.setdefault(P.LABELS[b], {})[m] = ref
            key = f"{P.LABELS[b]} {m}"
            groups[key], base[key], nts[key] = sel, f"{P.LABELS[b]} csmtpe", nt
        body.append([P.LABELS[b]] + cells)
    evals = {m: int(np.mean([x["evaluations_per_step"] for x in rows if x["method"] == m])) for m in methods}
    main = markdown_table(["N_U:N_T", *methods], body)
    detail, _ = detail_table(groups, base, nts, last, "CSMTPE on the same configuration")
    note = ("Candidates evaluated per planning step (equal budgets): " +
            ", ".join(f"{m} {evals[m]}" for m in methods) + ". " + STAR)
    _finish(cfg, out, name, f"{title}, targets found at step {last}, {cfg.runs} runs", main, detail, note)
    out.files.append(save(plot_grouped_bars(bars, f"targets found at step {last}", title, marks),
                          cfg.out / name / f"{name}.png"))
    if name == "table7":
        per_step = {P.LABELS[b]: {m: [mean_interval([x[f"found_{k}"] for x in _select(rows, config=c, method=m)], 0,
                                                    _n_targets(cfg, c), warn=False) for k in _steps(cfg)]
                                  for m in methods} for c, b in zip(configs, P.CONFIGS)}
        out.files.append(save(plot_steps_bars(per_step, _steps(cfg)), cfg.out / name / "fig16.png"))
    return out


def table6(cfg: Config) -> Outputs:
    return _methods_table(cfg, "table6", ("pe-ga", "me-pso", "csmtpe"), P.TABLE6, False,
                          "Table 6: optimizers (PE-GA, ME-PSO, IGAFA in CSMTPE)")


def table7(cfg: Config) -> Outputs:
    return _methods_table(cfg, "table7", ("greedy", "parallel", "csmtpe"), P.TABLE7, False,
                          "Table 7 and Fig 16: search methods")


def table8(cfg: Config) -> Outputs:
    return _methods_table(cfg, "table8", ("greedy", "parallel", "csmtpe"), P.TABLE8, True,
                          "Table 8: search methods without prior information")
