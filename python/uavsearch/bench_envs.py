"""Env throughput for `uavsearch bench`: one PettingZoo env (observations,
masks, rewards and infos included), 16 envs batched in Rust, the same 16 as
Gymnasium's SyncVectorEnv of plain envs, World.step alone
on the same moves, and the peer drone-swarm-search (PyPI ``dsse`` 1.1.9, 3
drones on 40 x 40, random actions) when it is installed, all in one run.
One env is also timed on the peer's grid (`peer_grid_scenario`): the paper's
scenario with each of its 40 x 40 mission cells one probability cell (the
paper's are 2 x 2 each, 80 x 80 in all), so that both envs keep maps of
1,600 cells.

Random actions are drawn before timing (the envs' own cost is timed, not the
sampling); episodes end at the step limit (100) or when every target is found,
and the resets are timed with the steps. Rounds alternate between the envs so
that the machine's load falls on all alike, and each case steps WARM times
untimed right before its round; the medians are reported, and the ratios
that a speed goal reads paired round by round, with their intervals."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path
from statistics import median

import numpy as np

from . import _core
from .bench import FAST_CUTOFF, FAST_CUTOFFS
from .scenario import Scenario
from .stats import median_interval

PEER_SCRIPT = Path(__file__).with_name("bench_peer.py")
#: The peer's grid, cells a side (dsse's ``grid_size``; its 3 drones are the paper's 3 UAVs).
PEER_GRID = 40
# Untimed steps of a case right before each of its timed rounds.
WARM = 10


def peer_grid_scenario(s: Scenario) -> Scenario:
    """`s` on the peer's grid: PEER_GRID x PEER_GRID mission cells, each one
    probability cell (l_u = l_t = width / PEER_GRID), on the same square area;
    every other parameter as in `s`."""
    if s.area.width != s.area.height:
        raise ValueError(f"area {s.area.width:g} x {s.area.height:g} m: the peer's grid is square")
    side = s.area.width / PEER_GRID
    return s.replace(**{"area.l_u": side, "area.l_t": side})


def _world_moves(scenario: Scenario, actions: np.ndarray, seed: int) -> list[list[int]]:
    """The controls an env actually applied for `actions` (legal for World.step),
    with None where an episode ended and the world restarts."""
    env = _core.SearchEnvCore(scenario.to_json(), seed, "agents")
    nx = int(round(scenario.area.width / scenario.area.l_u))
    steps = {(dc, dr): u for u, (dc, dr) in enumerate(((1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1), (0, 0)))}
    moves, k = [], seed
    for a in actions:
        if env.done:
            k += 1
            env.reset(k)
            moves.append(None)
        before = env.world().uav_cells
        env.step(np.ascontiguousarray(a, dtype=np.int64))
        after = env.world().uav_cells
        moves.append([steps[(int(b % nx - a0 % nx), int(b // nx - a0 // nx))] for a0, b in zip(before, after)])
    return moves


def _time_parallel(env, agents, actions, clock=time.thread_time) -> tuple[float, float]:
    """Wall seconds, and CPU seconds of `clock` (the calling thread's; for
    Eq 10 on two threads, the process's: the helper's spinning included)."""
    t, c = time.perf_counter(), clock()
    for a in actions:
        if not env.agents:
            env.reset()
        env.step(dict(zip(agents, a)))
    return time.perf_counter() - t, clock() - c


def _time_world(scenario_json: str, moves) -> tuple[float, float]:
    w = _core.World(scenario_json, 0)
    k = 0
    t, c = time.perf_counter(), time.thread_time()
    for m in moves:
        if m is None:
            k += 1
            w = _core.World(scenario_json, k)
            continue
        w.step(m)
    return time.perf_counter() - t, time.thread_time() - c


def _time_vector(vec, actions) -> tuple[float, float]:
    """Wall seconds, and CPU seconds of the whole process (every thread)."""
    t, c = time.perf_counter(), time.process_time()
    for a in actions:
        vec.step(a)
    return time.perf_counter() - t, time.process_time() - c


def peer_python(explicit: str | None = None) -> str | None:
    """The interpreter that has ``dsse``: ``explicit`` if given (None if it does
    not exist), else this one, ``$UAVSEARCH_PEER_PYTHON``, or
    ``build/peer/bin/python`` (``make peer``)."""
    if explicit:
        return explicit if Path(explicit).exists() else None
    try:
        import DSSE  # noqa: F401

        return sys.executable
    except Exception:
        pass
    here = Path(__file__).resolve().parents[2] / "build" / "peer" / "bin" / "python"  # a source checkout
    for cand in (os.environ.get("UAVSEARCH_PEER_PYTHON"), str(Path.cwd() / "build" / "peer" / "bin" / "python"), str(here)):
        if cand and Path(cand).exists():
            return cand
    return None


def _time_peer(python: str, steps: int) -> tuple[float, float] | None:
    """Wall and CPU seconds for `steps` dsse steps, in its interpreter (None if it fails)."""
    try:
        out = subprocess.run([python, str(PEER_SCRIPT), str(steps), str(PEER_GRID)], capture_output=True, text=True, timeout=600)
        d = json.loads(out.stdout.strip().splitlines()[-1])
        return float(d["seconds"]), float(d["cpu_seconds"])
    except Exception:
        return None


def _paired(a: list[float], b: list[float]) -> dict | None:
    """The median over rounds of a[r] / b[r], with its interval between order
    statistics and that interval's coverage; None if a case has no rounds, or
    fewer than the other (dsse failed in a round), since then they do not pair."""
    if not a or len(a) != len(b):
        return None
    iv, coverage = median_interval(x / y for x, y in zip(a, b))
    if len(a) == 1:  # no interval from one round
        return {"median": iv.estimate, "low": None, "high": None, "coverage": None}
    return {"median": iv.estimate, "low": iv.low, "high": iv.high, "coverage": coverage}


def bench_envs(steps: int = 1000, rounds: int = 7, batch: int = 16, peer: str | None = None, progress=None) -> dict:
    """Env steps per second (medians over `rounds`), and their ratios. The
    single-threaded loops are also timed in CPU time (steps per CPU second),
    which a busy machine disturbs less than the wall clock."""
    from gymnasium.vector import SyncVectorEnv

    from .env import SearchEnv, VectorSearchEnv, parallel_env

    s = Scenario.paper()
    rng = np.random.default_rng(0)
    actions = rng.integers(0, 9, size=(steps, s.n_uavs))
    listed = actions.tolist()
    moves = _world_moves(s, actions, seed=0)
    n_world = sum(m is not None for m in moves)
    env = parallel_env(s)
    agents = env.possible_agents
    # The same env with the opt-in fast physics of Eq 10 (maps.force_cutoff).
    fast = parallel_env(s.replace(**{"maps.force_cutoff": FAST_CUTOFF}))
    # And at the largest cut-off of the bench's (the largest validation accepts).
    fastest = parallel_env(s.replace(**{"maps.force_cutoff": FAST_CUTOFFS[-1]}))
    # The exact env with Eq 10 on two threads (maps.threads = 2: the same steps).
    two = parallel_env(s.replace(**{"maps.threads": 2}))
    # The exact env, one thread, on the peer's grid (a map a quarter the paper's size).
    grid = parallel_env(peer_grid_scenario(s))
    vec = VectorSearchEnv(batch, s)
    # The same N envs as a loop of plain ones: Gymnasium's SyncVectorEnv of SearchEnv.
    sync = SyncVectorEnv([lambda: SearchEnv(s)] * batch)
    vec_actions = rng.integers(0, 9, size=(max(steps // batch, 20), batch, s.n_uavs))
    python = peer_python(peer)
    cases = ("env", "two", "grid", "fast", "fastest", "world", "batched", "pinned", "sync", "dsse")
    wall: dict[str, list[float]] = {k: [] for k in cases}
    cpu: dict[str, list[float]] = {k: [] for k in cases}
    was_pinned = _core.threads_pinned()
    # Warm-up (tables, caches), not timed.
    env.reset(seed=0)
    _time_parallel(env, agents, listed[:50])
    for f in (fast, fastest, two, grid):
        f.reset(seed=0)
        _time_parallel(f, agents, listed[:50])
    vec.reset(seed=0)
    _time_vector(vec, vec_actions[:3])
    sync.reset(seed=0)
    _time_vector(sync, vec_actions[:3])
    # Each case is warmed again right before its timed round (WARM steps, not
    # timed): after the single-threaded cases, the batch's first steps run
    # on one core until the scheduler spreads its threads (docs/user-guide.md,
    # Throughput: the first 4 batched steps after 0.3 s of one-thread work
    # took 1.3-2.1 ms, the steady ones 0.75 ms).
    for r in range(rounds):
        _time_parallel(env, agents, listed[:WARM])
        env.reset(seed=r)
        w, c = _time_parallel(env, agents, listed)
        wall["env"].append(steps / w)
        cpu["env"].append(steps / c)
        _time_parallel(two, agents, listed[:WARM])
        two.reset(seed=r)
        w, c = _time_parallel(two, agents, listed, clock=time.process_time)
        wall["two"].append(steps / w)
        cpu["two"].append(steps / c)
        for case, f in (("grid", grid), ("fast", fast), ("fastest", fastest)):
            _time_parallel(f, agents, listed[:WARM])
            f.reset(seed=r)
            w, c = _time_parallel(f, agents, listed)
            wall[case].append(steps / w)
            cpu[case].append(steps / c)
        _time_world(s.to_json(), moves[:WARM])
        w, c = _time_world(s.to_json(), moves)
        wall["world"].append(n_world / w)
        cpu["world"].append(n_world / c)
        # The batch with the core's workers free, then pinned one to a CPU
        # (uavsearch.pin_threads); the threads are left as they were found.
        try:
            for case in ("batched", "pinned"):
                if _core.pin_threads(case == "pinned") != (case == "pinned"):
                    continue  # no thread affinity here (not Linux): no pinned row
                _time_vector(vec, vec_actions[:WARM])
                vec.reset(seed=r)
                w, c = _time_vector(vec, vec_actions)
                wall[case].append(vec_actions.shape[0] * batch / w)
                cpu[case].append(vec_actions.shape[0] * batch / c)
        finally:
            _core.pin_threads(was_pinned)
        _time_vector(sync, vec_actions[:WARM])
        sync.reset(seed=r)
        w, c = _time_vector(sync, vec_actions)
        wall["sync"].append(vec_actions.shape[0] * batch / w)
        cpu["sync"].append(vec_actions.shape[0] * batch / c)
        if python is not None:
            t = _time_peer(python, steps)
            if t:
                wall["dsse"].append(steps / t[0])
                cpu["dsse"].append(steps / t[1])
        if progress:
            progress()
    m = {k: (median(v) if v else None) for k, v in wall.items()}
    # The same ratios paired round by round (the cases of a round ran side
    # by side), with the median's interval over rounds.
    paired = {name: _paired(wall[a], wall[b]) for name, a, b in
              (("env_to_dsse", "env", "dsse"), ("two_to_dsse", "two", "dsse"), ("grid_to_dsse", "grid", "dsse"),
               ("batched_to_env", "batched", "env"))}
    mc = {k: (median(v) if v else None) for k, v in cpu.items()}
    one = m["env"]
    return {
        "case": f"paper scenario ({s.n_uavs} UAVs, 40 x 40 cells, 80 x 80 probability cells), random actions",
        "env_steps_per_s": one,
        "env_steps_per_s_batched": m["batched"],
        # The batch with its threads pinned (None where threads have no affinity).
        "env_steps_per_s_batched_pinned": m["pinned"],
        "env_steps_per_cpu_s_batched_pinned": mc["pinned"],
        "ratio_batched_pinned": m["pinned"] / one if m["pinned"] else None,
        # The same batch as Gymnasium's SyncVectorEnv of plain SearchEnvs (one thread).
        "env_steps_per_s_sync": m["sync"],
        "env_steps_per_cpu_s_sync": mc["sync"],
        "ratio_batched_to_sync": m["batched"] / m["sync"],
        "world_steps_per_s": m["world"],
        # One exact env with Eq 10 on two threads (maps.threads = 2; CPU: of the process).
        "env_steps_per_s_two": m["two"],
        "env_steps_per_cpu_s_two": mc["two"],
        "ratio_two": m["two"] / one,
        "ratio_dsse_to_two": m["dsse"] / m["two"] if m["dsse"] else None,
        # One exact env on the peer's grid (peer_grid x peer_grid cells, one thread), and dsse's ratio to it.
        "peer_grid": PEER_GRID,
        "env_steps_per_s_grid": m["grid"],
        "env_steps_per_cpu_s_grid": mc["grid"],
        "ratio_grid": m["grid"] / one,
        "ratio_dsse_to_grid": m["dsse"] / m["grid"] if m["dsse"] else None,
        # One env with the fast physics (maps.force_cutoff = fast_cutoff), and its ratio to the exact one.
        "fast_cutoff": FAST_CUTOFF,
        "env_steps_per_s_fast": m["fast"],
        "env_steps_per_cpu_s_fast": mc["fast"],
        "ratio_fast": m["fast"] / one,
        # The same at the largest cut-off of the bench's.
        "fastest_cutoff": FAST_CUTOFFS[-1],
        "env_steps_per_s_fastest": m["fastest"],
        "env_steps_per_cpu_s_fastest": mc["fastest"],
        "ratio_fastest": m["fastest"] / one,
        "dsse_steps_per_s": m["dsse"],
        "env_steps_per_cpu_s": mc["env"],
        # Batched steps per second of CPU time over all threads: the work a step
        # costs when batched; on an idle machine the wall-clock gain is about
        # threads x env_steps_per_cpu_s_batched / env_steps_per_cpu_s.
        "env_steps_per_cpu_s_batched": mc["batched"],
        "batch_cpu_efficiency": mc["batched"] / mc["env"],
        "world_steps_per_cpu_s": mc["world"],
        "dsse_steps_per_cpu_s": mc["dsse"],
        "batch": batch,
        "threads": os.cpu_count(),
        "ratio_batched": m["batched"] / one,
        "ratio_env_to_world": one / m["world"],
        "ratio_env_to_world_cpu": mc["env"] / mc["world"],
        "ratio_dsse_to_env": m["dsse"] / one if m["dsse"] else None,
        "ratio_dsse_to_env_cpu": mc["dsse"] / mc["env"] if mc["dsse"] else None,
        # {median, low, high, coverage} of each ratio per round (None without its cases).
        "paired": paired,
        "rounds": wall,
        "rounds_cpu": cpu,
        "steps": steps,
    }
