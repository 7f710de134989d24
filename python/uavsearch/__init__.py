"""uavsearch: multi-UAV cooperative search of moving targets that perceive and
evade (Wang, Guo, Zou, Li, Intell Robot 2023), with a Rust core."""

import os as _os

# numpy's OpenBLAS starts a thread per core that spins waiting for work; the
# Rust core does the numerics, so in a process that imports uavsearch before
# numpy, OpenBLAS gets one thread (no spinning beside the core's threads).
# A value the user set is kept (docs/user-guide.md, "Threads").
_os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from . import model
from ._core import ModelError, PlannerError, ScenarioError, UavSearchError, WorldError
from ._core import __version__, pin_threads, threads_pinned
from .geo import area_from_geojson
from .mission import MissionResult, methods, run_mission
from .montecarlo.sweep import load_results
from .scenario import (
    AreaParams,
    BaselineParams,
    CommsParams,
    GeoRef,
    IgafaParams,
    MapParams,
    MotionParams,
    NoFlyZone,
    NormalPrior,
    PlannerParams,
    Scenario,
    SensingParams,
    UavParams,
    UniformPrior,
    load_scenario,
    preset_names,
)
from .world import CONTROLS, STAY, World

__all__ = [
    "__version__",
    "model",
    "UavSearchError",
    "ScenarioError",
    "WorldError",
    "ModelError",
    "PlannerError",
    "Scenario",
    "AreaParams",
    "BaselineParams",
    "CommsParams",
    "MotionParams",
    "NoFlyZone",
    "GeoRef",
    "area_from_geojson",
    "SensingParams",
    "UavParams",
    "MapParams",
    "IgafaParams",
    "PlannerParams",
    "NormalPrior",
    "UniformPrior",
    "load_scenario",
    "preset_names",
    "World",
    "run_mission",
    "MissionResult",
    "methods",
    "load_results",
    "CONTROLS",
    "STAY",
    "pin_threads",
    "threads_pinned",
]
