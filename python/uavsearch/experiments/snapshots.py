"""Fig 11: snapshots of one mission at k = 1, 19 and 40."""

from __future__ import annotations

from . import paper_values as P
from .common import Config, Outputs, markdown_table, write_markdown


def fig11(cfg: Config, seed: int = 0) -> Outputs:
    from ..mission import run_mission
    from ..plots.mission import plot_mission

    s = cfg.scenario("3v2")
    r = run_mission(s, "csmtpe", seed, steps=cfg.steps, record=True)
    wanted = [k for k in P.FIG11["steps"] if k <= r.steps_run] or [r.steps_run]
    out = Outputs("fig11")
    plot_mission(r, png := cfg.out / "fig11" / "fig11.png", wanted)
    locks = ", ".join("-" if f is None else str(f) for f in r.found_step)
    out.markdown = markdown_table(["", "ours (seed %d)" % seed, "paper"],
                                  [["steps shown", ", ".join(map(str, wanted)), ", ".join(map(str, P.FIG11["steps"]))],
                                   ["targets found at steps", locks, ", ".join(map(str, P.FIG11["locks"]))]])
    out.files += [png, write_markdown(cfg.out / "fig11" / "fig11.md", "Fig 11: one mission, the three maps",
                                      out.markdown)]
    return out
