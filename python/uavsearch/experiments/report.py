"""What the mission experiments report beside the mean targets found: per run,
the censored times to find, whether every target was found and the area the
windows covered; per setting, the paired difference from a baseline on the
same seeds, Wilson shares, and the table that shows them (uavsearch.stats)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from ..stats import Interval, mean_interval, paired_difference, restricted_mean_time, time_to_all, wilson
from .common import found_at, markdown_table


def run_metrics(result: dict[str, Any], limit: int, steps: Sequence[int]) -> dict[str, Any]:
    """The flat per-run figures of a mission's stored result (one CSV row's worth).

    - ``found_K``: targets found by step K;
    - ``time_to_find``: the mean over targets of min(T, limit), a target never
      found counting as found at the limit (censored at the limit);
    - ``time_to_all``: the step at which the last target was found, the limit
      if some never was;
    - ``all_found``: whether every target was found by the limit;
    - ``coverage``: the share of mission cells some window covered by the end.
    """
    fs = result["found_step"]
    cov = result.get("covered_per_step") or [float("nan")]
    row: dict[str, Any] = {f"found_{k}": found_at(result, k) for k in steps}
    row.update(
        time_to_find=restricted_mean_time(fs, limit),
        time_to_all=time_to_all(fs, limit),
        all_found=int(all(f is not None and f <= limit for f in fs)),
        coverage=round(float(cov[min(limit, len(cov) - 1)]), 4),
        false_locks=result["false_locks"],
        steps_run=result["steps_run"],
    )
    return row


def _seeds_match(a: list[dict], b: list[dict]) -> None:
    if [x["seed"] for x in a] != [x["seed"] for x in b]:
        raise ValueError("paired comparison over different seeds")


def detail_rows(groups: dict[str, list[dict]], baselines: dict[str, str | None], n_targets: dict[str, int],
                limit: int) -> tuple[list[list[str]], dict[str, dict[str, Interval]]]:
    """One table row per setting: found at the limit, its paired difference
    from the setting's baseline, the censored mean time to find and its paired
    difference, the share of missions that found every target (Wilson), and
    the windows' coverage. Returns the rows and every interval, by setting."""
    out, intervals = [], {}
    last = f"found_{limit}"
    for name, rows in groups.items():
        rows = sorted(rows, key=lambda x: x["seed"])
        nt = n_targets[name]
        found = [x[last] for x in rows]
        iv = {
            "found": mean_interval(found, 0, nt, warn=False),
            "time": mean_interval([x["time_to_find"] for x in rows], 0, limit, warn=False),
            "all": wilson(sum(x["all_found"] for x in rows), len(rows)),
            "coverage": mean_interval([x["coverage"] for x in rows], 0, 1, warn=False),
        }
        base = baselines.get(name)
        d_found = d_time = "-"
        if base is not None and base != name:
            b = sorted(groups[base], key=lambda x: x["seed"])
            _seeds_match(rows, b)
            iv["d_found"] = paired_difference(found, [x[last] for x in b], 0, nt, warn=False)
            iv["d_time"] = paired_difference([x["time_to_find"] for x in rows], [x["time_to_find"] for x in b], 0,
                                             limit, warn=False)
            d_found = iv["d_found"].fmt() + (" †" if iv["d_found"].excludes_zero() else "")
            d_time = iv["d_time"].fmt(1) + (" †" if iv["d_time"].excludes_zero() else "")
        intervals[name] = iv
        out.append([name, iv["found"].fmt(), d_found, iv["time"].fmt(1), d_time, iv["all"].fmt(0, percent=True),
                    iv["coverage"].fmt(0, percent=True)])
    return out, intervals


DETAIL_HEADER = ["setting", "found by the limit", "difference in found (paired)", "mean time to find (censored)",
                 "difference in time (paired)", "all found (Wilson)", "area covered"]


def detail_table(groups: dict[str, list[dict]], baselines: dict[str, str | None], n_targets: dict[str, int],
                 limit: int, baseline_label: str | None = None) -> tuple[str, dict[str, dict[str, Interval]]]:
    """The table of detail_rows, and what its columns mean; without baselines, no difference columns."""
    rows, intervals = detail_rows(groups, baselines, n_targets, limit)
    paired = any(v is not None for v in baselines.values())
    keep = range(len(DETAIL_HEADER)) if paired else [0, 1, 3, 5, 6]
    md = markdown_table([DETAIL_HEADER[i] for i in keep], [[r[i] for i in keep] for r in rows])
    md += "\n"
    if paired:
        md += (f"Paired differences are from {baseline_label} on the same seeds (95% t interval of the mean "
               f"difference; † the interval excludes 0). ")
    md += (f"The time to find is the mean over targets of min(T, {limit}): "
           f"a target not found by step {limit} counts as found at {limit}. All found: the share of missions that "
           f"found every target by step {limit}, with its Wilson interval. Area covered: the share of mission "
           f"cells some UAV's window covered by the end of the mission.\n")
    return md, intervals
