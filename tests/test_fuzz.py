"""Issue 12: fuzzing. The scenario loader over at least 1,000 random TOML files
(0 tracebacks, every rejection names a field it was given), and every CLI
subcommand with random and bad arguments (exit 0, 1 or 2, one line, never a
traceback or an internal error). Longer runs: UAVSEARCH_FUZZ_EXAMPLES=N."""

import copy
import functools
import json
import math
import os
import re

import pytest
from hypothesis import HealthCheck, given, seed, settings
from hypothesis import strategies as st

from uavsearch import Scenario, ScenarioError, UavSearchError, World, load_scenario
from uavsearch.cli import main

EXAMPLES = int(os.environ.get("UAVSEARCH_FUZZ_EXAMPLES", "0"))
DEFAULTS = Scenario.paper().model_dump(mode="json")
#: A record of what the fuzz saw, written next to the build for the closing note.
STATS_DIR = os.environ.get("UAVSEARCH_FUZZ_STATS")


def _record(name, **counts):
    if STATS_DIR:
        os.makedirs(STATS_DIR, exist_ok=True)
        path = os.path.join(STATS_DIR, f"{name}.json")
        old = json.load(open(path)) if os.path.exists(path) else {}
        for k, v in counts.items():
            old[k] = old.get(k, 0) + v
        json.dump(old, open(path, "w"))


def _leaves(node, prefix=""):
    """Every (path, value) of the default scenario, as dotted names with [i]."""
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _leaves(v, f"{prefix}.{k}" if prefix else k)
    elif isinstance(node, list) and node and not all(isinstance(x, (int, float)) for x in node):
        for i, v in enumerate(node):
            yield from _leaves(v, f"{prefix}[{i}]")
    else:
        yield prefix, node


LEAVES = [p for p, _ in _leaves(DEFAULTS) if p != "name"]
SECTIONS = sorted({p.split(".")[0].split("[")[0] for p in LEAVES})

weird = st.one_of(
    st.just(float("nan")), st.just(float("inf")), st.just(-float("inf")), st.booleans(),
    st.integers(-2**70, 2**70), st.integers(-3, 12), st.floats(-1e9, 1e9), st.floats(-2, 2),
    st.sampled_from(["", "x", "normal", "uniform", "shared", "rollout"]),
    st.lists(st.floats(-5000, 5000), max_size=3), st.just([]), st.just({}), st.just({"x": 1}),
)


def _scale(v):
    """A plausible value near the default (often valid), or its sign flipped, or zero."""
    if isinstance(v, bool):
        return st.booleans()
    if isinstance(v, (int, float)):
        return st.one_of(st.just(v), st.just(-v), st.just(0), st.floats(0, 3).map(lambda k: type(v)(v * k) if
                                                                                 isinstance(v, float) else int(v * k)))
    return weird


def _set(data, path, value):
    parts = re.findall(r"[^.\[\]]+|\[\d+\]", path)
    node = data
    for i, part in enumerate(parts):
        last = i == len(parts) - 1
        key = int(part[1:-1]) if part.startswith("[") else part
        if last:
            node[key] = value
        else:
            node = node[key]


def _toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v == math.inf else "-inf" if v == -math.inf else repr(v))
    if isinstance(v, int):
        return str(v) if -2**63 <= v < 2**63 else repr(float(v))
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items() if x is not None) + "}"
    raise TypeError(type(v))


def _toml(data):
    top = [f"{k} = {_toml_value(v)}" for k, v in data.items()
           if v is not None and not isinstance(v, dict) and k != "targets"]  # TOML has no null
    body = []
    for k, v in data.items():
        if isinstance(v, dict):
            body += ["", f"[{k}]"] + [f"{kk} = {_toml_value(vv)}" for kk, vv in v.items() if vv is not None]
    if isinstance(data.get("targets"), list) and all(isinstance(t, dict) for t in data["targets"]):
        for t in data["targets"]:
            body += ["", "[[targets]]"] + [f"{kk} = {_toml_value(vv)}" for kk, vv in t.items()]
    elif "targets" in data:
        top.append(f"targets = {_toml_value(data['targets'])}")
    return "\n".join(top + body) + "\n"


