"""Pinning the core's worker threads (uavsearch.pin_threads,
UAVSEARCH_PIN_THREADS): where they run changes, never what they compute."""

import os
import subprocess
import sys

import numpy as np
import pytest

import uavsearch
from uavsearch.env import VectorSearchEnv

linux = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="thread affinity is Linux's")


def _worker_cpus() -> dict[int, set[int]]:
    """The CPUs of every thread of this process but the calling one."""
    me = os.getpid()
    return {t: os.sched_getaffinity(t) for t in map(int, os.listdir("/proc/self/task")) if t != me}


def _episode(num_envs=4, steps=30, seed=3):
    vec = VectorSearchEnv(num_envs, uavsearch.Scenario.paper())
    obs, _ = vec.reset(seed=seed)
    actions = np.random.default_rng(seed).integers(0, 9, size=(steps, num_envs, vec.n_uavs))
    seen = [obs]
    for a in actions:
        obs, rewards, term, trunc, infos = vec.step(a)
        seen += [obs, rewards, term, trunc, infos["found"]]
    return seen


@linux
def test_pinned_workers_run_one_to_a_cpu_and_compute_the_same():
    free = _episode()
    everything = os.sched_getaffinity(0)
    try:
        assert uavsearch.pin_threads(True) is True
        assert uavsearch.threads_pinned()
        workers = _worker_cpus()
        # The core's pool has a worker per CPU; each is on one CPU, together on all of them.
        pinned = [c for c in workers.values() if len(c) == 1]
        assert len(pinned) >= len(everything)
        assert set().union(*pinned) == everything
        assert os.sched_getaffinity(0) == everything, "the calling thread stays free"
        with_pins = _episode()
    finally:
        assert uavsearch.pin_threads(False) is False
    assert not uavsearch.threads_pinned()
    assert all(c == everything for c in _worker_cpus().values())
    assert len(free) == len(with_pins)
    for a, b in zip(free, with_pins):
        np.testing.assert_array_equal(a, b)


@linux
@pytest.mark.parametrize("value, pinned", [("1", True), ("true", True), ("0", False), ("", False)])
def test_the_environment_variable_pins_from_the_start(value, pinned):
    code = "import uavsearch; print(uavsearch.threads_pinned())"
    env = {**os.environ, "UAVSEARCH_PIN_THREADS": value}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == str(pinned)
