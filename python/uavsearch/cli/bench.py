"""``uavsearch bench``: the Rust core against the numpy transcriptions, the
planning step on Table 5's grid and the envs against dsse, medians of one run.
Registered on the app of ``uavsearch.cli``, whose ``main`` maps every error to
one line."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Optional

import typer
from rich.table import Table

from .app import app, err, out
from .inputs import _int


@app.command()
def bench(
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
    repeats: int = typer.Option(200, help="Samples of the Rust predict step."),
    numpy_repeats: int = typer.Option(30, help="Samples of the numpy transcription."),
    plan_repeats: int = typer.Option(3, help="Planning steps timed per cell of the grid (shared mode)."),
    skip_plan: bool = typer.Option(False, "--skip-plan", help="Only time Eq 10."),
    skip_rollout: bool = typer.Option(False, "--skip-rollout", help="Time the planner in shared mode only."),
    skip_env: bool = typer.Option(False, "--skip-env", help="Do not time the envs (uavsearch.env)."),
    env_steps: int = typer.Option(1000, "--env-steps", min=100, help="Env steps timed per round (7 rounds)."),
    peer_python: Optional[Path] = typer.Option(None, "--peer-python",
                                               help="A Python that has dsse 1.1.9 (default: this one, or build/peer from make peer)."),
    against: Optional[str] = typer.Option(None, "--against", metavar="COMMIT",
                                          help="Time this build side by side with COMMIT's (built once into build/base-COMMIT) "
                                               "and check that both give the same missions; nothing else is timed."),
    rounds: Optional[int] = typer.Option(None, "--rounds", min=1, show_default=False,
                               help="Rounds of each case with --against (default 9: the paired ratios' interval "
                                    "then reaches 96.1%) or --scaling (default 5), alternating."),
    scaling: bool = typer.Option(False, "--scaling",
                                 help="Time 16 batched envs on 1, 2, ... threads (free and pinned), one env, and the model of "
                                      "more cores from them; nothing else is timed."),
):
    """Time the Rust core against the numpy transcriptions in one run (medians, one core)."""
    from rich.progress import Progress

    from ..bench import HORIZONS, PLAN_GRID, bench_plan, bench_predict

    if against is not None:
        return _bench_against(against, rounds, as_json)
    if scaling:
        return _bench_scaling(env_steps, rounds, as_json)

    repeats = _int("repeats", repeats, "--repeats")
    numpy_repeats = _int("numpy_repeats", numpy_repeats, "--numpy-repeats")
    plan_repeats = _int("plan_repeats", plan_repeats, "--plan-repeats")
    with err.status("timing Eq 10 (predict) ..."):
        r = bench_predict(repeats=repeats, numpy_repeats=numpy_repeats)
    rows = []
    if not skip_plan:
        modes = ("shared",) if skip_rollout else ("shared", "rollout")
        with Progress(console=err, transient=True) as bar:
            task = bar.add_task("timing planning steps", total=len(PLAN_GRID) * len(HORIZONS) * len(modes))
            rows = bench_plan(modes=modes, repeats=plan_repeats, progress=lambda: bar.advance(task))
    envs = None
    if not skip_env:
        envs = _bench_envs(env_steps, peer_python)
    if as_json:
        figures = {"predict": r, "plan": rows, "env": envs}
        for key in ("env_steps_per_s", "env_steps_per_s_batched", "world_steps_per_s", "dsse_steps_per_s",
                    "env_steps_per_cpu_s", "world_steps_per_cpu_s"):
            figures[key] = envs[key] if envs else None
        print(json.dumps(figures))
        return
    t = Table(title=f"{r['case']} (medians; one core)")
    for col in ("implementation", "time per step", "numpy / this"):
        t.add_column(col)
    t.add_row("Rust core, world path (force tables)", f"{r['rust_field_us']:.0f} µs", f"{r['ratio_field']:.1f}x")
    t.add_row("Rust core, model.predict (any UAV pose)", f"{r['rust_generic_us']:.0f} µs", f"{r['ratio_generic']:.1f}x")
    for x in r["fast"]:
        t.add_row(f"Rust core, fast physics (maps.force_cutoff = {x['cutoff']:g}; {x['ratio_to_field']:.2f}x the exact path)",
                  f"{x['us']:.0f} µs", f"{r['numpy_us'] / x['us']:.1f}x")
    t.add_row("numpy transcription", f"{r['numpy_us']:.0f} µs", "1.0x")
    out.print(t)
    if rows:
        p = Table(title="CSMTPE planning step (Table 5 grid; the paper's MATLAB: 3.1 s to 8.5 s)")
        for col in ("N_U", "N_K", "mode", "planning step", "candidates", "objective calls", "steps shared", "objective",
                    "objectives/s", "numpy objective", "numpy / this"):
            p.add_column(col)
        for x in rows:
            p.add_row(str(x["n_u"]), str(x["n_k"]), x["mode"], f"{x['plan_ms']:.0f} ms", str(x["evaluations"]),
                      str(x["objective_calls"]), f"{x['steps_shared']:.0%}", f"{x['objective_us']:.0f} µs", f"{x['objectives_per_s']:.0f}",
                      f"{x['numpy_objective_us'] / 1e3:.1f} ms", f"{x['ratio_objective']:.0f}x")
        out.print(p)
    if envs:
        _print_envs(envs)


def _bench_envs(steps: int, peer_python: Optional[Path]) -> Optional[dict]:
    try:
        from ..bench_envs import bench_envs
    except ImportError as e:  # the extra uavsearch[env] is not installed
        err.print(f"env benchmark skipped: {e} (pip install uavsearch[env])")
        return None
    from rich.progress import Progress

    with Progress(console=err, transient=True) as bar:
        task = bar.add_task("timing envs", total=7)
        return bench_envs(steps=steps, peer=str(peer_python) if peer_python else None, progress=lambda: bar.advance(task))


def _print_envs(e: dict) -> None:
    t = Table(title=f"Env steps per second, {e['case']} (medians of {len(e['rounds']['env'])} rounds, one run)",
              caption="one env: PettingZoo steps with observations, masks, rewards and infos; World.step: the same "
                      "moves without the env; CPU: steps per second of CPU time (batched: of all threads), which "
                      "a busy machine disturbs less")
    for col in ("", "steps/s", "ratio", "CPU steps/s", "CPU ratio"):
        t.add_column(col)
    one, one_cpu = e["env_steps_per_s"], e["env_steps_per_cpu_s"]
    g = e["peer_grid"]  # dsse's grid, cells a side
    t.add_row("World.step alone", f"{e['world_steps_per_s']:.0f}", f"{e['world_steps_per_s'] / one:.2f}x",
              f"{e['world_steps_per_cpu_s']:.0f}", f"{e['world_steps_per_cpu_s'] / one_cpu:.2f}x")
    t.add_row("one env", f"{one:.0f}", "1.00x", f"{one_cpu:.0f}", "1.00x")
    if e.get("env_steps_per_s_two"):
        t.add_row("one env, Eq 10 on 2 threads (maps.threads = 2; CPU of both)", f"{e['env_steps_per_s_two']:.0f}",
                  f"{e['ratio_two']:.2f}x", f"{e['env_steps_per_cpu_s_two']:.0f}", f"{e['env_steps_per_cpu_s_two'] / one_cpu:.2f}x")
    if e.get("env_steps_per_s_grid"):
        t.add_row(f"one env on dsse's grid ({g} x {g} probability cells)", f"{e['env_steps_per_s_grid']:.0f}",
                  f"{e['ratio_grid']:.2f}x", f"{e['env_steps_per_cpu_s_grid']:.0f}", f"{e['env_steps_per_cpu_s_grid'] / one_cpu:.2f}x")
    for k in ("fast", "fastest"):
        t.add_row(f"one env, fast physics (maps.force_cutoff = {e[f'{k}_cutoff']:g})", f"{e[f'env_steps_per_s_{k}']:.0f}",
                  f"{e[f'ratio_{k}']:.2f}x", f"{e[f'env_steps_per_cpu_s_{k}']:.0f}", f"{e[f'env_steps_per_cpu_s_{k}'] / one_cpu:.2f}x")
    t.add_row(f"{e['batch']} envs batched, {e['threads']} threads", f"{e['env_steps_per_s_batched']:.0f}",
              f"{e['ratio_batched']:.2f}x", f"{e['env_steps_per_cpu_s_batched']:.0f}", f"{e['batch_cpu_efficiency']:.2f}x")
    if e.get("env_steps_per_s_batched_pinned"):
        t.add_row(f"{e['batch']} envs batched, threads pinned (uavsearch.pin_threads)", f"{e['env_steps_per_s_batched_pinned']:.0f}",
                  f"{e['ratio_batched_pinned']:.2f}x", f"{e['env_steps_per_cpu_s_batched_pinned']:.0f}",
                  f"{e['env_steps_per_cpu_s_batched_pinned'] / one_cpu:.2f}x")
    t.add_row(f"{e['batch']} plain envs (SyncVectorEnv)", f"{e['env_steps_per_s_sync']:.0f}",
              f"{e['env_steps_per_s_sync'] / one:.2f}x", f"{e['env_steps_per_cpu_s_sync']:.0f}",
              f"{e['env_steps_per_cpu_s_sync'] / one_cpu:.2f}x")
    if e["dsse_steps_per_s"]:
        two = f"; {1 / e['ratio_dsse_to_two']:.2f}x of it on 2 threads" if e.get("ratio_dsse_to_two") else ""
        t.add_row(f"dsse 1.1.9, 3 drones, {g} x {g} (one env {1 / e['ratio_dsse_to_env']:.2f}x of it{two})", f"{e['dsse_steps_per_s']:.0f}",
                  f"{e['ratio_dsse_to_env']:.2f}x", f"{e['dsse_steps_per_cpu_s']:.0f}", f"{e['ratio_dsse_to_env_cpu']:.2f}x")
    else:
        t.add_row("dsse 1.1.9", "not installed (make peer)", "-", "-", "-")
    out.print(t)
    paired = [f"{label} {p['median']:.2f}x [{p['low']:.2f}, {p['high']:.2f}]" for label, p in
              (("one env / dsse", e["paired"]["env_to_dsse"]), ("2 threads / dsse", e["paired"]["two_to_dsse"]),
               ("on dsse's grid / dsse", e["paired"]["grid_to_dsse"]),
               (f"{e['batch']} batched / one env", e["paired"]["batched_to_env"])) if p and p["low"] is not None]
    if paired:
        cover = e["paired"]["batched_to_env"]["coverage"]
        out.print(f"Paired by round (median [interval, {100 * cover:.1f}% coverage]): " + "; ".join(paired), markup=False, soft_wrap=True)


def _bench_against(commit: str, rounds: int | None, as_json: bool) -> None:
    from rich.progress import Progress

    from ..bench_against import CASES, ROUNDS, bench_against

    rounds = rounds or ROUNDS
    with Progress(console=err, transient=True) as bar:
        task = bar.add_task(f"timing this build against {commit}", total=len(CASES) * rounds)
        r = bench_against(commit, rounds, progress=lambda: bar.advance(task), log=lambda s: err.print(s))
    if as_json:
        print(json.dumps(r))
        return
    levels = sorted({x["ratio_paired_level"] for x in r["rows"]})
    level = ("none at one round" if rounds < 2 else f"{100 * levels[0]:.1f}%" if len(levels) == 1
             else "the level each row reaches")
    t = Table(title=f"This build against {r['against'][:12]}: medians of {rounds} alternating rounds, one run",
              caption="ratio: the older build's time over this one's (> 1: this is faster); paired: the median of "
                      f"the rounds' ratios and its distribution-free interval ({level})")
    for col in ("case", f"{r['against'][:8]}", "this", "ratio", "paired [interval]", "CPU ratio"):
        t.add_column(col)
    for x in r["rows"]:
        unit = 1e3 if x["args"][0] == "plan" else 1e6
        u = "ms" if x["args"][0] == "plan" else "µs"
        cpu = f"{x['ratio_cpu']:.2f}x" if x["ratio_cpu"] else "-"
        lo, hi = x["ratio_paired_low"], x["ratio_paired_high"]
        paired = f"{x['ratio_paired']:.2f}x" + ("" if lo is None or hi is None else f" [{lo:.2f}, {hi:.2f}]")
        t.add_row(x["case"], f"{x['old_s'] * unit:.1f} {u}", f"{x['new_s'] * unit:.1f} {u}", f"{x['ratio']:.2f}x",
                  paired, cpu)
    out.print(t)
    m = r["missions"]
    if m is not None:
        out.print(f"missions, env observations and Eq 10 ({m['compared']} digests): "
                  + ("identical" if m["identical"] else "DIFFER: " + ", ".join(m["differ"])))


def _bench_scaling(steps: int, rounds: int | None, as_json: bool) -> None:
    from rich.progress import Progress

    from ..bench_scaling import ROUNDS, bench_scaling, default_threads

    rounds = rounds or ROUNDS
    with Progress(console=err, transient=True) as bar:
        task = bar.add_task("timing the batch on each thread count", total=rounds * len(default_threads()))
        r = bench_scaling(steps=steps, rounds=rounds, progress=lambda: bar.advance(task))
    if as_json:
        print(json.dumps(r))
        return
    t = Table(title=f"{r['batch']} batched envs by threads (paper scenario, random actions; medians of {r['rounds']} rounds, "
                    f"a process per count; {r['cores']} cores here)",
              caption=f"one env: {r['env_steps_per_s']:.0f} steps/s; pinned: UAVSEARCH_PIN_THREADS=1")
    for col in ("threads", "steps/s", "x one env", "pinned steps/s", "pinned x one env"):
        t.add_column(col)
    for x in r["rows"]:
        t.add_row(str(x["threads"]), f"{x['steps_per_s']:.0f}", f"{x['ratio_to_env']:.2f}x", f"{x['steps_per_s_pinned']:.0f}",
                  f"{x['ratio_to_env_pinned']:.2f}x")
    out.print(t)
    if r["fit"]:
        f = r["fit"]
        m = Table(title="Model of more cores: W(t) = s + p ceil(16 / t) / 16 a batched step (s, p from the pinned 1 and 2)",
                  caption=f"serial part s = {f['serial_us']:.0f} µs a step ({f['serial_share']:.1%} of one thread's); "
                          f"an env's work {f['per_env_us']:.0f} µs")
        for col in ("threads", "steps/s (model)", "x one env (model)"):
            m.add_column(col)
        for x in r["model"]:
            m.add_row(str(x["threads"]), f"{x['steps_per_s']:.0f}", f"{x['ratio_to_env']:.2f}x")
        out.print(m)
