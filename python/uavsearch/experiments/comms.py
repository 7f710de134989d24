"""Limited communication (issue 21, beyond the paper's convention (ii)):
CSMTPE with each UAV on its own maps and planning for itself, under lossy,
late and range-limited links, paired with the paper's central planner on
ideal links (``uavsearch reproduce comms-links``); and the planning time of
both against N_U up to 24 (``comms-timing``, a benchmark). ``uavsearch
reproduce comms`` runs both. docs/comms.md shows the results."""

from __future__ import annotations

import math

import numpy as np

from ..plots.experiments import plot_comms, plot_comms_range, plot_series, save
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


#: The range curve on 6:4 (``comms-range``): the direct-link ranges, metres, down to one cell (l_U = 100 m).
CURVE = (100.0, 250.0, 500.0, 1000.0, 2000.0)
#: The loss axis (``comms-range-loss``): this loss per message at these ranges (None: full links).
CURVE_LOSS = 0.3
LOSS_AT = (250.0, 1000.0, None)
REFERENCE = "decentralised, ideal links"


def _curve_name(r: float | None, loss: float = 0.0) -> str:
    where = "ideal links" if r is None else f"range {_label(r)}"
    return f"decentralised, {where}" + (f", p_loss {loss:g}" if loss else "")


def _curve_variant(r: float | None, loss: float = 0.0) -> tuple[str, dict]:
    comms = FULL if r is None else {"range": r}
    return "csmtpe", {"comms": {**comms, **({"p_loss": loss} if loss else {})}}


def range_variants() -> dict[str, tuple[str, dict]]:
    """The range curve: decentralised planning at each range of CURVE and on full links (the reference)."""
    return {_curve_name(r): _curve_variant(r) for r in (None, *CURVE)}


def loss_variants() -> dict[str, tuple[str, dict]]:
    """The loss axis: CURVE_LOSS at each range of LOSS_AT, beside the same ranges without loss."""
    v = {_curve_name(None): _curve_variant(None)}
    for r in LOSS_AT:
        v[_curve_name(r)] = _curve_variant(r)
        v[_curve_name(r, CURVE_LOSS)] = _curve_variant(r, CURVE_LOSS)
    return v


def _slope(per_range: list[list[float]], xs: list[float]) -> list[float]:
    """Per seed, the least-squares slope of a measure against log10 of the range (per decade of range)."""
    x = np.log10(np.asarray(xs))
    y = np.asarray(per_range, dtype=float)  # (ranges, seeds)
    xc = x - x.mean()
    return [float(v) for v in (xc[:, None] * (y - y.mean(axis=0))).sum(axis=0) / (xc**2).sum()]


NOTE = ("Decentralised planning throughout, each UAV on its own maps; paired with decentralised planning on ideal "
        "links (full links, no loss, no delay), whose maps are the shared ones, so each difference is what the "
        "range (and the loss) costs. Ranges are direct links, cell centre to cell centre (cells 100 m, the area 4 km "
        "square), relays unlimited; p_loss per message.")


def _curves(cfg: Config, name: str, title: str, variants: dict, axes: dict[str, list[tuple[float, str]]]) -> Outputs:
    """Run `variants` on 6:4 seed by seed; per axis (name -> [(x, variant)]), found at the last step and the
    paired differences from REFERENCE in found and in time to find; a table and a picture."""
    out = _ablation(cfg, name, title, variants, REFERENCE, ("6v4",), NOTE, by_seed=True)
    rows = _rows_of(cfg, out)
    last, limit, nt = _steps(cfg)[-1], _limit(cfg), cfg.scenario("6v4").n_targets
    sel = lambda v, key: [float(x[key]) for x in _select(rows, preset="6v4", variant=v)]  # noqa: E731
    ref_f, ref_t = sel(REFERENCE, f"found_{last}"), sel(REFERENCE, "time_to_find")
    found, d_found, d_time, body = {}, {}, {}, []
    for tag, points in axes.items():
        vs = [v for _, v in points]
        found[tag] = [mean_interval(sel(v, f"found_{last}"), 0, nt, warn=False) for v in vs]
        d_found[tag] = [paired_difference(sel(v, f"found_{last}"), ref_f, 0, nt, warn=False) for v in vs]
        d_time[tag] = [paired_difference(sel(v, "time_to_find"), ref_t, 0, limit, warn=False) for v in vs]
        for v, f, df, dt in zip(vs, found[tag], d_found[tag], d_time[tag]):
            body.append([v, f.fmt(), df.fmt(), dt.fmt(1)])
        ranged = [(x, v) for x, v in points if v != REFERENCE and "ideal" not in v]
        per_seed = [sel(v, f"found_{last}") for _, v in ranged]
        slope = mean_interval(_slope(per_seed, [x for x, _ in ranged]), warn=False)
        body.append([f"{tag}: slope of found at step {last} against log10(range), per seed, mean", slope.fmt(), "",
                     ""])
    out.markdown += "\n" + markdown_table(["setting", f"found at step {last}", "minus ideal links (paired)",
                                           "time to find minus ideal links (paired, steps)"], body)
    out.files.append(write_markdown(
        cfg.out / name / f"{name}-curve.md", f"{title}, {cfg.runs} runs", small_n_note(cfg) + out.markdown,
        f"Paired differences from '{REFERENCE}' on the same seeds (95% t interval of the mean difference). The "
        f"slope: per seed, the least-squares slope of found at step {last} against log10(range) over the axis's "
        "ranges (per decade; positive: fewer found at shorter ranges), then its mean over seeds with its t interval."))
    xs = [x for x, _ in next(iter(axes.values()))]
    labels = [_label(x) if x < 4000 else "ideal" for x in xs]
    band = mean_interval(ref_f, 0, nt, warn=False)
    fig = plot_comms_range(xs, labels, axes, found, d_found, d_time, band, last, cfg.runs)
    out.files.append(save(fig, cfg.out / name / f"{name}-curve.png"))  # {name}.png: the ablation's bars
    return out


def comms_range(cfg: Config) -> Outputs:
    """Found at step 100 and time to find on 6:4 against the direct-link range (CURVE, down to one cell)."""
    return _curves(cfg, "comms-range", "The range curve on 6:4: CSMTPE decentralised against the direct-link range",
                   range_variants(), {"no loss": [*((r, _curve_name(r)) for r in CURVE), (4000.0, REFERENCE)]})


def comms_range_loss(cfg: Config) -> Outputs:
    """The loss axis on 6:4: CURVE_LOSS at the ranges of LOSS_AT, beside the same ranges without loss."""
    pts = lambda loss: [(r or 4000.0, _curve_name(r, loss)) for r in LOSS_AT]  # noqa: E731
    return _curves(cfg, "comms-range-loss", f"Range and loss on 6:4: CSMTPE decentralised, p_loss 0 and {CURVE_LOSS:g}",
                   loss_variants(), {"p_loss 0": pts(0.0), f"p_loss {CURVE_LOSS:g}": pts(CURVE_LOSS)})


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
    "comms-range": (comms_range, "the range curve on 6:4 down to 100 m (decentralised)"),
    "comms-range-loss": (comms_range_loss, "range and loss on 6:4: p_loss 0.3 at 250 m, 1 km and full links"),
    "comms-timing": (comms_timing, "planning time against N_U up to 24, central and decentralised"),
}
