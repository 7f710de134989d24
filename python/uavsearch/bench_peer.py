"""Times the peer env, drone-swarm-search (PyPI ``dsse`` 1.1.9): 3 drones on a
grid of GRID x GRID cells, random actions drawn before timing, episodes of
100 steps. Run by `uavsearch bench` (GRID: ``bench_envs.PEER_GRID``) in an
interpreter that has ``dsse`` (it imports nothing of uavsearch), as
``bench_peer.py STEPS GRID``; prints one JSON line: {"seconds": ...,
"cpu_seconds": ..., "steps": ..., "grid": ...}.
"""

import contextlib
import io
import json
import sys
import time

import numpy as np

with contextlib.redirect_stdout(io.StringIO()):
    from DSSE import DroneSwarmSearch


def main(steps: int, grid: int) -> None:
    with contextlib.redirect_stdout(io.StringIO()):  # dsse prints on creation and reset
        env = DroneSwarmSearch(grid_size=grid, render_mode="ansi", drone_amount=3, timestep_limit=100,
                               person_initial_position=(grid // 2, grid // 2), pre_render_time=0)
        env.reset(seed=0)
    actions = np.random.default_rng(0).integers(0, 9, size=(steps, 3)).tolist()
    agents = list(env.possible_agents)
    sink = io.StringIO()
    with contextlib.redirect_stdout(sink):
        for a in actions[:50]:  # warm-up
            if not env.agents:
                env.reset()
            env.step(dict(zip(agents, a)))
        env.reset(seed=1)
        t, c = time.perf_counter(), time.thread_time()
        for a in actions:
            if not env.agents:
                env.reset()
            env.step(dict(zip(agents, a)))
        dt, dc = time.perf_counter() - t, time.thread_time() - c
    print(json.dumps({"seconds": dt, "cpu_seconds": dc, "steps": steps, "grid": grid}))


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: bench_peer.py STEPS GRID")
    main(int(sys.argv[1]), int(sys.argv[2]))
