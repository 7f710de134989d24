"""The command line: its outputs, and one-line errors with exit code 2."""

import json

import pytest

from uavsearch.cli import main


def test_reproduce_fig8_writes_the_panel(tmp_path, capsys):
    assert main(["reproduce", "fig8", "--out", str(tmp_path)]) == 0
    png = tmp_path / "fig8" / "fig8.png"
    assert png.exists() and png.stat().st_size > 20_000
    assert "fig8" in capsys.readouterr().out


@pytest.mark.slow
def test_bench_json(capsys):
    """Eq 10's timings and the planning table (shared mode, one step a cell; the
    envs are timed in test_env, rollout mode is the same code with another mode)."""
    assert main(["bench", "--json", "--repeats", "5", "--numpy-repeats", "2", "--plan-repeats", "1", "--skip-rollout",
                 "--skip-env"]) == 0
    out = json.loads(capsys.readouterr().out)
    r = out["predict"]
    assert r["rust_field_us"] > 0 and r["numpy_us"] > 0
    assert r["ratio_field"] == pytest.approx(r["numpy_us"] / r["rust_field_us"])
    from uavsearch.bench import HORIZONS, PLAN_GRID

    rows = out["plan"]
    assert [(x["n_u"], x["n_k"], x["mode"]) for x in rows] == [(n_u, n_k, "shared") for _, n_u in PLAN_GRID for n_k in HORIZONS]
    for x in rows:
        assert x["plan_ms"] > 0 and 0 < x["objective_calls"] <= x["evaluations"]
        assert 0 <= x["steps_shared"] < 1
        assert x["ratio_objective"] == pytest.approx(x["numpy_objective_us"] / x["objective_us"])
    assert out["env"] is None


@pytest.mark.parametrize(
    "argv",
    [["reproduce", "nope"], ["bench", "--repeats", "0"], ["bogus"], ["scenario", "show", "/no/such.toml"], ["bench", "--x"]],
)
def test_errors_are_one_line_with_exit_code_2(argv, capsys):
    assert main(argv) == 2
    errs = capsys.readouterr().err.strip().splitlines()
    assert len(errs) == 1 and errs[0].startswith("error: ")


def test_bad_scenario_file_names_the_field(tmp_path, capsys):
    f = tmp_path / "bad.toml"
    f.write_text("[sensing]\np_max = 1.5\n")
    assert main(["scenario", "show", str(f)]) == 2
    err = capsys.readouterr().err
    assert "sensing.p_max" in err and "[0, 1]" in err


def test_scenario_show_round_trips(tmp_path, capsys):
    assert main(["scenario", "show", "paper"]) == 0
    f = tmp_path / "copy.toml"
    f.write_text(capsys.readouterr().out)
    assert main(["scenario", "show", str(f)]) == 0


def test_scenario_show_says_which_horizon_an_unset_one_resolves_to(tmp_path, capsys):
    """Issue 20: planner.horizon unset is left out of the TOML; show says the N_K it resolves to (the core's)."""
    f = tmp_path / "flat.toml"
    f.write_text('[[targets]]\nkind = "uniform"\n')
    assert main(["scenario", "show", str(f)]) == 0
    text = capsys.readouterr().out
    assert text.startswith("# N_K = 5:") and "\nhorizon =" not in text and "horizon_flat = 5" in text
    assert main(["scenario", "show", "paper"]) == 0
    text = capsys.readouterr().out
    assert "# N_K" not in text and "\nhorizon = 20" in text


def test_scenario_show_says_which_warm_start_auto_resolves_to(tmp_path, capsys):
    """Issue 20: planner.warm_start = auto (the default) is hold with a prior and off on a flat map (the core's
    Scenario::warm_start); show says which, and says nothing where the value is set (the paper: off)."""
    flat = tmp_path / "flat.toml"
    flat.write_text('[[targets]]\nkind = "uniform"\n')
    prior = tmp_path / "prior.toml"
    prior.write_text('name = "mine"\n')
    lines = {}
    for f in (flat, prior):
        assert main(["scenario", "show", str(f)]) == 0
        lines[f.stem] = [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("# warm start")]
    assert lines["flat"] == ["# warm start = off: planner.warm_start is auto (hold with a prior, off on a flat initial map)"]
    assert lines["prior"][0].startswith("# warm start = hold:")
    assert main(["scenario", "show", "paper"]) == 0
    text = capsys.readouterr().out
    assert "# warm start" not in text and 'warm_start = "off"' in text
