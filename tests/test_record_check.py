"""Issue 18, records: a record is checked whole when it is read. Every damaged
or forged variant below is one line (RecordError, exit 2) naming what is
wrong; good records (built-in, masked area, Python planner, saved in memory)
all load; a record that would unpack beyond the memory budget is refused
before it is unpacked."""

import json
import tomllib
import zipfile

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import uavsearch as us
from uavsearch.cli import main
from uavsearch.provenance import scenario_hash
from uavsearch.replay import Record, RecordError

FAST = {"planner.horizon": 3, "igafa.n_p": 4, "igafa.n_it": 1}


@pytest.fixture(scope="module")
def good(tmp_path_factory):
    d = tmp_path_factory.mktemp("records")
    path = us.run_mission(us.Scenario.paper(), "csmtpe", 1, steps=4, options=FAST, record_to=d / "good.npz").record_path
    with np.load(path) as z:
        arrays = {k: z[k] for k in z.files}
    return path, arrays


def _write(path, arrays, meta=None):
    a = dict(arrays)
    if meta is not None:
        a["meta"] = np.array(meta if isinstance(meta, str) else json.dumps(meta))
    np.savez(path, **a)
    return path


def _meta(arrays):
    return json.loads(str(arrays["meta"]))


def _with(name, f):
    def change(a):
        a = dict(a)
        a[name] = f(a[name].copy())
        return a
    return change


def _meta_with(**fields):
    def change(a):
        m = _meta(a)
        m.update(fields)
        return dict(a, meta=np.array(json.dumps(m)))
    return change


def _meta_text(f):
    return lambda a: dict(a, meta=np.array(f(str(a["meta"]))))


def _other_toml(a):
    m = _meta(a)
    m["scenario_toml"] = us.load_scenario("6v4").to_toml()
    return dict(a, meta=np.array(json.dumps(m)))


def _set_item(idx, v):
    def f(x):
        x[idx] = v
        return x
    return f