@st.composite
def scenario_files(draw):
    data = json.loads(json.dumps(DEFAULTS))
    changed = []
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(["leaf", "leaf", "leaf", "weird", "unknown", "section", "list"]))
        if kind in ("leaf", "weird"):
            path = draw(st.sampled_from(LEAVES))
            default = eval_path(DEFAULTS, path)
            value = draw(weird if kind == "weird" else _scale(default))
        elif kind == "unknown":
            section = draw(st.sampled_from([s for s in SECTIONS if isinstance(DEFAULTS[s], dict)]))
            path, value = f"{section}.bogus_{draw(st.integers(0, 9))}", draw(weird)
        elif kind == "section":
            path, value = draw(st.sampled_from(SECTIONS)), draw(weird)
        else:
            path = draw(st.sampled_from(["uavs", "targets"]))
            value = draw(st.one_of(st.just([]), st.lists(st.lists(st.floats(-100, 4500), min_size=2, max_size=2),
                                                         max_size=4),
                                   st.lists(st.fixed_dictionaries({"kind": st.sampled_from(["normal", "uniform", "x"]),
                                                                   "mean": st.lists(st.floats(-1e4, 1e4), min_size=2, max_size=2),
                                                                   "cov": st.just([[1e4, 0.0], [0.0, 1e4]])}),
                                            max_size=3)))
        try:
            _set(data, path, copy.deepcopy(value))  # st.just values are shared objects
        except (KeyError, IndexError, TypeError):
            continue
        changed.append(path)
    return _toml(data), changed


def eval_path(data, path):
    node = data
    for part in re.findall(r"[^.\[\]]+|\[\d+\]", path):
        node = node[int(part[1:-1])] if part.startswith("[") else node[part]
    return node


def _names_a_field(message, changed):
    """The message names a field that was changed (or its section, or a field of the same section)."""
    for path in changed:
        head = re.split(r"\[", path)[0]
        candidates = {path, head, re.sub(r"\[\d+\]$", "", path)}
        if any(c and c in message for c in candidates):
            return True
    return False


@settings(max_examples=max(EXAMPLES, 1000), deadline=None, suppress_health_check=list(HealthCheck))
@given(scenario_files())
def test_scenario_loader_fuzz(tmp_path_factory, case):
    text, changed = case
    f = tmp_path_factory.mktemp("fuzz") / "s.toml"
    f.write_text(text)
    try:
        s = load_scenario(f)
    except ScenarioError as e:
        msg = str(e)
        assert "\n" not in msg and msg, msg
        assert _names_a_field(msg, changed), (msg, changed)
        _record("loader", cases=1, rejected=1)
        return
    _record("loader", cases=1, accepted=1)
    # An accepted scenario builds a world (small grids) or is refused naming its field.
    a = s.area
    if (a.width / a.l_t) * (a.height / a.l_t) <= 40_000:
        try:
            World(s, seed=0)
        except UavSearchError as e:
            assert _names_a_field(str(e), changed + ["area", "targets"]), (str(e), changed)


# --- the command line ---------------------------------------------------------------------

