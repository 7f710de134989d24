"""Table 5: the planning time of PE-GA, ME-PSO and CSMTPE over N_U x N_K."""

from __future__ import annotations

import numpy as np

from . import paper_values as P
from ..plots.experiments import plot_timing, save
from .common import Config, Outputs, interval, markdown_table, small_n_note, write_csv, write_markdown

METHODS = ("pe-ga", "me-pso", "csmtpe")
PRESET = {3: "3v2", 6: "6v2"}


def table5(cfg: Config) -> Outputs:
    steps = min(cfg.steps or 5, 5)
    specs = {(n_u, n_k, m, seed): cfg.spec(PRESET[n_u], m, seed, options={"planner.horizon": n_k}, steps=steps)
             for n_u in (3, 6) for n_k in (10, 20) for m in METHODS for seed in cfg.seeds}
    res = cfg.sweep("table5", list(specs.values()))
    out = Outputs("table5")
    rows = [{"n_u": n_u, "n_k": n_k, "method": m, "seed": seed,
             "planning_ms": float(np.mean(res[sp.key]["planning_ms"]))} for (n_u, n_k, m, seed), sp in specs.items()]
    out.files.append(write_csv(cfg.out / "table5" / "table5.csv", rows))
    body, bars, marks = [], {}, {}
    for n_u in (3, 6):
        for n_k in (10, 20):
            cells = []
            for m in METHODS:
                iv = interval([x["planning_ms"] for x in rows if (x["n_u"], x["n_k"], x["method"]) == (n_u, n_k, m)], 0)
                paper = P.TABLE5[(n_u, n_k)][m]
                cells.append(f"{iv.fmt(1)} ms ({paper} s, {paper * 1e3 / iv.estimate:.0f}x)")
                bars.setdefault(f"{n_u}, {n_k}", {})[m] = iv
                marks.setdefault(f"{n_u}, {n_k}", {})[m] = paper * 1e3
            body.append([str(n_u), str(n_k)] + cells)
    out.markdown = markdown_table(["N_U", "N_K", *METHODS], body)
    mode = cfg.scenario("3v2").planner.mode
    out.files.append(write_markdown(
        cfg.out / "table5" / "table5.md", f"Table 5: planning time per step ({mode} mode, first {steps} steps, "
        f"{cfg.runs} runs)", small_n_note(cfg) + out.markdown,
        "In brackets: the paper's MATLAB time on a Ryzen 7 4800HS and how many times faster we are. "
        "Runs share the machine's cores, one planning thread each."))
    out.files.append(save(plot_timing(bars, marks), cfg.out / "table5" / "table5.png"))
    return out
