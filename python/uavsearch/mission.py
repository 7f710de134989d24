"""One mission (Table 2) from Python: a scenario, a method, a seed and options."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from . import _core, planner_ref
from . import planners as py_planners
from .provenance import code_version, run_version, with_fingerprint
from .replay.record import RecordWriter
from .scenario import Scenario


def methods() -> list[str]:
    """The method names ``run_mission`` and ``--method`` accept."""
    return list(_core.methods())


@dataclass
class MissionResult:
    """What one mission returns. Steps count from 0 (the start)."""

    method: str
    seed: int
    scenario: Scenario
    #: Targets found after each step, index 0 the start, carried to the step limit.
    found_per_step: np.ndarray
    #: The step at which each target was found, or None.
    found_step: list[int | None]
    #: Locks on cells that held no target.
    false_locks: int
    steps_run: int
    #: UAV mission cells at each step run, shape (steps_run + 1, N_U).
    trajectories: np.ndarray
    #: True target positions at each step run, shape (steps_run + 1, N_T, 2), metres.
    target_trajectories: np.ndarray
    #: Planning time of each step, milliseconds.
    planning_ms: np.ndarray
    #: Candidates proposed at each step (the optimizer's budget).
    evaluations: np.ndarray
    #: The convergence curve (best fitness per iteration) of each step.
    convergence: list[np.ndarray]
    #: Candidates proposed up to each point of each step's convergence curve.
    convergence_evaluations: list[np.ndarray]
    #: Per-step maps, positions, planned paths, alarms and false locks of
    #: steps 1..steps_run (only with ``record=True``).
    records: list[dict] = field(default_factory=list)
    #: The state at the start, step 0 (only with ``record=True``).
    start_record: dict | None = None
    #: The ``options`` the mission ran with (already applied to ``scenario``).
    options: dict[str, Any] = field(default_factory=dict)
    #: The record file written with ``record_to``, or None.
    record_path: Path | None = None
    #: The code version of the run (a Python planner's: with its sources and fingerprint, uavsearch.provenance).
    code_version: str = ""
    #: A Python planner's constructor arguments, and what its ``fingerprint()`` said (None: it has none).
    planner_args: dict[str, Any] = field(default_factory=dict)
    planner_fingerprint: str | None = None

    def record(self):
        """This mission as a :class:`uavsearch.replay.Record` (needs ``record=True``)."""
        from .replay import Record

        return Record.from_result(self)

    @property
    def n_found(self) -> int:
        return int(self.found_per_step[-1])

    def uav_xy(self) -> np.ndarray:
        """UAV trajectories in metres (cell centres), shape (steps_run + 1, N_U, 2)."""
        a = self.scenario.area
        nx = int(round(a.width / a.l_u))
        cells = self.trajectories
        return np.stack([(cells % nx + 0.5) * a.l_u, (cells // nx + 0.5) * a.l_u], axis=-1)

    def to_json_dict(self) -> dict[str, Any]:
        """The result as JSON-ready values, with what made it: the scenario's
        full values (options applied) and hash, the options, the code version."""
        import json

        from .provenance import code_version, scenario_hash

        planner = {"planner_args": self.planner_args} if self.planner_args else {}
        if self.planner_fingerprint is not None:
            planner["planner_fingerprint"] = self.planner_fingerprint
        return {
            "method": self.method,
            "seed": self.seed,
            "scenario": self.scenario.name,
            "scenario_values": json.loads(self.scenario.to_json()),
            "scenario_hash": scenario_hash(self.scenario.to_json()),
            "options": dict(self.options),
            "step_limit": int(len(self.found_per_step) - 1),
            "code_version": self.code_version or code_version(),
            **planner,
            "found_per_step": self.found_per_step.tolist(),
            "found_step": self.found_step,
            "false_locks": self.false_locks,
            "steps_run": self.steps_run,
            "planning_ms": [round(float(v), 3) for v in self.planning_ms],
            "evaluations": self.evaluations.tolist(),
            "evaluations_total": int(self.evaluations.sum()),
            "trajectories": self.trajectories.tolist(),
        }


def run_mission(
    scenario: Scenario | None = None,
    method: str = "csmtpe",
    seed: int = 0,
    *,
    steps: int | None = None,
    record: bool = False,
    record_to: str | Path | None = None,
    options: dict[str, Any] | None = None,
    progress: Callable[[int, int, int], None] | None = None,
    planner: Any = None,
    planner_args: dict[str, Any] | None = None,
) -> MissionResult:
    """Run the complete search process (Table 2).

    ``options`` override scenario fields by dotted name, e.g.
    ``{"igafa.n_p": 20, "planner.mode": "rollout"}``. ``progress`` is called
    after each step with ``(steps_run, limit, targets_found)``.

    ``record=True`` keeps every step's maps in ``result.records`` (about 70 KB
    a step on the paper's grid); ``record_to=PATH`` instead streams them, step
    by step, to a record file (``.npz`` with the scenario, method, seed and
    options; see :mod:`uavsearch.replay`) and keeps none in memory.

    ``planner`` is a Python planner (an object with ``plan(view)``, see
    :mod:`uavsearch.planners`) used instead of ``method``; ``method`` may also
    name one as ``"package.module:Class"`` or ``"path/to/file.py:Class"``,
    built with the constructor arguments ``planner_args``. It runs the same
    Table 2 process as the built-in methods. The result's ``method`` is the
    planner's label (:mod:`uavsearch.planner_ref`: its ``name`` and arguments),
    and its ``code_version`` includes the planner's sources and ``fingerprint()``.
    """
    s = scenario if scenario is not None else Scenario.paper()
    if options:
        s = s.replace(**options)
    keep = record or record_to is not None
    args = planner_ref.check_args(planner_args)
    target = method if planner is None and py_planners.is_planner_spec(method) else None
    if target is not None:
        planner = py_planners.load_planner(target, s, args)
    elif args and planner is not None:
        raise ValueError("planner_args: a planner object is built already (give its arguments to it)")
    elif args:
        raise ValueError(f"planner_args: the built-in method {method} takes no arguments")
    version, fingerprint = code_version(), None
    if planner is not None:
        fingerprint = py_planners.planner_fingerprint(planner)
        version = run_version(target, fingerprint) if target else with_fingerprint(version, fingerprint)
        method = py_planners.planner_label(planner, args)
        m = py_planners.external_mission(s, planner, seed, steps, keep)
        step = lambda: py_planners.plan_step(m, planner, s, seed, method)  # noqa: E731
    else:
        m = _core.Mission(s.to_json(), method, seed, steps, keep)
        step = m.step
    records: list[dict] = []
    start = m.snapshot() if keep else None
    made = {"code_version": version, "planner": target, "planner_args": args or None,
            "planner_fingerprint": fingerprint}
    writer = RecordWriter(record_to, s, method, seed, options, m.limit, made) if record_to is not None else None
    try:
        if writer is not None:
            writer.add(start, found=0)
        while step():
            for rec in m.take_records():
                if writer is not None:
                    writer.add(rec, found=m.found)
                if record:
                    records.append(rec)
            if progress is not None:
                progress(m.steps_run, m.limit, m.found)
    except BaseException:
        if writer is not None:
            writer.discard()
        raise
    r = m.result()
    if writer is not None:
        writer.close(r["found_step"], r["false_locks"], r["steps_run"], r["planning_ms"])
    return MissionResult(
        method=method,
        seed=int(seed),
        scenario=s,
        found_per_step=r["found_per_step"],
        found_step=list(r["found_step"]),
        false_locks=int(r["false_locks"]),
        steps_run=int(r["steps_run"]),
        trajectories=r["trajectories"],
        target_trajectories=r["target_trajectories"],
        planning_ms=r["planning_ms"],
        evaluations=r["evaluations"],
        convergence=list(r["convergence"]),
        convergence_evaluations=list(r["convergence_evaluations"]),
        records=records,
        start_record=start if record else None,
        options=dict(options or {}),
        record_path=writer.path if writer is not None else None,
        code_version=version,
        planner_args=args,
        planner_fingerprint=fingerprint,
    )