@pytest.fixture
def fast(monkeypatch):
    """Keep every accepted command short: missions of at most 2 steps with a tiny
    optimizer, experiments and benchmarks replaced by quick stand-ins (their
    argument checks all run first, in the CLI)."""
    import uavsearch.bench as bench
    import uavsearch.experiments as experiments
    import uavsearch.mission as mission
    from uavsearch.experiments.common import Outputs

    real = mission.run_mission

    def quick_mission(scenario=None, method="csmtpe", seed=0, *, steps=None, options=None, **kw):
        s = (scenario or Scenario.paper()).replace(**(options or {}))
        s = s.replace(**{"planner.horizon": 2, "igafa.n_p": 4, "igafa.n_it": 1})
        return real(s, method, seed, steps=min(2, s.steps if steps is None else steps), **kw)

    monkeypatch.setattr(mission, "run_mission", quick_mission)
    monkeypatch.setattr(experiments, "run_experiment", lambda name, cfg: Outputs(name, markdown="| x |\n"))
    monkeypatch.setattr(experiments, "write_fig8", lambda out: type("R", (), {"png": out / "fig8.png"})())
    monkeypatch.setattr(bench, "bench_predict", lambda **kw: {"case": "c", "rust_field_us": 1.0, "rust_generic_us": 1.0,
                                                               "numpy_us": 2.0, "ratio_field": 2.0, "ratio_generic": 2.0,
                                                               "rust_fast_us": 1.0, "fast_cutoff": 1e-3, "ratio_fast": 2.0,
                                                               "ratio_fast_to_field": 1.0,
                                                               "fast": [{"cutoff": 1e-3, "us": 1.0, "ratio_to_field": 1.0}]})
    monkeypatch.setattr(bench, "bench_plan", lambda **kw: [])
    # The env timings (seconds of stepping each), the scaling curve (a process
    # per thread count) and --against (a build of another commit) as stand-ins too.
    import uavsearch.bench_against as against
    import uavsearch.bench_envs as envs
    import uavsearch.bench_scaling as scaling

    real_envs = envs.bench_envs
    monkeypatch.setattr(envs, "bench_envs", lambda **kw: _env_figures(real_envs))
    monkeypatch.setattr(scaling, "bench_scaling", lambda **kw: _SCALING_FIGURES)

    def quick_against(commit, rounds, **kw):
        sha = against.resolve(commit)  # the commit is still checked (one line if it is not one)
        row = {"case": "World.step", "args": ["world", "10"], "old_s": 2e-4, "new_s": 1e-4, "ratio": 2.0,
               "ratio_paired": 2.0, "ratio_paired_low": 1.9, "ratio_paired_high": 2.1, "ratio_paired_level": 0.9375,
               "ratio_cpu": 2.0}
        return {"against": sha, "rows": [row], "missions": {"identical": True, "compared": 1, "differ": []}}

    monkeypatch.setattr(against, "bench_against", quick_against)


@functools.lru_cache(maxsize=1)
def _env_figures(bench_envs) -> dict:
    """The env figures of a real but tiny run of `bench_envs` (100 steps, one round), made once per process."""
    return bench_envs(steps=100, rounds=1, peer="/nonexistent/python")


_SCALING_FIGURES = {
    "batch": 16, "cores": 2, "rounds": 1, "env_steps_per_s": 100.0,
    "rows": [{"threads": t, "steps_per_s": 100.0 * t, "steps_per_s_pinned": 100.0 * t, "ratio_to_env": t,
              "ratio_to_env_pinned": t} for t in (1, 2)],
    "model": [{"threads": t, "steps_per_s": 100.0 * t, "ratio_to_env": t} for t in (1, 2, 4, 8, 16)],
    "fit": {"serial_share": 0.05, "serial_us": 50.0, "per_env_us": 60.0},
}


def _tokens(tmp):
    afile = tmp / "afile"
    afile.write_text("x")
    (tmp / "adir").mkdir(exist_ok=True)
    ints = st.one_of(st.integers(-3, 5), st.integers(-2**70, 2**70), st.sampled_from([0, 1, 2, 2**64, 2**63, 10**6 + 1]))
    return {
        "int": ints.map(str),
        "float": st.sampled_from(["1.5", "nan", "inf", "-0", "1e309", "abc", "", "true"]),
        "path": st.sampled_from([str(afile), str(afile / "x.png"), str(tmp / "adir"), str(tmp / "new" / "p.png"),
                                 str(tmp / "p"), str(tmp / "q.xyz"), str(tmp / "r.npz"), "", "/proc/x.png"]),
        "scenario": st.sampled_from(["paper", "3v1", "nope", str(afile), str(tmp / "adir"), str(tmp / "none.toml"), ""]),
        "set": st.one_of(st.sampled_from(["foo.bar=3", "igafa.n_p.x=3", "steps=true", "motion.a_a=NaN", "uavs=[]",
                                          "igafa.n_p=4", "planner.horizon=2", "area.width=1e300", "sensing.p_max=2",
                                          "noequals", "=", "steps=", "planner.mode=rollout", "motion.a_a=1e7",
                                          "targets=[]", "igafa.n_l=100001", "planner.threads=-1"]),
                         st.text(max_size=12)),
        "text": st.one_of(st.text(max_size=10), st.sampled_from(["csmtpe", "pe-ga", "random", "shared", "rollout",
                                                                  "local", "ray", "1,2", "a,b", "0", "3,1"])),
    }


