"""The statistics of the reports: intervals inside the feasible range, paired
differences, Wilson shares, no flag from a zero-width interval, small-n warnings."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import stats as sps

from uavsearch import stats


@settings(max_examples=200, deadline=None)
@given(st.lists(st.integers(0, 4), min_size=2, max_size=60))
def test_intervals_of_counts_stay_in_the_feasible_range(found):
    iv = stats.mean_interval(found, lo=0, hi=4, warn=False)
    assert 0 <= iv.low <= iv.estimate <= iv.high <= 4


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 2), st.integers(0, 2)), min_size=2, max_size=60))
def test_paired_differences_stay_in_their_range_and_match_the_t_interval(pairs):
    a, b = np.array(pairs).T
    iv = stats.paired_difference(a, b, lo=0, hi=2, warn=False)
    assert -2 <= iv.low <= iv.estimate <= iv.high <= 2
    assert iv.estimate == pytest.approx(float(np.mean(a - b)))
    d = a - b
    if d.std(ddof=1) > 0:
        lo, hi = sps.t.interval(0.95, len(d) - 1, loc=d.mean(), scale=sps.sem(d))
        assert iv.low == pytest.approx(max(lo, -2)) and iv.high == pytest.approx(min(hi, 2))


def test_a_zero_width_interval_never_flags_a_difference():
    iv = stats.mean_interval([2] * 40, lo=0, hi=2)
    assert iv.width == 0
    assert not iv.differs_from(1.83)
    assert stats.mean_interval([1, 2] * 20, lo=0, hi=2).differs_from(1.6) is False
    assert stats.mean_interval([2] * 39 + [1], lo=0, hi=2).differs_from(1.5)


def test_wilson_matches_the_formula_and_stays_in_0_1():
    for k, n in [(0, 40), (40, 40), (30, 40), (1, 3)]:
        iv = stats.wilson(k, n)
        z = sps.norm.ppf(0.975)
        p = k / n
        centre = (p + z * z / (2 * n)) / (1 + z * z / n)
        half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
        assert iv.low == pytest.approx(centre - half, abs=1e-9) and iv.high == pytest.approx(centre + half, abs=1e-9)
        assert 0 <= iv.low <= iv.estimate <= iv.high <= 1


def test_small_samples_warn():
    with pytest.warns(stats.SmallSampleWarning, match="only 5 runs"):
        stats.mean_interval([1, 2, 1, 2, 2])
    with pytest.warns(stats.SmallSampleWarning):
        stats.paired_difference([1, 2], [2, 2])


def test_censored_times():
    assert stats.restricted_mean_time([10, None], 100) == 55
    assert stats.time_to_all([10, None], 100) == 100
    assert stats.time_to_all([10, 30], 100) == 30


def test_formats():
    assert stats.mean_interval([1, 2] * 10, lo=0, hi=2).fmt() .startswith("1.50 ± ")
    assert stats.wilson(30, 40).fmt(0, percent=True).startswith("75% [")


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(0.1, 10.0), min_size=1, max_size=40), st.sampled_from([0.8, 0.9, 0.95, 0.99]))
def test_median_interval_is_the_sign_tests(values, level):
    iv, cov = stats.median_interval(values, level)
    v = sorted(values)
    n = len(v)
    assert iv.estimate == pytest.approx(float(np.median(v))) and iv.n == n
    if n == 1:
        assert math.isnan(iv.low) and cov == 0.0
        return
    assert iv.low <= iv.estimate <= iv.high
    # The order statistics [x_(k), x_(n+1-k)] with the largest k of coverage >= level, by direct sums.
    cov_of = lambda k: 1 - 2 * sum(math.comb(n, j) for j in range(k)) / 2**n  # noqa: E731
    ks = [k for k in range(1, (n + 1) // 2 + 1) if cov_of(k) >= level]
    k = max(ks) if ks else 1
    assert (iv.low, iv.high) == (v[k - 1], v[n - k])
    assert cov == pytest.approx(cov_of(k))
    assert (cov >= level) == bool(ks)


def test_median_interval_covers_the_median_as_it_says():
    # Lognormal ratios (true median 2), n = 9: the interval claims 96.1%; 4000 draws must not fall far below it.
    rng = np.random.default_rng(0)
    hits = 0
    for _ in range(4000):
        iv, cov = stats.median_interval(2.0 * np.exp(rng.normal(0, 0.3, 9)))
        hits += iv.low <= 2.0 <= iv.high
    assert cov == pytest.approx(1 - 2 * 10 / 512)
    assert hits / 4000 > cov - 0.015
    # At n = 5 no pair of order statistics reaches 95%: [min, max] at 93.75%.
    iv, cov = stats.median_interval([3, 1, 2, 5, 4])
    assert (iv.low, iv.estimate, iv.high, cov) == (1, 3, 5, 0.9375)
