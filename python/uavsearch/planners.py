"""Planners written in Python, run under the same rules as the built-in methods.

A planner is any object with ``plan(view)``: each step it is handed a
read-only :class:`MissionView` of the mission and returns one control (0..8)
for each UAV in ``view.searching``, in that order (or a :class:`PlanResult`
that also reports its plan, budget and convergence). The mission is the core's
Table 2 with outside controls: the trackers' moves, the world's step, the lock
rule, the bookkeeping and the records are the built-in missions' code, so a
Python planner's results compare with CSMTPE's.

``uavsearch.run_mission(scenario, planner=obj)`` runs one; on the command line,
``uavsearch run --method package.module:Class`` (or ``path/to/file.py:Class``,
with ``--planner-arg key=value`` for its constructor). Optional hooks:
``reset(scenario, seed)`` is called before the first step, ``name`` names the
method in results (:mod:`uavsearch.planner_ref`: with its arguments), and
``fingerprint()`` says what the planner reads (e.g. the hash of a checkpoint),
so that its runs are keyed by it.
"""

from __future__ import annotations

import importlib
import importlib.util
import inspect
import numbers
import os
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from importlib.machinery import PathFinder
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from . import _core, planner_ref
from ._core import PlannerError
from .errors import UserCodeError
from .provenance import is_local
from .scenario import Scenario
from .world import World


@dataclass
class PlanResult:
    """What ``plan(view)`` may return instead of a bare list of controls."""

    #: The next control of each searching UAV, in ``view.searching`` order.
    controls: Sequence[int]
    #: The whole plan over the horizon, shape (N_S, N_K), controls in [0, 8], for records (optional).
    plan: Any = None
    #: Candidates evaluated this step (the optimizer's budget used), in [0, 2**63 - 1].
    evaluations: int = 0
    #: The best objective after each iteration (finite), and the candidates up
    #: to each (as many, in [0, 2**63 - 1], never decreasing).
    convergence: Sequence[float] = ()
    convergence_evaluations: Sequence[int] = ()


class Planner(Protocol):
    def plan(self, view: "MissionView") -> Sequence[int] | PlanResult: ...