COMMANDS = {
    "run": {"--method": "text", "--seed": "int", "--steps": "int", "--mode": "text", "--set": "set", "--json": None,
            "--record": "path", "--plot": "path", "--plot-steps": "text", "_arg": "scenario"},
    "reproduce": {"--runs": "int", "--out": "path", "--backend": "text", "--workers": "int", "--steps": "int",
                  "--set": "set", "--reports": "path", "--rebuild": None,
                  "_arg": st.sampled_from(["fig8", "table4", "all", "nope", ""])},
    "bench": {"--json": None, "--repeats": "int", "--numpy-repeats": "int", "--plan-repeats": "int",
              "--skip-plan": None, "--skip-rollout": None, "--skip-env": None, "--env-steps": "int",
              "--peer-python": "path", "--against": "text", "--rounds": "int", "--scaling": None},
    "demo": {"--out": "path"},
    "replay": {"_arg": "path", "--gif": "path", "--mp4": "path", "--html": "path", "--fps": "float", "--png": "path",
               "--png-at": "text", "--geojson": "path", "--maps": "text", "--scale": "text"},
    "scenario show": {"_arg": "scenario"},
    "scenario list": {},
    # Issue 18: the study commands and the GeoJSON converter.
    "sweep": {"_arg": "scenario", "--methods": "text", "--seeds": "text", "--out": "path", "--steps": "int",
              "--set": "set", "--grid": "set", "--backend": "text"},
    "compare": {"_arg": "path", "--baseline": "text", "--at": "text", "--out": "path"},
    "scenario from-geojson": {"_arg": "path", "--l-u": "float", "--out": "path"},
    "": {"--help": None, "--bogus": None},
}


@st.composite
def argvs(draw, tokens):
    cmd = draw(st.sampled_from(list(COMMANDS)))
    spec = COMMANDS[cmd]
    argv = cmd.split()
    if "_arg" in spec and draw(st.booleans()):
        a = spec["_arg"]
        argv.append(draw(tokens[a] if isinstance(a, str) else a))
    for _ in range(draw(st.integers(0, 4))):
        opts = [o for o in spec if o != "_arg"]
        if not opts or draw(st.integers(0, 9)) == 0:
            argv.append(draw(st.sampled_from(["--x", "-", "--", "extra", "--steps"])))
            continue
        o = draw(st.sampled_from(opts))
        argv.append(o)
        kind = spec[o]
        if kind is not None and draw(st.integers(0, 12)) > 0:
            argv.append(draw(tokens[kind]))
    if cmd == "sweep":
        argv += ["--workers", "1"]  # no process pool per example (its start-up is a second)
    if cmd in ("reproduce", "sweep") and "--backend" in argv:
        i = argv.index("--backend")
        if i + 1 < len(argv) and argv[i + 1] == "ray":
            argv[i + 1] = "local"  # no Ray cluster in the fuzz; its failures are tested on their own
    return argv


#: The CLI fuzz in shards of their own (each its own seed and a quarter of
#: the examples), so that pytest-xdist spreads them over the cores.
CLI_SHARDS = 4


@pytest.mark.slow
@pytest.mark.parametrize("shard", range(CLI_SHARDS))
def test_cli_fuzz(tmp_path, monkeypatch, capsys, fast, shard):
    monkeypatch.chdir(tmp_path)
    tokens = _tokens(tmp_path)
    seen = {"cases": 0, "tracebacks": 0, "exit": {}}
    examples = max(EXAMPLES // 4, 250) // CLI_SHARDS

    @seed(7919 * shard + 1)
    @settings(max_examples=examples, deadline=None, suppress_health_check=list(HealthCheck), database=None)
    @given(argvs(tokens))
    def one(argv):
        rc = main(argv)
        cap = capsys.readouterr()
        seen["cases"] += 1
        seen["exit"][rc] = seen["exit"].get(rc, 0) + 1
        assert rc in (0, 1, 2), (argv, rc, cap.err[-500:])
        assert "Traceback" not in cap.err and "internal error" not in cap.err, (argv, cap.err[-2000:])
        lines = [ln for ln in cap.err.splitlines() if ln.strip()]
        if rc and not lines:
            assert "Usage" in cap.out, (argv, cap.out[-300:])  # no command given: the help, exit 2
        elif rc:
            assert len(lines) == 1 and lines[0].startswith("error: "), (argv, cap.err[-800:])

    one()
    _record("cli", cases=seen["cases"], **{f"exit_{k}": v for k, v in seen["exit"].items()})
    assert seen["cases"] >= examples and set(seen["exit"]) >= {0, 2}