VARIANTS = {
    # metadata
    "bare NaN in the metadata": _meta_text(lambda t: t.replace('"seed": 1', '"seed": NaN')),
    "bare Infinity in the metadata": _meta_text(lambda t: t.replace('"false_locks": 0', '"false_locks": Infinity')),
    "metadata not JSON": _meta_text(lambda t: t[:-5]),
    "metadata a list": _meta_text(lambda t: "[1, 2]"),
    "another scenario's TOML": _other_toml,
    "TOML that does not parse": _meta_with(scenario_toml="name = [[["),
    "TOML edited (steps)": _meta_text(lambda t: t.replace("steps = 100", "steps = 50")),
    "a seed that is a string": _meta_with(seed="1"),
    "a negative seed": _meta_with(seed=-1),
    "a seed beyond 64 bits": _meta_with(seed=2**64),
    "steps_run beyond the limit": _meta_with(steps_run=99),
    "a negative steps_run": _meta_with(steps_run=-1),
    "a step limit beyond the core's": _meta_with(step_limit=10**7),
    "frames against the arrays": _meta_with(frames=99),
    "a grid of another size": lambda a: _meta_with(grid=dict(_meta(a)["grid"], nx=7))(a),
    "n_uavs against the scenario": _meta_with(n_uavs=7),
    "n_targets against the scenario": _meta_with(n_targets=9),
    "found_step in the metadata beyond steps_run": _meta_with(found_step=[50, None]),
    "found_step of the wrong length": _meta_with(found_step=[None]),
    "negative false locks": _meta_with(false_locks=-3),
    "a format from the future": _meta_with(format_version=99),
    "no metadata": lambda a: {k: v for k, v in a.items() if k != "meta"},
    # arrays
    "a missing array": lambda a: {k: v for k, v in a.items() if k != "certainty"},
    "UAV cells of 10^9": _with("uav_cells", _set_item((1, 0), 10**9)),
    "a negative UAV cell": _with("uav_cells", _set_item((2, 1), -1)),
    "a UAV that jumps across the grid": _with("uav_cells", _set_item((2, 0), 1599)),
    "negative probabilities": _with("prob", lambda x: -x),
    "probabilities above 1": _with("prob", lambda x: x * 1e6 + 2),
    "NaN in the certainty map": _with("certainty", _set_item((1, 3, 3), np.nan)),
    "infinite response": _with("response", _set_item((2, 0, 0), np.inf)),
    "steps not sorted": _with("step", lambda x: x[::-1].copy()),
    "a repeated step": _with("step", _set_item(2, 1)),
    "a last step of 10^7": _with("step", _set_item(-1, 10**7)),
    "frames of the maps differ": _with("certainty", lambda x: x[:2]),
    "a probability map of another grid": _with("prob", lambda x: x[:, :10, :]),
    "a mission map of another grid": _with("response", lambda x: x[:, :, :7]),
    "float UAV cells": _with("uav_cells", lambda x: x.astype(float)),
    "planned cells beyond the grid": _with("planned", _set_item((1, 0, 0), 10**6)),
    "alarms below -1": _with("alarms", _set_item((1, 0, 0), -5)),
    "an alarm outside the UAV's window": _with("alarms", _set_item((1, 0, 0), 1599)),
    "a plan that is not a path": _with("planned", _set_item((2, 0, 1), 1599)),
    "a target that jumps": _with("targets", _set_item((2, 0, 0), 10.0)),
    "a false lock outside the UAV's window": _with("false_locks", _set_item((2, 1), 0)),
    "tracking a target that is not there": _with("tracking", _set_item((1, 0), 7)),
    "false locks beyond the grid": _with("false_locks", _set_item((1, 0), 10**5)),
    "targets outside the area": _with("targets", _set_item((1, 0, 0), -5e4)),
    "NaN target positions": _with("targets", _set_item((1, 1, 1), np.nan)),
    "found counts that decrease": _with("found", lambda x: np.array([0, 1, 0, 0, 0][: len(x)])),
    "found counts against found_step": _with("found", lambda x: x + 1),
    "found_step array against the metadata": _with("found_step", lambda x: np.array([3, 3])),
    "a negative planning time": _with("planning_ms", _set_item(2, -1.0)),
    "NaN planning time": _with("planning_ms", _set_item(1, np.nan)),
    "a 3-D step array": _with("step", lambda x: x.reshape(-1, 1, 1)),
    "a meta that is not a string": lambda a: dict(a, meta=np.arange(3)),
}


@pytest.mark.parametrize("variant", list(VARIANTS), ids=list(VARIANTS))
def test_every_damaged_record_is_one_line(good, tmp_path, capsys, variant):
    path, arrays = good
    bad = tmp_path / "bad.npz"
    np.savez(bad, **VARIANTS[variant](arrays))
    with pytest.raises(RecordError) as e:
        Record.load(bad)
    assert str(bad) in str(e.value) and "\n" not in str(e.value)
    assert main(["replay", str(bad), "--html", str(tmp_path / "v.html")]) == 2
    lines = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: ") and "internal error" not in lines[0]
    assert not (tmp_path / "v.html").exists()


@settings(max_examples=40, deadline=None)
@given(name=st.sampled_from(["uav_cells", "planned", "alarms", "tracking", "false_locks", "found", "step"]),
       frame=st.integers(0, 4), value=st.one_of(st.integers(-10**12, -2), st.integers(1601, 10**12)))
def test_any_integer_out_of_its_range_is_refused(good, tmp_path_factory, name, frame, value):
    path, arrays = good
    a = dict(arrays)
    x = a[name].copy()
    x.reshape(x.shape[0], -1)[frame, 0] = value
    a[name] = x
    bad = tmp_path_factory.mktemp("h") / "bad.npz"
    np.savez(bad, **a)
    with pytest.raises(RecordError):
        Record.load(bad)


