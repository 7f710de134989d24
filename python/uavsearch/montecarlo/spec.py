"""A run of a Monte Carlo sweep: (scenario, method, parameters, seed), and the
code version it is computed with."""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from typing import Any

from ..provenance import code_version as _code_version
from ..provenance import scenario_hash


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

    @property
    def run_id(self) -> str:
        """The run's identity without the code version (the key of stores made before it was keyed by)."""
        ident = {"scenario": json.loads(self.scenario_json), "method": self.method, "seed": self.seed,
                 "steps": self.steps, "convergence": self.keep_convergence}
        if self.situation is not None:  # missions keep the keys they had
            ident["situation"] = self.situation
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
                "code_version": self.code_version}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> "RunSpec":
        return cls(d["scenario_json"], d["method"], d["seed"], d.get("steps"), d.get("keep_convergence", False),
                   d.get("label", {}), d.get("code_version") or _code_version(), situation=d.get("situation"))

    def to_stored(self) -> dict[str, Any]:
        """The spec as the store keeps it: one JSON object (the scenario is an object in it, not a string)."""
        out = {"scenario": json.loads(self.scenario_json), "method": self.method, "seed": self.seed,
               "steps": self.steps, "keep_convergence": self.keep_convergence, "label": self.label,
               "code_version": self.code_version}
        if self.situation is not None:
            out["situation"] = self.situation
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
                   dict(d.get("label") or {}), version, situation=d.get("situation"))


def make_spec(scenario, method: str, seed: int, *, steps: int | None = None, options: dict | None = None,
              keep_convergence: bool = False, label: dict | None = None, situation: dict | None = None) -> RunSpec:
    """A spec from a Scenario and dotted-name overrides."""
    from ..provenance import run_version

    s = scenario.replace(**options) if options else scenario
    return RunSpec(s.to_json(), method, int(seed), steps, keep_convergence, dict(label or {}), run_version(method),
                   situation=situation)