def _readonly(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


class MissionView:
    """The mission at one step, read-only: what a planner may look at.

    Maps and positions are copies made for this step; ``world`` is a copy of
    the whole world (stepping it changes nothing in the mission, so it serves
    rollouts). ``objective``, ``decode_priority`` and ``problem`` are the
    built-in MPC's objective (Eq 25), priority decoder (Section 5.1.1) and
    batched problem (see :mod:`uavsearch.optimize`).
    """

    def __init__(self, mission, scenario: Scenario, seed: int):
        self._m = mission
        self.scenario = scenario
        self.seed = int(seed)
        #: The step k being planned (0-based): the mission has run k steps.
        self.step: int = mission.steps_run
        #: The UAVs that search this step, in the order controls are expected.
        self.searching: tuple[int, ...] = tuple(mission.searching)
        #: Which target each UAV tracks (None: it searches), Table 2's state.
        self.tracking: tuple[int | None, ...] = tuple(mission.tracking)
        self.limit: int = mission.limit

    @cached_property
    def world(self) -> World:
        """A copy of the world at this step."""
        return World._wrap(self._m.world(), self.scenario, self.seed)

    @property
    def probability(self) -> np.ndarray:
        """p on the fine grid, (M_y, M_x)."""
        return _readonly(self.world.probability)

    @property
    def existence(self) -> np.ndarray:
        """P(T_rc) of Eq 7 on the mission grid, (N_y, N_x)."""
        return _readonly(self.world.existence)

    @property
    def certainty(self) -> np.ndarray:
        """chi on the mission grid, (N_y, N_x)."""
        return _readonly(self.world.certainty)

    @property
    def response(self) -> np.ndarray:
        """psi on the mission grid, (N_y, N_x)."""
        return _readonly(self.world.response)

    @property
    def uav_cells(self) -> np.ndarray:
        """Every UAV's mission cell (``row * N_x + col``), (N_U,)."""
        return _readonly(self.world.uav_cells)

    @property
    def uav_positions(self) -> np.ndarray:
        """Every UAV's position (cell centre), (N_U, 2), metres."""
        return _readonly(self.world.uav_positions)

    @property
    def last_controls(self) -> list[int]:
        return self.world.last_controls

    def legal_controls(self, uav: int, cells=None) -> list[int]:
        """The legal controls of UAV ``uav`` given where the UAVs stand
        (``cells``: every UAV's cell, default: now): inside the grid and off
        the others' cells, by the core's one rule. A planner that moves UAVs
        one after the other passes the cells with the earlier moves made; two
        UAVs may not end in one cell."""
        def whole(v, what):
            if isinstance(v, (bool, np.bool_)) or not isinstance(v, numbers.Integral):
                raise PlannerError(f"legal_controls: {what} = {v!r} is not an integer")
            if not 0 <= int(v) < 2**63:  # the core checks the ranges (below 2**63 it takes the value to check)
                raise PlannerError(f"legal_controls: {what} = {int(v)} is out of range: uav must be in "
                                   f"[0, {len(self.tracking)}) and cells one mission cell index >= 0 per UAV")
            return int(v)

        return list(self._m.legal_controls(whole(uav, "uav"),
                                           None if cells is None else [whole(c, "cells[i]") for c in cells]))

    def env_observation(self, layout: str = "central", window: int | None = None, maps: str | None = None) -> np.ndarray:
        """What the learning envs observe now (:mod:`uavsearch.env.spaces`), by
        their own code: float32 (3 + N_U, N_y, N_x) for ``"central"``
        (:class:`~uavsearch.env.SearchEnv`), (N_U, C, H, W) for ``"agents"``;
        ``maps`` as the PettingZoo env's (with ``[comms]``: each agent's own
        maps, or ``"shared"``; None: the envs' default, own)."""
        return _readonly(self._m.observe(layout, window, maps))

    def env_masks(self) -> np.ndarray:
        """The envs' action masks now, int8 (N_U, 9) (a non-searching UAV's: stay alone)."""
        return _readonly(self._m.masks_i8())

    def requested_controls(self, requested: Sequence[int], invalid_action: str | None = None) -> list[int]:
        """The controls of ``searching`` from one requested control per UAV,
        resolved UAV after UAV exactly as an env step resolves them
        (``invalid_action`` as the envs'; None: their default, stay)."""
        return list(self._m.requested_controls([int(u) for u in requested], invalid_action))

    @property
    def left(self) -> tuple[bool, ...]:
        """Which UAVs have left the mission (their endurance spent)."""
        return tuple(self._m.left)

    def objective(self, plan, *, mode: str | None = None, driving=None) -> float:
        """J (Eq 25) of a plan for the searching UAVs, shape (N_S, N_K)."""
        return self.world.objective(plan, searching=self.searching, mode=mode, driving=driving)

    def decode_priority(self, genes) -> np.ndarray:
        """The plan (N_S, N_K) a priority list of mission cells decodes to."""
        return self.world.decode_priority(genes, searching=self.searching)

    def problem(self, previous: dict[int, Sequence[int]] | None = None):
        """The built-in MPC's problem of this step, for batches of candidates
        (``uavsearch._core.BridgeProblem``). ``previous`` ({uav: last step's
        best plan}) drives the shared mode's prediction, as in the built-in MPC."""
        prev = None if previous is None else {int(k): [int(u) for u in v] for k, v in previous.items()}
        return self._m.bridge(prev)

    @property
    def budget(self) -> int:
        """The candidates every built-in optimizer gets per step (IGAFA's budget, Table 1)."""
        return _core.evaluation_budget(self.scenario.to_json())


def planner_name(planner: Any) -> str:
    return str(getattr(planner, "name", None) or type(planner).__name__)


def _controls(out: Any, view: MissionView, name: str) -> tuple[list[int], PlanResult]:
    """The controls a planner returned, checked for type (the core checks the
    count, the range and the moves, naming the step, the UAV and the control)."""
    res = out if isinstance(out, PlanResult) else PlanResult(controls=out)
    c = res.controls
    if isinstance(c, np.ndarray):
        c = c.reshape(-1).tolist() if c.ndim <= 1 else None
    if isinstance(c, (str, bytes)) or not isinstance(c, Sequence):
        raise PlannerError(f"step {view.step}: planner {name} returned {type(res.controls).__name__}: "
                           f"expected one control per searching UAV {list(view.searching)}")
    out_c = []
    for i, u in enumerate(c):
        uav = view.searching[i] if i < len(view.searching) else i
        if isinstance(u, (bool, np.bool_)) or not isinstance(u, numbers.Integral):
            raise PlannerError(f"step {view.step}: control {u!r} for UAV {uav} is not an integer: must be an integer in [0, 8]")
        if not -(2**63) <= int(u) < 2**63:  # the core names the UAV and the range; it takes 64-bit integers
            raise PlannerError(f"step {view.step}: control {int(u)} for UAV {uav} is out of range: must be an integer "
                               "in [0, 8]")
        out_c.append(int(u))
    return out_c, res


def _plan_values(res: PlanResult, view: MissionView) -> list[int] | None:
    if res.plan is None:
        return None
    p = np.asarray(res.plan)
    if p.ndim != 2 or p.shape[0] != len(view.searching) or not np.issubdtype(p.dtype, np.integer):
        raise PlannerError(f"step {view.step}: PlanResult.plan: expected integers of shape (N_S, N_K) = ({len(view.searching)}, N_K), "
                           f"got {p.dtype} of shape {p.shape}")
    if p.size and not (0 <= p.min() and p.max() <= 8):  # here: the core takes 64-bit integers, uint64 may not fit
        raise PlannerError(f"step {view.step}: PlanResult.plan: expected controls in [0, 8], got values in [{p.min()}, {p.max()}]")
    return p.reshape(-1).tolist()


def plan_step(mission, planner: Any, scenario: Scenario, seed: int, name: str) -> bool:
    """One step of an external core mission with a Python planner. False once it has ended."""
    if mission.finished:
        return False
    view = MissionView(mission, scenario, seed)
    t0 = time.perf_counter()
    try:
        out = planner.plan(view) if view.searching else []
    except (PlannerError, KeyboardInterrupt):
        raise
    except Exception as e:  # noqa: BLE001 - the user's planner raised: say which, where, in which run
        raise UserCodeError(f"planner {name} raised {_what(e)} in plan() at step {view.step} "
                            f"(scenario {scenario.name!r}, seed {seed})") from e
    ms = (time.perf_counter() - t0) * 1e3
    controls, res = _controls(out, view, name)
    curve, curve_evals = _convergence(res, view)
    return mission.step_with(controls, ms, _count(res.evaluations, "PlanResult.evaluations", view), curve, curve_evals,
                             _plan_values(res, view))


# The largest count a planner may report: the results hold counts as int64.
COUNT_MAX = 2**63 - 1
COUNT_RANGE = "[0, 2**63 - 1]"


def _count(v: Any, what: str, view: MissionView) -> int:
    """A count a planner reported: an integer the results' int64 columns hold."""
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, numbers.Integral) or not 0 <= int(v) <= COUNT_MAX:
        raise PlannerError(f"step {view.step}: {what} = {v!r} is out of range: must be an integer in {COUNT_RANGE}")
    return int(v)


