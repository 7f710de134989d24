"""One measurement of ``uavsearch bench --against COMMIT``, run as a script in
either build's interpreter (the current one, or the older commit's under
``build/base-<commit>/``): it uses only the API both have, and prints one JSON
line (or, run as ``serve``, one per request on stdin). Cases:

- ``world STEPS``: seconds of STEPS World.step calls on the paper scenario
  (a fixed pattern of legal moves; no env, no observations);
- ``plan PRESET N_K MODE REPEATS``: the CSMTPE planning step (``_core.bench_plan``);
- ``env STEPS`` / ``batched STEPS``: one PettingZoo env, or 16 batched envs,
  on random actions (steps per second, wall and CPU);
- ``digests STEPS``: sha256 digests of whole missions (found per step, UAV
  and target trajectories, and every recorded map, byte for byte), of env
  observations and of Eq 10 on random maps, to show that two builds give the
  very same results.

``UAVSEARCH_BENCH_OPTIONS`` (JSON, {preset: options}) gives the options a
preset is loaded with (``paper`` for the paper scenario): ``bench --against``
sets it in this build's process only, to the options that give the older
commit's missions (:mod:`uavsearch.legacy`), so that both builds time the very
same problems.
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
import time

#: {preset: options} this process loads each preset with (see above).
OPTIONS: dict = json.loads(os.environ.get("UAVSEARCH_BENCH_OPTIONS") or "{}")


def _preset(name: str):
    """A preset as this process is to time it ("paper": the paper scenario)."""
    from uavsearch.scenario import Scenario, load_scenario

    s = Scenario.paper() if name == "paper" else load_scenario(name)
    return s.replace(**OPTIONS[name]) if OPTIONS.get(name) else s

# The paper UAVs' pattern of legal moves: five steps east, north, west, south.
MOVES = ([0, 0, 0], [6, 6, 6], [4, 4, 4], [2, 2, 2])


def world(steps: int) -> dict:
    from uavsearch import _core

    w = _core.World(_preset("paper").to_json(), 0)
    for k in range(20):  # warm-up (tables, caches)
        w.step(list(MOVES[(k // 5) % 4]))
    t, c = time.perf_counter(), time.thread_time()
    for k in range(steps):
        w.step(list(MOVES[(k // 5) % 4]))
    return {"seconds": time.perf_counter() - t, "cpu_seconds": time.thread_time() - c, "steps": steps}


def plan(preset: str, nk: int, mode: str, repeats: int) -> dict:
    from uavsearch import _core

    s = _preset(preset).replace(**{"planner.horizon": nk, "planner.mode": mode})
    r = _core.bench_plan(s.to_json(), "csmtpe", repeats)
    return {"seconds": list(r["seconds"]), "objective_calls": r["objective_calls"], "evaluations": r["evaluations"]}


def env(steps: int) -> dict:
    import numpy as np

    from uavsearch.env import parallel_env

    s = _preset("paper")
    e = parallel_env(s)
    agents = e.possible_agents
    actions = np.random.default_rng(0).integers(0, 9, size=(steps + 50, s.n_uavs)).tolist()
    e.reset(seed=0)
    for a in actions[:50]:
        if not e.agents:
            e.reset()
        e.step(dict(zip(agents, a)))
    e.reset(seed=1)
    t, c = time.perf_counter(), time.thread_time()
    for a in actions[50:]:
        if not e.agents:
            e.reset()
        e.step(dict(zip(agents, a)))
    return {"seconds": time.perf_counter() - t, "cpu_seconds": time.thread_time() - c, "steps": steps}


def batched(steps: int, n: int = 16) -> dict:
    import numpy as np

    from uavsearch.env import VectorSearchEnv

    s = _preset("paper")
    v = VectorSearchEnv(n, s)
    rounds = max(steps // n, 10)
    actions = np.random.default_rng(0).integers(0, 9, size=(rounds + 3, n, s.n_uavs))
    v.reset(seed=0)
    for a in actions[:3]:
        v.step(a)
    t, c = time.perf_counter(), time.process_time()
    for a in actions[3:]:
        v.step(a)
    return {"seconds": time.perf_counter() - t, "cpu_seconds": time.process_time() - c, "steps": rounds * n}


def _sha(*arrays) -> str:
    import numpy as np

    h = hashlib.sha256()
    for a in arrays:
        a = np.ascontiguousarray(a)
        h.update(str(a.dtype).encode() + str(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


#: The missions compared: (preset, method, seed).
MISSIONS = tuple((p, m, s) for p in ("paper", "6v4") for m in ("csmtpe", "greedy", "pe-ga") for s in (0, 1)) + (
    ("coast", "csmtpe", 0), ("paper", "me-pso", 0), ("6v3-noprior", "pe-pso", 2))
#: Rollout missions (slow: a few steps only).
ROLLOUT = (("paper", "csmtpe", 0), ("6v4", "pe-ga", 1))


def digests(steps: int) -> dict:
    import numpy as np

    import uavsearch as us
    from uavsearch.env import VectorSearchEnv, parallel_env

    out = {}
    for preset, method, seed in MISSIONS:
        r = us.run_mission(_preset(preset), method, seed, steps=steps, record=True)
        maps = [np.concatenate([np.ravel(rec[k]) for k in ("prob", "certainty", "response")]) for rec in r.records]
        out[f"mission {preset}/{method}/{seed}"] = _sha(r.found_per_step, r.trajectories, r.target_trajectories, *maps)
        out[f"found {preset}/{method}/{seed}"] = np.asarray(r.found_per_step).tolist()
    for preset, method, seed in ROLLOUT:
        r = us.run_mission(_preset(preset), method, seed, steps=min(steps, 8), record=True,
                           options={"planner.mode": "rollout"})
        maps = [np.concatenate([np.ravel(rec[k]) for k in ("prob", "certainty", "response")]) for rec in r.records]
        out[f"rollout {preset}/{method}/{seed}"] = _sha(r.found_per_step, r.trajectories, r.target_trajectories, *maps)
    # Env observations over random actions, one env and a batch.
    s = _preset("paper")
    e = parallel_env(s)
    obs, _ = e.reset(seed=3)
    acts = np.random.default_rng(1).integers(0, 9, size=(150, s.n_uavs)).tolist()
    parts = []
    for a in acts:
        if not e.agents:
            obs, _ = e.reset()
        obs, rew, term, trunc, _ = e.step(dict(zip(e.possible_agents, a)))
        parts += [obs[k]["observation"] for k in sorted(obs)] + [np.array([rew[k] for k in sorted(rew)])]
    out["env agents"] = _sha(*parts)
    v = VectorSearchEnv(4, s)
    o, _ = v.reset(seed=5)
    parts = [o]
    for a in np.random.default_rng(2).integers(0, 9, size=(120, 4, s.n_uavs)):
        o, rew, term, trunc, _ = v.step(a)
        parts += [o, rew, term, trunc]
    out["env batched"] = _sha(*parts)
    # Eq 10 (model.predict, any UAV pose) on random maps and poses, several map sizes.
    rng = np.random.default_rng(4)
    parts = []
    for rows, cols in ((80, 80), (37, 53), (5, 7), (1, 9), (2, 2)):
        for _ in range(3):
            p = rng.random((rows, cols)) * (rng.random((rows, cols)) < 0.9)
            uavs = rng.random((3, 2)) * [cols * 50.0, rows * 50.0]
            h = rng.normal(size=(3, 2))
            h[0] = 0.0
            parts.append(us.model.predict(p, uavs, h))
    out["predict"] = _sha(*parts)
    # The world path of Eq 10 on a masked area, through World.step.
    coast = _preset("coast")
    w = us.World(coast, 7)
    free = np.asarray(us._core.free_mask(coast.to_json())).ravel()
    n_x = int(round(coast.area.width / coast.area.l_u))
    step = {0: 1, 1: 1 + n_x, 2: n_x, 3: n_x - 1, 4: -1, 5: -1 - n_x, 6: -n_x, 7: 1 - n_x, 8: 0}  # E, NE, ... stay
    parts = []
    for k in range(60):
        n = len(w.uav_cells)
        ctrl = []
        for i in range(n):  # a legal move each onto a free cell (the earlier UAVs' moves are not seen: stay on a clash)
            legal, at = w.legal_controls(i), int(w.uav_cells[i])  # (builds before issue 18 did not mask no-fly cells here)
            ctrl.append(next(u for u in ((k // 7) % 8, 0, 6, 4, 2, 8) if u in legal and free[at + step[u]]))
        try:
            w.step(ctrl)
        except Exception:
            w.step([8] * n)
        parts.append(np.asarray(w.probability))
    out["coast world"] = _sha(*parts)
    return out


#: Every preset a case loads.
PRESETS = sorted({"paper", "3v2", "6v2", "coast"} | {p for p, _, _ in MISSIONS + ROLLOUT})

CASES = {"world": world, "plan": plan, "env": env, "batched": batched, "digests": digests}


def _run(argv: list[str]) -> dict:
    case, args = argv[0], [int(a) if a.lstrip("-").isdigit() else a for a in argv[1:]]
    return CASES[case](*args)


def serve() -> None:
    """Measurements on demand (``serve``): a JSON list of a case's arguments
    (as on the command line) a line on stdin, its JSON line back on stdout,
    until stdin ends; so that two builds' samples can alternate without a
    process start between them."""
    for line in sys.stdin:
        print(json.dumps(_run([str(a) for a in json.loads(line)])), flush=True)


def main(argv: list[str]) -> None:
    if argv[:1] == ["serve"]:
        serve()
        return
    print(json.dumps(_run(argv)))


if __name__ == "__main__":
    main(sys.argv[1:])
