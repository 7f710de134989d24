"""The experiments of Section 6, by name: `uavsearch reproduce NAME`."""

from __future__ import annotations

from collections.abc import Callable

from .ablations import ABLATIONS
from .calibration import calibrate_pf
from .comms import COMMS
from .situations import fig15_situations
from .common import Config, Outputs
from .fig8 import fig8
from .missions import fig12, fig13, fig14, table3, table4, table6, table7, table8
from .optimizers import fig9, fig10, fig15
from .snapshots import fig11
from .timing import table5

EXPERIMENTS: dict[str, tuple[Callable[[Config], Outputs], str]] = {
    "fig8": (fig8, "prediction of the probability map, three scenarios"),
    "table3": (table3, "the lambda_H x lambda_R sweep, with PE-GA"),
    "fig9": (fig9, "A_IT x B_IT"),
    "fig10": (fig10, "eta_W"),
    "fig11": (fig11, "snapshots of one mission at k = 1, 19 and 40"),
    "fig12": (fig12, "40 runs of 3:2: targets found against the step"),
    "table4": (table4, "the five configurations"),
    "fig13": (fig13, "the five configurations, with the positions when all targets were found"),
    "fig14": (fig14, "with and without motion prediction"),
    "fig15": (fig15, "optimizer convergence"),
    "table5": (table5, "the planning time"),
    "table6": (table6, "the optimizers"),
    "table7": (table7, "the search methods (and Fig 16)"),
    "table8": (table8, "no prior"),
}
#: The experiments of Section 6 (run by ``reproduce all``).
SECTION6 = tuple(EXPERIMENTS)
EXPERIMENTS.update(ABLATIONS)
EXPERIMENTS["calibrate-pf"] = (calibrate_pf, "p^F fitted to Table 4 with the paper's filter (the presets' value)")
EXPERIMENTS["fig15-situations"] = (fig15_situations, "Fig 15 over many situations drawn from missions")
EXPERIMENTS.update(COMMS)
#: Names that run several experiments.
GROUPS: dict[str, tuple[str, ...]] = {"all": SECTION6, "ablations": (*ABLATIONS, "calibrate-pf", "fig15-situations"),
                                      "comms": tuple(COMMS)}


def expand(name: str) -> list[str]:
    """The experiments a name stands for (a group or one experiment)."""
    if name in GROUPS:
        return list(GROUPS[name])
    if name not in EXPERIMENTS:
        raise ValueError(f"unknown experiment {name!r}: choose one of {', '.join(EXPERIMENTS)}, or "
                         f"{' or '.join(GROUPS)}")
    return [name]


def run_experiment(name: str, cfg: Config) -> Outputs:
    from .. import _core

    expand(name)
    _core.check_int("runs", cfg.runs)  # seeds 0..runs-1 are listed before the sweep
    cfg.out.mkdir(parents=True, exist_ok=True)
    return EXPERIMENTS[name][0](cfg)
