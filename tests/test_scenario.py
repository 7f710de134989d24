"""Scenarios: paper defaults, presets, and the refusal of every bad value."""

import json

import pytest

import uavsearch
from uavsearch import Scenario, ScenarioError, UavSearchError, load_scenario, preset_names
from uavsearch import _core


def test_paper_defaults():
    s = Scenario.paper()
    assert (s.area.width, s.area.height, s.area.l_u, s.area.l_t) == (4000, 4000, 100, 50)
    m = s.motion
    assert (m.l_tmax, m.a_a, m.delta_a, m.a_b, m.delta_b1, m.delta_b2) == (40, 1, 600, 0.8, 500, 300)
    d = s.sensing
    assert (d.gamma_d, d.p_max, d.p_min, d.d_min, d.d_max, d.p_thold) == (5, 0.95, 0.2, 100, 400, 0.75)
    # Eq 11-12 as printed; p^F, not in the paper, fitted to Table 4 (reproduce calibrate-pf).
    assert (d.likelihood, d.p_filter, d.p_false, s.mission.false_lock) == ("paper", None, 0.15, "detach")
    assert (s.maps.eta_h, s.maps.eta_r1, s.maps.eta_r2) == (0.95, 0.67, 0.9)
    assert s.uavs == ((850, 850), (1850, 3550), (1250, 2250))
    assert s.targets[0].mean == (2500, 1500) and s.targets[1].cov == ((160000, -128000), (-128000, 160000))


def test_python_fields_mirror_the_core():
    """The Python models name exactly the fields the core defines (no drift)."""
    core = json.loads(_core.default_scenario_json())
    py = Scenario().model_dump()
    # [comms] is absent by default (None, left out of the core's JSON): compare it set.
    assert set(core) | {"comms"} == set(py) and py["comms"] is None
    core["comms"] = json.loads(_core.normalize_scenario('{"comms": {"hops": 3}}'))["comms"]
    py["comms"] = Scenario().replace(comms={"hops": 3}).model_dump()["comms"]
    for section, values in core.items():
        if isinstance(values, dict):
            assert set(values) == set(py[section]), section
    assert core["comms"] == py["comms"]
    # planner.coordination is left out unset (both sides); set, both name it.
    core_set = json.loads(_core.normalize_scenario('{"planner": {"coordination": "decentralised"}}'))["planner"]
    py_set = Scenario().replace(**{"planner.coordination": "decentralised"}).model_dump()["planner"]
    assert "coordination" not in py["planner"] and set(core_set) == set(py_set)
    assert core_set["coordination"] == py_set["coordination"] == "decentralised"
    # So is planner.horizon (unset by default; the paper's scenario sets 20).
    core_paper = json.loads(_core.paper_scenario_json())["planner"]
    py_paper = Scenario.paper().model_dump()["planner"]
    assert "horizon" not in py["planner"] and "horizon" not in core["planner"]
    assert set(core_paper) == set(py_paper) and core_paper["horizon"] == py_paper["horizon"] == 20


def test_round_trip_json_and_toml(tmp_path):
    s = Scenario.paper().replace(**{"sensing.p_false": 0.02, "steps": 50})
    assert Scenario.model_validate_json(s.to_json()) == s
    f = tmp_path / "mine.toml"
    f.write_text(s.to_toml())
    assert Scenario.from_toml(f).model_dump() == s.model_copy(update={"name": s.name}).model_dump()


def test_presets_load():
    assert "paper" in preset_names()
    assert load_scenario("paper") == Scenario.paper()
    with pytest.raises(FileNotFoundError, match="unknown scenario"):
        load_scenario("nope")


@pytest.mark.parametrize(
    "change, field",
    [
        ({"area.width": -4000.0}, "area.width"),
        ({"area.width": 4050.0}, "area.width"),
        ({"area.l_t": 30.0}, "area.l_u"),
        ({"sensing.p_max": 1.5}, "sensing.p_max"),
        ({"sensing.p_false": -0.1}, "sensing.p_false"),
        ({"sensing.p_min": 0.99}, "sensing.p_min"),
        ({"sensing.d_min": 400.0}, "sensing.d_min"),
        ({"motion.l_tmax": 60.0}, "motion.l_tmax"),
        ({"sensing.gamma_d": 4}, "sensing.gamma_d"),
        ({"maps.eta_r1": 0.0}, "maps.eta_r1"),
        ({"uavs": [[850.0, 850.0], [4000.0, 10.0]]}, "uavs[1]"),
        ({"uavs": [[850.0, 850.0], [860.0, 890.0]]}, "uavs[1]"),
        ({"targets": [{"kind": "normal", "mean": [1.0, 1.0], "cov": [[1.0, 2.0], [2.0, 1.0]]}]}, "targets[0].cov"),
        ({"targets": [{"kind": "normal", "mean": [1.0, 1.0], "cov": [[1.0, 0.5], [0.2, 1.0]]}]}, "targets[0].cov"),
        ({"igafa.n_p": 0}, "igafa.n_p"),
    ],
)
def test_bad_values_name_their_field(change, field):
    with pytest.raises(ScenarioError) as info:
        Scenario.paper().replace(**change)
    assert field in str(info.value)
    assert isinstance(info.value, UavSearchError)
    assert "\n" not in str(info.value)


def test_ranges_are_stated():
    with pytest.raises(ScenarioError, match=r"in \[0, 1\]"):
        Scenario(sensing={"p_max": 2.0})
    with pytest.raises(ScenarioError, match="odd integer"):
        Scenario(sensing={"gamma_d": 6})


def test_far_prior_is_refused_when_the_world_is_built():
    s = Scenario(targets=[{"kind": "normal", "mean": [1e7, 1e7], "cov": [[1.0, 0.0], [0.0, 1.0]]}])
    with pytest.raises(ScenarioError, match="targets"):
        uavsearch.World(s, seed=0)
