"""The statistics every report uses: one place, so that tables and figures of
``reproduce`` (and of sweeps and comparisons) show the same intervals.

- A mean gets a Student-t interval, cut to the range the quantity can take
  (targets found lie in [0, N_T]; a share of the gain is not bounded above
  when a short run beats the reference, so it has no upper bound).
- Methods are compared on the same seeds: the interval of the mean paired
  difference (Student t on the differences), cut to its feasible range.
- A share of missions gets a Wilson score interval (scipy's ``binomtest``).
- A median (of paired timing ratios, say) gets the distribution-free
  interval between two order statistics (the sign test's), with the level it
  reaches: at small n it cannot reach every level, and one slow round cannot
  drag it as it drags a mean.
- A zero-width interval (every run equal) never flags a difference: it says
  nothing about how far the runs could spread.
- Fewer than ``SMALL_N`` runs gives a warning: the t interval assumes a
  roughly normal mean, which a handful of counts does not give.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

#: Below this many runs, intervals come with a warning.
SMALL_N = 10
LEVEL = 0.95


class SmallSampleWarning(UserWarning):
    """An interval from fewer than SMALL_N runs."""


@dataclass(frozen=True)
class Interval:
    """An estimate with its confidence interval [low, high] from n runs."""

    estimate: float
    low: float
    high: float
    n: int

    @property
    def half_width(self) -> float:
        """The larger distance from the estimate to an end (the ± of a table)."""
        return max(self.estimate - self.low, self.high - self.estimate)

    @property
    def width(self) -> float:
        return self.high - self.low

    def contains(self, value: float) -> bool:
        return self.low <= value <= self.high

    def differs_from(self, value: float | None) -> bool:
        """Whether `value` lies outside the interval; never for a zero-width or undefined one."""
        if value is None or not (self.width > 0) or math.isnan(self.width):
            return False
        return not self.contains(value)

    def excludes_zero(self) -> bool:
        return self.differs_from(0.0)

    def fmt(self, digits: int = 2, percent: bool = False) -> str:
        """'m ± h' for a symmetric interval, 'm [low, high]' for one cut at a bound or skewed."""
        k, u = (100.0, "%") if percent else (1.0, "")
        m = self.estimate * k
        if math.isnan(self.low) or math.isnan(self.high):
            return f"{m:.{digits}f}{u}"
        lo, hi = self.low * k, self.high * k
        if abs((m - lo) - (hi - m)) < 0.5 * 10 ** -digits:
            return f"{m:.{digits}f} ± {hi - m:.{digits}f}{u}"
        return f"{m:.{digits}f}{u} [{lo:.{digits}f}, {hi:.{digits}f}]"


def warn_if_small(n: int, what: str = "runs") -> None:
    if 0 < n < SMALL_N:
        warnings.warn(f"only {n} {what}: intervals from fewer than {SMALL_N} are rough", SmallSampleWarning, stacklevel=3)


def _t_interval(v: np.ndarray, lo: float | None, hi: float | None, level: float) -> Interval:
    from scipy import stats

    n = int(v.size)
    if n == 0:
        return Interval(math.nan, math.nan, math.nan, 0)
    m = float(v.mean())
    if n == 1:
        return Interval(m, math.nan, math.nan, 1)
    sd = float(v.std(ddof=1))
    if sd == 0.0:
        low = high = m
    else:
        low, high = stats.t.interval(level, n - 1, loc=m, scale=sd / math.sqrt(n))
    low = max(low, lo) if lo is not None else low
    high = min(high, hi) if hi is not None else high
    return Interval(m, float(low), float(high), n)


def mean_interval(values: Iterable[float], lo: float | None = None, hi: float | None = None,
                  level: float = LEVEL, warn: bool = True) -> Interval:
    """The mean of `values` and its Student-t interval, cut to [lo, hi]."""
    v = np.asarray(list(values), dtype=float)
    if warn:
        warn_if_small(v.size)
    return _t_interval(v, lo, hi, level)


def paired_difference(a: Sequence[float], b: Sequence[float], lo: float | None = None, hi: float | None = None,
                      level: float = LEVEL, warn: bool = True) -> Interval:
    """Mean of a - b over runs paired by seed (a[i] and b[i] share seed i), with
    its Student-t interval, cut to [lo - hi, hi - lo] when the values lie in [lo, hi]."""
    x, y = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if x.shape != y.shape:
        raise ValueError(f"paired samples differ in length: {x.size} and {y.size}")
    if warn:
        warn_if_small(x.size, "paired runs")
    span = (hi - lo) if lo is not None and hi is not None else None
    return _t_interval(x - y, -span if span is not None else None, span, level)


def wilson(successes: int, n: int, level: float = LEVEL) -> Interval:
    """A share and its Wilson score interval (always inside [0, 1])."""
    from scipy.stats import binomtest

    if n == 0:
        return Interval(math.nan, math.nan, math.nan, 0)
    ci = binomtest(int(successes), int(n)).proportion_ci(confidence_level=level, method="wilson")
    return Interval(successes / n, float(ci.low), float(ci.high), int(n))


def median_interval(values: Iterable[float], level: float = LEVEL) -> tuple[Interval, float]:
    """The median of `values` and its distribution-free interval
    [x_(k), x_(n+1-k)] between order statistics (1-based, ascending), with
    the largest k whose coverage 1 - 2 P(Bin(n, 1/2) <= k - 1) is at least
    `level`. Returned with the coverage it has: where no k reaches `level`
    (n <= 5 at 95%), the interval is [min, max] and its coverage is below it."""
    from scipy.stats import binom

    v = np.sort(np.asarray(list(values), dtype=float))
    n = int(v.size)
    if n == 0:
        return Interval(math.nan, math.nan, math.nan, 0), math.nan
    m = float(np.median(v))
    if n == 1:
        return Interval(m, math.nan, math.nan, 1), 0.0
    coverage = lambda k: 1.0 - 2.0 * float(binom.cdf(k - 1, n, 0.5))  # noqa: E731
    k = 1
    while k + 1 <= (n + 1) // 2 and coverage(k + 1) >= level:
        k += 1
    return Interval(m, float(v[k - 1]), float(v[n - k]), n), coverage(k)


def restricted_mean_time(found_steps: Sequence[int | None], limit: int) -> float:
    """The mean of min(T, limit) over targets, a target never found counting as
    found at the limit (the restricted mean time to find, censored at the limit)."""
    return float(np.mean([limit if f is None else min(int(f), limit) for f in found_steps])) if found_steps else math.nan


def time_to_all(found_steps: Sequence[int | None], limit: int) -> int:
    """The step at which every target was found, or the limit when some never was (censored)."""
    if any(f is None for f in found_steps):
        return limit
    return min(max(int(f) for f in found_steps), limit) if found_steps else 0


def stratified_difference(strata: Sequence[tuple[Sequence[float], Sequence[float]]], lo: float | None = None,
                          hi: float | None = None, level: float = LEVEL) -> Interval:
    """The mean over strata (scenarios, say) of each stratum's mean paired
    difference a - b, each stratum weighted equally, with its t interval: the
    variance is sum_s var_s / n_s / S^2 (the strata are fixed, the seeds drawn)
    and the degrees of freedom Welch-Satterthwaite's. Cut to [lo - hi, hi - lo]
    when the values lie in [lo, hi]. A stratum of one pair adds its difference
    but no variance; with no variance at all the interval has zero width."""
    from scipy import stats

    means, parts, dfs = [], [], []
    for a, b in strata:
        x, y = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        if x.shape != y.shape:
            raise ValueError(f"paired samples differ in length: {x.size} and {y.size}")
        if x.size == 0:
            continue
        d = x - y
        means.append(float(d.mean()))
        if d.size > 1:
            parts.append(float(d.var(ddof=1)) / d.size)
            dfs.append(d.size - 1)
    k = len(means)
    if k == 0:
        return Interval(math.nan, math.nan, math.nan, 0)
    n = sum(len(a) for a, _ in strata)
    m = float(np.mean(means))
    v = sum(parts) / k**2
    if not parts:
        return Interval(m, math.nan, math.nan, n)
    if v == 0.0:
        low = high = m
    else:
        df = (sum(parts) ** 2) / sum(p**2 / f for p, f in zip(parts, dfs) if p > 0)
        half = float(stats.t.ppf(0.5 + level / 2, df)) * math.sqrt(v)
        low, high = m - half, m + half
    span = (hi - lo) if lo is not None and hi is not None else None
    if span is not None:
        low, high = max(low, -span), min(high, span)
    return Interval(m, float(low), float(high), n)