def _convergence(res: PlanResult, view: MissionView) -> tuple[list[float], list[int]]:
    """The convergence curve a planner reported, checked: finite real numbers,
    and as many candidate counts (integers >= 0, never decreasing) as points."""
    where = f"step {view.step}: PlanResult"
    try:
        curve = np.asarray(res.convergence)
        evals = np.asarray(res.convergence_evaluations)
    except (TypeError, ValueError) as e:
        raise PlannerError(f"{where}.convergence: expected numbers: {e}") from None
    if curve.size and (curve.ndim != 1 or curve.dtype.kind not in "iuf" or not np.isfinite(curve).all()):
        raise PlannerError(f"{where}.convergence: expected finite real numbers, one per iteration "
                           f"(got {curve.dtype} of shape {curve.shape}{', with NaN or inf' if curve.dtype.kind == 'f' else ''})")
    if evals.size and (evals.ndim != 1 or evals.dtype.kind not in "iu" or (evals < 0).any() or (evals > COUNT_MAX).any()
                       or (np.diff(evals.astype(np.int64)) < 0).any()):
        raise PlannerError(f"{where}.convergence_evaluations: expected integers in {COUNT_RANGE} that never decrease "
                           f"(got {evals.dtype} of shape {evals.shape})")
    if evals.size != curve.size and evals.size:
        raise PlannerError(f"{where}: {curve.size} convergence values but {evals.size} convergence_evaluations "
                           "(give one count per value, or none)")
    return [float(v) for v in curve.reshape(-1)], [int(v) for v in evals.reshape(-1)]


def external_mission(scenario: Scenario, planner: Any, seed: int, steps: int | None, record: bool):
    """The core mission for a Python planner, with its ``reset`` hook called."""
    m = _core.Mission.external(scenario.to_json(), seed, steps, record)  # the core checks seed and steps
    if hasattr(planner, "reset"):
        try:
            planner.reset(scenario, int(seed))
        except (PlannerError, KeyboardInterrupt):
            raise
        except Exception as e:  # noqa: BLE001
            raise UserCodeError(f"planner {planner_name(planner)} raised {_what(e)} in reset() "
                                f"(scenario {scenario.name!r}, seed {seed})") from e
    return m