def test_good_records_load(tmp_path):
    masked = us.Scenario.paper().replace(**{"no_fly": [{"polygon": [[0.0, 0.0], [600.0, 0.0], [600.0, 600.0]]}]})

    class Still:
        def plan(self, view):
            return [8] * len(view.searching)

    for i, (s, kw) in enumerate([(us.Scenario.paper(), {"method": "greedy"}), (masked, {"method": "csmtpe"}),
                                 (us.Scenario.paper(), {"planner": Still()}), (us.load_scenario("3v1"), {})]):
        r = us.run_mission(s, seed=i, steps=3, options=FAST, record_to=tmp_path / f"{i}.npz", **kw)
        rec = Record.load(r.record_path)
        assert rec.steps_run == r.steps_run
        saved = us.run_mission(s, seed=i, steps=3, options=FAST, record=True, **kw).record().save(tmp_path / f"m{i}.npz")
        assert Record.load(saved).steps_run == r.steps_run


def test_a_record_that_would_unpack_beyond_the_budget_is_refused_unread(good, tmp_path, monkeypatch):
    path, arrays = good
    bomb = tmp_path / "bomb.npz"
    with zipfile.ZipFile(bomb, "w", compression=zipfile.ZIP_DEFLATED) as z:
        for k, v in arrays.items():
            with z.open(k + ".npy", "w") as f:
                np.lib.format.write_array(f, v, allow_pickle=False)
        with z.open("zeros.npy", "w", force_zip64=True) as f:
            np.lib.format.write_array(f, np.zeros(3 * 2**20, dtype=np.uint8), allow_pickle=False)
    monkeypatch.setenv("UAVSEARCH_MEMORY_BUDGET", "2M")
    with pytest.raises(RecordError, match="memory budget"):
        Record.load(bomb)


@pytest.mark.parametrize("method", us.methods())
def test_every_method_s_records_load(tmp_path, method):
    """No false alarm of the validator: every method's record on a masked area, with false alarms, loads."""
    s = us.load_scenario("coast").replace(**{**FAST, "planner.horizon": 4, "sensing.p_false": 0.2})
    r = us.run_mission(s, method, 1, steps=12, record_to=tmp_path / "r.npz")
    assert Record.load(r.record_path).steps_run == r.steps_run


def test_a_no_prior_mission_records_and_checks_at_its_own_horizon(tmp_path):
    """Issue 20: a user scenario without a prior plans at planner.horizon_flat = 5 (Scenario.horizon, the
    core's rule); its record holds whole 5-step plans (no -1 padding, none cut), loads, and converts from the
    result alike; a record whose scenario says another N_K is refused."""
    s = us.Scenario.from_dict({"targets": [{"kind": "uniform"}] * 2, "igafa": {"n_p": 4, "n_it": 1}})
    assert s.planner.horizon is None and s.horizon == 5
    r = us.run_mission(s, "csmtpe", 1, steps=4, record_to=tmp_path / "flat.npz")
    rec = Record.load(r.record_path)
    planned = rec.arrays["planned"][1:]  # frame 0 is the start, before any plan
    assert planned.shape[1:] == (s.n_uavs, 5) and (planned >= 0).all()
    kept = us.run_mission(s, "csmtpe", 1, steps=4, record=True)
    assert [len(p) for x in kept.records for p in x["planned"]] == [5] * (4 * s.n_uavs)
    assert np.array_equal(Record.from_result(kept).arrays["planned"], rec.arrays["planned"])
    with np.load(r.record_path) as z:
        arrays = {k: z[k] for k in z.files}
    m = _meta(arrays)
    m["scenario_toml"] = m["scenario_toml"].replace("[planner]\n", "[planner]\nhorizon = 10\n", 1)
    assert "horizon = 10" in m["scenario_toml"]
    m["scenario_hash"] = scenario_hash(tomllib.loads(m["scenario_toml"]))  # a consistent forgery: only N_K differs
    with pytest.raises(RecordError, match="planned"):
        Record.load(_write(tmp_path / "other.npz", arrays, m))
