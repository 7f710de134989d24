"""The experiments of Section 6 and the ablations, one function each (see `registry.EXPERIMENTS`)."""

from .common import Config, Outputs
from .fig8 import run_fig8, write_fig8
from .registry import EXPERIMENTS, GROUPS, SECTION6, expand, run_experiment

__all__ = ["Config", "Outputs", "EXPERIMENTS", "GROUPS", "SECTION6", "expand", "run_experiment", "run_fig8", "write_fig8"]
