"""Limited communication (issue 21, beyond the paper's convention (ii)):
CSMTPE with each UAV on its own maps and planning for itself, under lossy,
late and range-limited links, paired with the paper's central planner on
ideal links (``uavsearch reproduce comms-links``); and the planning time of
both against N_U up to 24 (``comms-timing``, a benchmark). ``uavsearch
reproduce comms`` runs both. docs/comms.md shows the results."""

from __future__ import annotations

import math

import numpy as np

from ..plots.experiments import plot_comms, plot_series, save
from ..stats import mean_interval, paired_difference
from .ablations import _ablation, _rows_of
from .common import Config, Outputs, markdown_table, small_n_note, write_csv, write_markdown
from .missions import _limit, _select, _steps

BASELINE = "central, ideal links"
#: The direct-link ranges of the range curve, metres (the area is 4 km square).
RANGES = (500.0, 1000.0, 2000.0)
FULL = {"topology": "full"}


def _label(r: float) -> str:
    return f"{r / 1000:g} km" if r >= 1000 else f"{r:g} m"


def link_variants() -> dict[str, tuple[str, dict]]:
    """Each setting's method and scenario options; unset planner.coordination is
    decentralised with [comms]."""
    v: dict[str, tuple[str, dict]] = {BASELINE: ("csmtpe", {}),
                                       "decentralised, ideal links": ("csmtpe", {"comms": FULL})}
    for p in (0.2, 0.5):
        v[f"decentralised, p_loss {p}"] = ("csmtpe", {"comms": {**FULL, "p_loss": p}})
    for d in (2, 5):
        v[f"decentralised, delay {d}"] = ("csmtpe", {"comms": {**FULL, "delay": d}})
    for r in RANGES:
        v[f"decentralised, range {_label(r)}"] = ("csmtpe", {"comms": {"range": r}})
    return v


def comms_links(cfg: Config) -> Outputs:
    name = "comms-links"
    out = _ablation(cfg, name, "Limited communication: CSMTPE decentralised on each UAV's own maps", link_variants(),
                    BASELINE, ("3v2", "6v4"),
                    "Central, ideal links: the paper's planner on the shared maps. Decentralised: each UAV keeps its "
                    "own maps, fed by its readings at once and by the others' as the links deliver them, and plans "
                    "its own controls with the others' last heard plans held fixed (docs/assumptions.md, "
                    "\"Communication\"). Full links unless a range is given; p_loss per message, delay in steps.")
    rows = _rows_of(cfg, out)
    last = _steps(cfg)[-1]
    limit = _limit(cfg)
    xs = [*RANGES, 4000.0]
    ranges = [f"decentralised, range {_label(r)}" for r in RANGES] + ["decentralised, ideal links"]
    axes = {"loss": ["decentralised, ideal links", "decentralised, p_loss 0.2", "decentralised, p_loss 0.5"],
            "delay": ["decentralised, ideal links", "decentralised, delay 2", "decentralised, delay 5"]}
    found, band, time_d, other = {}, {}, {}, {}
    for preset in ("3v2", "6v4"):
        nt, tag = cfg.scenario(preset).n_targets, preset.replace("v", ":")
        sel = lambda v: _select(rows, preset=preset, variant=v)  # noqa: E731
        at = lambda v: mean_interval([float(x[f"found_{last}"]) for x in sel(v)], 0, nt, warn=False)  # noqa: E731
        base = [float(x["time_to_find"]) for x in sel(BASELINE)]
        dt = lambda v: paired_difference([float(x["time_to_find"]) for x in sel(v)], base, 0, limit,  # noqa: E731
                                         warn=False)
        found[tag] = [at(v) for v in ranges]
        band[tag] = at(BASELINE)
        time_d[tag] = [dt(v) for v in ranges]
        for what, vs in axes.items():
            other[f"{tag}, {what}"] = [dt(v) for v in vs]
    labels = [*map(_label, RANGES), "ideal"]
    fig = plot_comms(xs, labels, found, band, time_d, other, last, cfg.runs)
    out.files.append(save(fig, cfg.out / name / f"{name}-range.png"))
    return out


#: The swarm sizes of the timing benchmark.
N_U = (3, 6, 12, 24)


def swarm(n: int, width: float = 4000.0, l_u: float = 100.0) -> list[list[float]]:
    """n start positions on a regular grid over the area (cell centres)."""
    cols = math.ceil(math.sqrt(n))
    rows = math.ceil(n / cols)
    cell = lambda v: (math.floor(v / l_u) + 0.5) * l_u  # noqa: E731
    return [[cell((i % cols + 0.5) * width / cols), cell((i // cols + 0.5) * width / rows)] for i in range(n)]


def comms_timing(cfg: Config) -> Outputs:
    """Planning time per step against N_U, central and decentralised (ideal links), 3:2's targets."""
    name = "comms-timing"
    steps = min(cfg.steps or 5, 5)
    seeds = range(min(cfg.runs, 5))
    modes = {"central": {}, "decentralised": {"comms": FULL}}
    specs = {(n, m, seed): cfg.spec("3v2", "csmtpe", seed, options={"uavs": swarm(n), **o}, steps=steps)
             for n in N_U for m, o in modes.items() for seed in seeds}
    res = cfg.sweep(name, list(specs.values()))
    out = Outputs(name)
    rows = [{"n_u": n, "mode": m, "seed": seed, "planning_ms": float(np.median(res[sp.key]["planning_ms"]))}
            for (n, m, seed), sp in specs.items()]
    out.files.append(write_csv(cfg.out / name / f"{name}.csv", rows))
    get = lambda n, m: [x["planning_ms"] for x in sorted(rows, key=lambda x: x["seed"])  # noqa: E731
                        if (x["n_u"], x["mode"]) == (n, m)]
    body, series = [], {"central": [], "decentralised, all UAVs": [], "decentralised, per UAV": []}
    for n in N_U:
        c, d = get(n, "central"), get(n, "decentralised")
        ivs = [mean_interval(c, 0, warn=False), mean_interval(d, 0, warn=False),
               mean_interval([v / n for v in d], 0, warn=False)]
        ratio = mean_interval([b / a for a, b in zip(c, d)], 0, warn=False)
        for key, iv in zip(series, ivs):
            series[key].append(iv)
        body.append([str(n), *(f"{iv.fmt(1)} ms" for iv in ivs), f"{ratio.fmt(2)}x"])
    out.markdown = markdown_table(["N_U", "central", "decentralised, all UAVs", "decentralised, per UAV",
                                   "decentralised / central (paired)"], body)
    out.files.append(write_markdown(
        cfg.out / name / f"{name}.md", f"Planning time per step against N_U (first {steps} steps, {len(seeds)} seeds)",
        small_n_note(cfg) + out.markdown,
        "Median planning time of a mission's steps, then the mean over seeds with its 95% interval. Decentralised: "
        "every UAV plans in turn on one machine (all UAVs) and one UAV's share of it (per UAV, what each would spend "
        "on board). CSMTPE at the presets' budget (N_P, N_IT, N_L per planning problem), one planning thread; runs "
        "share the machine's cores."))
    fig = plot_series(list(N_U), series, "N_U (UAVs)", "planning time per step (ms)",
                      f"Planning time per step against N_U ({len(seeds)} seeds, 95% intervals)",
                      [str(n) for n in N_U], log="xy")
    out.files.append(save(fig, cfg.out / name / f"{name}.png"))
    return out


COMMS = {
    "comms-links": (comms_links, "limited communication: decentralised CSMTPE under loss, delay and range"),
    "comms-timing": (comms_timing, "planning time against N_U up to 24, central and decentralised"),
}