def _import_planner_module(mod_name: str):
    """Import a planner's module: from ``sys.path`` as it stands, or, when its
    top-level module or package is not found there, that one module or
    package from the current folder (nothing else of the folder: a
    ``pandas.py`` beside it is never imported in place of pandas)."""
    top = mod_name.split(".")[0]
    if is_local(mod_name):
        spec = PathFinder.find_spec(top, [os.getcwd()])
        module = importlib.util.module_from_spec(spec)
        sys.modules[top] = module
        try:
            spec.loader.exec_module(module)
        except BaseException:
            sys.modules.pop(top, None)
            raise
    return importlib.import_module(mod_name)


def _import_planner_file(path: str):
    """Import a planner's file (``path/to/file.py``, relative to the current
    folder) as a module of its own, named for its resolved path; its folder is
    not put on ``sys.path``. The module is loaded again when the file changed."""
    file = Path(path)
    if file.suffix != ".py" or not file.is_file():
        raise ImportError("it is not a .py file" if file.exists() else "it does not exist")
    resolved = file.resolve()
    name = f"uavsearch_planner_file_{planner_ref.file_module_name(resolved)}"
    stamp = (resolved.stat().st_mtime_ns, resolved.stat().st_size)
    mod = sys.modules.get(name)
    if mod is not None and getattr(mod, "__uavsearch_stamp__", None) == stamp:
        return mod
    spec = importlib.util.spec_from_file_location(name, resolved)
    module = importlib.util.module_from_spec(spec)
    module.__uavsearch_stamp__ = stamp
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
    except BaseException:
        sys.modules.pop(name, None)
        raise
    return module


def load_planner(spec: str, scenario: Scenario | None = None, args: dict[str, Any] | None = None) -> Any:
    """A planner from ``package.module:Class`` or ``path/to/file.py:Class``
    (or a function returning one): a module importable from ``sys.path`` or a
    module or package in the current folder, or a file. Called with the
    constructor arguments ``args`` (``--planner-arg``), and ``scenario=`` if it
    takes it. An error in the planner's own code (its import, its constructor)
    is a :class:`UserCodeError` naming the planner."""
    where, attr = planner_ref.split(spec)
    args = planner_ref.check_args(args)
    try:
        mod = _import_planner_file(where) if planner_ref.is_file(spec) else _import_planner_module(where)
    except ImportError as e:
        what = "file" if planner_ref.is_file(spec) else "module"
        raise PlannerError(f"method {spec!r}: cannot import {what} {where!r}: {e}") from None
    except Exception as e:  # noqa: BLE001 - the user's module raised while it was imported
        raise UserCodeError(f"planner {spec}: importing {where} raised {_what(e)}") from e
    target = getattr(mod, attr, None)
    if target is None:
        raise PlannerError(f"method {spec!r}: {where!r} has no attribute {attr!r}")
    try:
        params = inspect.signature(target).parameters
    except (TypeError, ValueError):
        params = {}
    try:
        obj = target(**args, scenario=scenario) if "scenario" in params else target(**args)
    except Exception as e:  # noqa: BLE001
        given = f" with {planner_ref.args_json(args)}" if args else ""
        raise UserCodeError(f"planner {spec}: {attr}(){given} raised {_what(e)}") from e
    if not callable(getattr(obj, "plan", None)):
        raise PlannerError(f"method {spec!r}: {attr} gives a {type(obj).__name__} without a plan(view) method")
    return obj


def planner_label(planner: Any, args: dict[str, Any] | None = None) -> str:
    """The method label of a planner's runs (:func:`uavsearch.planner_ref.label`)."""
    return planner_ref.label(planner_name(planner), args)


def planner_fingerprint(planner: Any) -> str | None:
    """What the planner's own ``fingerprint()`` says of the inputs it reads
    (e.g. the hash of its checkpoint), None when it defines none; part of its
    runs' key (:func:`uavsearch.provenance.run_version`)."""
    fp = getattr(planner, "fingerprint", None)
    if fp is None:
        return None
    try:
        value = fp() if callable(fp) else fp
    except Exception as e:  # noqa: BLE001 - the user's planner raised
        raise UserCodeError(f"planner {planner_name(planner)} raised {_what(e)} in fingerprint()") from e
    if not isinstance(value, str) or not value:
        raise PlannerError(f"planner {planner_name(planner)}: fingerprint() returned {type(value).__name__} "
                           f"{value!r:.60}: expected a non-empty string (e.g. the SHA-256 of its checkpoint)")
    return value


def _what(e: BaseException) -> str:
    """An exception as one short line: its type and message."""
    text = " ".join(str(e).split())
    return f"{type(e).__name__}: {text[:300]}" if text else type(e).__name__


def is_planner_spec(method: str) -> bool:
    return planner_ref.is_planner(method)
