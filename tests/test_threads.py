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


def test_the_scaling_model_meets_its_two_measurements_and_falls_to_the_serial_part():
    from uavsearch.bench_scaling import model

    w1, w2, n = 1.0e-3, 0.55e-3, 16
    assert model(w1, w2, n, 1) == pytest.approx(w1)
    assert model(w1, w2, n, 2) == pytest.approx(w2)
    curve = [model(w1, w2, n, t) for t in (1, 2, 4, 8, 16, 32)]
    assert all(a > b for a, b in zip(curve, curve[1:4]))
    serial = w1 - 2 * (w1 - w2)
    assert curve[4] == pytest.approx(serial + 2 * (w1 - w2) / n)
    assert curve[5] == curve[4], "16 envs use at most 16 threads"
    # 3 threads: ceil(16 / 3) = 6 envs on the busiest
    assert model(w1, w2, n, 3) == pytest.approx(serial + 2 * (w1 - w2) * 6 / 16)


def test_bench_scaling_times_each_thread_count_in_its_own_process():
    from uavsearch.bench_scaling import bench_scaling

    r = bench_scaling(threads=[1, 2], steps=100, rounds=1, n=4)
    assert [x["threads"] for x in r["rows"]] == [1, 2]
    for x in r["rows"]:
        assert x["steps_per_s"] > 0 and x["steps_per_s_pinned"] > 0
        assert x["ratio_to_env"] == pytest.approx(x["steps_per_s"] / r["env_steps_per_s"])
    f = r["fit"]
    w1 = 4 / r["rows"][0]["steps_per_s_pinned"]
    assert (f["serial_us"] + 4 * f["per_env_us"]) * 1e-6 == pytest.approx(w1)
    assert [x["threads"] for x in r["model"]] == [1, 2, 4, 8, 16]
    assert r["model"][1]["steps_per_s"] == pytest.approx(r["rows"][1]["steps_per_s_pinned"])
