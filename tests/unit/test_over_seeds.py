"""Aggregates over seeds on numbers with known answers: mean, IQM, interval, N, band."""

import numpy as np
import pytest

from advcomm.report.over_seeds import Bootstrap, band_over_seeds, over_seeds

BOOT = Bootstrap(resamples=2000, seed=0)


def test_mean_iqm_and_n_of_known_values():
    summary = over_seeds([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 100.0], BOOT)
    assert summary.mean == pytest.approx(16.0)
    assert summary.iqm == pytest.approx(4.5)  # 3, 4, 5, 6: the outlier is trimmed
    assert summary.n == 8
    assert summary.low < summary.mean < summary.high


def test_interval_over_many_seeds_matches_the_normal_theory_interval():
    values = np.random.default_rng(1).normal(5.0, 1.0, size=400)
    summary = over_seeds(values, BOOT)
    half = 1.96 * values.std(ddof=1) / np.sqrt(len(values))
    assert summary.low == pytest.approx(values.mean() - half, abs=0.02)
    assert summary.high == pytest.approx(values.mean() + half, abs=0.02)


def test_one_seed_is_its_own_interval_and_says_n_1():
    summary = over_seeds([0.7], BOOT)
    assert (summary.mean, summary.low, summary.high, summary.n) == (0.7, 0.7, 0.7, 1)


def test_three_seeds_interval_stays_within_their_range():
    summary = over_seeds([0.2, 0.4, 0.9], BOOT)
    assert 0.2 <= summary.low < summary.mean < summary.high <= 0.9
    assert summary.n == 3


def test_no_values_is_an_error():
    with pytest.raises(ValueError, match="no per-seed values"):
        over_seeds([], BOOT)


def test_band_over_seeds_brackets_the_mean_curve():
    curves = np.array([[0.0, 1.0, 2.0], [1.0, 2.0, 3.0], [2.0, 3.0, 4.0]])
    mean, low, high = band_over_seeds(curves, BOOT)
    np.testing.assert_allclose(mean, [1.0, 2.0, 3.0])
    assert np.all(low < mean) and np.all(mean < high)
    assert np.all(low >= curves.min(axis=0)) and np.all(high <= curves.max(axis=0))
    one = band_over_seeds(curves[:1], BOOT)
    for edge in one:
        np.testing.assert_allclose(edge, curves[0])
