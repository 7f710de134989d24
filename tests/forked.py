"""Run a function in a child forked from the test process (multiprocessing's
"fork" start method, Linux's default) and return what it returns: the child
inherits the parent's state, such as the core's threads, which do not
survive fork(). The result is read before the child is joined, so a large
one cannot block the child on a full pipe."""

from __future__ import annotations

import multiprocessing as mp
import queue

import pytest


def _put(q, fn, args):
    q.put(fn(*args))


def in_forked_child(fn, *args, timeout: float = 120.0, hang: str = "the forked child hung"):
    ctx = mp.get_context("fork")
    q = ctx.Queue()
    p = ctx.Process(target=_put, args=(q, fn, args))
    p.start()
    try:
        out = q.get(timeout=timeout)
    except queue.Empty:
        p.kill()
        pytest.fail(hang)
    p.join(30)
    assert p.exitcode == 0
    return out
