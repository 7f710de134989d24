"""A run of a Monte Carlo sweep: (scenario, method, parameters, seed), and the
code version it is computed with; a method resolved for runs (:class:`Method`:
its label, its constructor arguments, its code version with what its
``fingerprint()`` says)."""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from typing import Any

from .. import planner_ref
from ..planners import load_planner, planner_fingerprint, planner_label
from ..provenance import code_version as _code_version
from ..provenance import run_version, scenario_hash


@dataclass(frozen=True)
class RunSpec:
    """One mission to run. Two specs with the same scenario values, method,
    seed, step limit, detail and code version have the same key, so
    experiments and sweeps share runs; a run from another code version has
    another key (the same ``run_id``), so it is never reused."""

    #: The full scenario as JSON (parameters applied).
    scenario_json: str
    method: str
    seed: int
    #: Step limit (None: the scenario's).
    steps: int | None = None
    #: Keep the first planning step's convergence curve (Fig 9, 10, 15).
    keep_convergence: bool = False
    #: A label for reports: what varies in this experiment (not part of the key).
    label: dict[str, Any] = field(default_factory=dict, compare=False, hash=False)
    #: The code version the run is computed with (uavsearch.provenance).
    code_version: str = field(default_factory=_code_version)
    #: A planning problem drawn from a mission instead of a mission: {"step": k,
    #: "driver": method, "plan_options": {...}}: the driver method's mission on
    #: this scenario and seed is run to step k, and `method` then plans once
    #: from that state with `plan_options` (World.plan_once). None: a mission.
    situation: dict[str, Any] | None = field(default=None, hash=False)
    #: A Python planner's constructor arguments (part of the run's identity when given).
    planner_args: dict[str, Any] = field(default_factory=dict, hash=False)
    #: The method's label in results (:mod:`uavsearch.planner_ref`; None: ``method``). Not part of the key.
    method_label: str | None = field(default=None, compare=False, hash=False)
    #: What the planner's ``fingerprint()`` said (its hash is in ``code_version``), for the results.
    fingerprint: str | None = field(default=None, compare=False, hash=False)

    @property
    def label_text(self) -> str:
        """The method label of this run's results."""
        return self.method_label or self.method

    @property
    def run_id(self) -> str:
        """The run's identity without the code version (the key of stores made before it was keyed by)."""
        ident = {"scenario": json.loads(self.scenario_json), "method": self.method, "seed": self.seed,
                 "steps": self.steps, "convergence": self.keep_convergence}
        if self.situation is not None:  # missions keep the keys they had
            ident["situation"] = self.situation
        if self.planner_args:  # so do planners without arguments
            ident["planner_args"] = self.planner_args
        body = json.dumps(ident, sort_keys=True)
        return hashlib.sha256(body.encode()).hexdigest()[:32]

    @property
    def key(self) -> str:
        """The store key: the run's identity and the code version."""
        return hashlib.sha256(f"{self.run_id}|{self.code_version}".encode()).hexdigest()[:32]

    @property
    def scenario_name(self) -> str:
        return json.loads(self.scenario_json)["name"]

    @property
    def scenario_hash(self) -> str:
        return scenario_hash(self.scenario_json)

    def to_dict(self) -> dict[str, Any]:
        """The spec as workers receive it."""
        return {"scenario_json": self.scenario_json, "method": self.method, "seed": self.seed, "steps": self.steps,
                "keep_convergence": self.keep_convergence, "situation": self.situation, "label": self.label,
                "code_version": self.code_version, "planner_args": self.planner_args,
                "method_label": self.method_label, "fingerprint": self.fingerprint}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> "RunSpec":
        return cls(d["scenario_json"], d["method"], d["seed"], d.get("steps"), d.get("keep_convergence", False),
                   d.get("label", {}), d.get("code_version") or _code_version(), situation=d.get("situation"),
                   planner_args=dict(d.get("planner_args") or {}), method_label=d.get("method_label"),
                   fingerprint=d.get("fingerprint"))

    def to_stored(self) -> dict[str, Any]:
        """The spec as the store keeps it: one JSON object (the scenario is an object in it, not a string)."""
        out = {"scenario": json.loads(self.scenario_json), "method": self.method, "seed": self.seed,
               "steps": self.steps, "keep_convergence": self.keep_convergence, "label": self.label,
               "code_version": self.code_version}
        if self.situation is not None:
            out["situation"] = self.situation
        for k in ("planner_args", "method_label", "fingerprint"):
            if getattr(self, k):
                out[k] = getattr(self, k)
        return out

    @classmethod
    def from_stored(cls, d: dict[str, Any], code_version: str | None = None) -> "RunSpec":
        """A spec from the store's ``spec`` column (also the older form, with the scenario as a JSON string)."""
        if "scenario" in d:
            scenario = json.dumps(d["scenario"], separators=(",", ":"))
        else:
            scenario = d["scenario_json"]
        version = d.get("code_version") or code_version or "unknown"
        return cls(scenario, d["method"], int(d["seed"]), d.get("steps"), bool(d.get("keep_convergence", False)),
                   dict(d.get("label") or {}), version, situation=d.get("situation"),
                   planner_args=dict(d.get("planner_args") or {}), method_label=d.get("method_label"),
                   fingerprint=d.get("fingerprint"))


@dataclass(frozen=True)
class Method:
    """A method resolved for runs: a built-in name, or a Python planner
    (``package.module:Class`` or ``path/to/file.py:Class``) with its
    constructor arguments, built once to read its label and fingerprint."""

    method: str
    args_json: str = "{}"
    label: str = ""
    version: str = ""
    fingerprint: str | None = None

    @property
    def args(self) -> dict[str, Any]:
        return json.loads(self.args_json)

    @classmethod
    def resolve(cls, method: "str | Method | tuple", planner_args: dict | None = None, scenario=None) -> "Method":
        """``method`` as text (with ``planner_args``), a (text, args) pair, or
        a Method already resolved. A planner is built here (with ``scenario``,
        if its constructor takes it), so that an error in it shows now."""
        if isinstance(method, Method):
            return method
        if isinstance(method, (tuple, list)):
            if len(method) != 2 or planner_args:
                raise ValueError(f"method {method!r}: give a planner with arguments as (\"module:Class\", {{...}})")
            method, planner_args = method
        if not isinstance(method, str):
            raise ValueError(f"method {method!r}: expected a method name or module:Class")
        args = planner_ref.check_args(planner_args)
        if not planner_ref.is_planner(method):
            if args:
                raise ValueError(f"planner_args: the built-in method {method} takes no arguments")
            return cls(method, "{}", method, run_version(method))
        planner = load_planner(method, scenario, args)
        fp = planner_fingerprint(planner)
        return cls(method, planner_ref.args_json(args), planner_label(planner, args), run_version(method, fp), fp)


def make_spec(scenario, method: "str | Method | tuple", seed: int, *, steps: int | None = None,
              options: dict | None = None, keep_convergence: bool = False, label: dict | None = None,
              situation: dict | None = None, planner_args: dict | None = None) -> RunSpec:
    """A spec from a Scenario and dotted-name overrides. ``method`` is a name,
    ``module:Class`` or ``path/to/file.py:Class`` with ``planner_args``, or a
    :class:`Method` (resolve it once for many specs: a planner is built on each
    resolution)."""
    s = scenario.replace(**options) if options else scenario
    m = Method.resolve(method, planner_args, s)
    return RunSpec(s.to_json(), m.method, int(seed), steps, keep_convergence, dict(label or {}), m.version,
                   situation=situation, planner_args=m.args,
                   method_label=m.label if m.label != m.method else None, fingerprint=m.fingerprint)
