"""Autocorrelation, Bubble entropy and the statistics tables on signals with known answers."""

from __future__ import annotations

import functools
import itertools
import math

import numpy as np
import pandas as pd
import pytest

from advcomm.stats import (
    autocorrelation,
    bubble_entropy,
    coherence_decay,
    series_statistic,
    stat_cell,
    statistics_table,
)
from advcomm.stats.tables import DECAY_COLUMNS, STATISTICS_COLUMNS


def rng(seed: int = 0) -> np.random.Generator:
    return np.random.default_rng(seed)


def ar1(phi: float, length: int, seed: int = 0) -> np.ndarray:
    noise = rng(seed).standard_normal(length)
    x = np.zeros(length)
    for t in range(1, length):
        x[t] = phi * x[t - 1] + noise[t]
    return x


def slow_sine(length: int, period: float = 200.0) -> np.ndarray:
    return np.sin(2 * np.pi * np.arange(length) / period)


def random_walk(length: int, seed: int = 0) -> np.ndarray:
    return np.cumsum(rng(seed).standard_normal(length))


def reference_bubble_entropy(x: np.ndarray, m: int) -> float:
    """Manis et al. (2017) from the definition: Rényi-2 entropy of the swap counts."""

    def renyi2(dim: int) -> float:
        windows = np.lib.stride_tricks.sliding_window_view(x, dim)
        swaps = sum(
            (windows[:, i] > windows[:, j]).astype(int)
            for i, j in itertools.combinations(range(dim), 2)
        )
        _, counts = np.unique(swaps, return_counts=True)
        p = counts / counts.sum()
        return -math.log(np.sum(p**2))

    return (renyi2(m + 1) - renyi2(m)) / math.log((m + 1) / (m - 1))


# --- autocorrelation ---------------------------------------------------------------------


def test_white_noise_is_uncorrelated():
    assert abs(autocorrelation(rng(1).standard_normal(20_000))) < 0.05


@pytest.mark.parametrize("signal", [random_walk(2000), slow_sine(2000)], ids=["walk", "sine"])
def test_slow_signals_are_coherent(signal):
    assert autocorrelation(signal) > 0.9


def test_ar1_recovers_phi_and_its_powers():
    x = ar1(0.5, 50_000, seed=2)
    assert autocorrelation(x, lag=1) == pytest.approx(0.5, abs=0.02)
    assert autocorrelation(x, lag=2) == pytest.approx(0.25, abs=0.02)


def test_alternating_is_anticorrelated():
    length = 1000
    x = np.where(np.arange(length) % 2 == 0, 1.0, -1.0)
    assert autocorrelation(x) == pytest.approx(-(length - 1) / length)
    assert autocorrelation(x, lag=2) == pytest.approx((length - 2) / length)


def test_matches_explicit_estimator():
    x = rng(3).standard_normal(57)
    centred = x - x.mean()
    for lag in (1, 5, 56):
        expected = np.sum(centred[:-lag] * centred[lag:]) / np.sum(centred**2)
        assert autocorrelation(x, lag=lag) == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("value", [0.0, 0.1, -3.7, 1e8])
def test_constant_series_is_perfectly_predictable(value):
    x = np.full(200, value, dtype=np.float32)  # 0.1 in float32: the mean is off by an ulp
    assert autocorrelation(x) == 1.0
    assert np.isnan(autocorrelation(x, constant_value=np.nan))


def test_nan_input_gives_nan():
    x = rng(4).standard_normal((2, 50))
    x[0, 7] = np.nan
    r = autocorrelation(x)
    assert np.isnan(r[0]) and np.isfinite(r[1])


@pytest.mark.parametrize("lag", [0, -1, 50, 51, 1.5, True, "1"])
def test_invalid_lag_names_the_value(lag):
    with pytest.raises(ValueError, match=f"got {lag!r}|got {lag}"):
        autocorrelation(np.arange(50.0), lag=lag)


# --- bubble entropy ----------------------------------------------------------------------


@pytest.mark.parametrize("m", [2, 3, 4])
def test_bubble_entropy_is_the_dimension_m_element(m):
    for seed in range(5):
        x = rng(seed).standard_normal(150)
        assert bubble_entropy(x, m=m) == pytest.approx(reference_bubble_entropy(x, m), abs=1e-12)


def test_noise_has_more_entropy_than_smooth_signals():
    noise = bubble_entropy(rng(5).standard_normal(20_000))
    # i.i.d.: H_2 = log 2, H_3 = log(36 / 10), so (H_3 - H_2) / log 3 = log 1.8 / log 3
    assert noise == pytest.approx(math.log(1.8) / math.log(3), abs=0.02)
    assert noise > bubble_entropy(slow_sine(2000)) + 0.4
    smooth = np.cumsum(random_walk(20_000))  # integrated random walk: locally monotone
    assert noise > bubble_entropy(smooth) + 0.4


def test_random_walk_entropy_exceeds_white_noise():
    """Bubble entropy is ordinal: a random walk's windows of 3 are up-up, down-down or one
    of each (1 or 2 swaps) with probability 1/4 each, so H_3 = log 4 and the entropy is
    log 2 / log 3 ≈ 0.631, above i.i.d. noise (≈ 0.535) although the walk is coherent."""
    walk = bubble_entropy(random_walk(20_000))
    assert walk == pytest.approx(math.log(2) / math.log(3), abs=0.02)
    assert walk > bubble_entropy(rng(5).standard_normal(20_000))


@pytest.mark.parametrize(
    "x",
    [np.arange(100.0), np.arange(100.0) ** 2, -np.arange(100.0), np.full(100, 0.1)],
    ids=["linear", "square", "decreasing", "constant"],
)
def test_monotone_and_constant_series_have_zero_entropy(x):
    assert bubble_entropy(x) == 0.0
    assert bubble_entropy(x, m=3) == 0.0


def test_bubble_entropy_nan_input_gives_nan():
    x = rng(6).standard_normal((2, 50))
    x[1, 3] = np.inf
    h = bubble_entropy(x)
    assert np.isfinite(h[0]) and np.isnan(h[1])


@pytest.mark.parametrize("m", [1, 0, -2, 2.5, True])
def test_invalid_m_names_the_value(m):
    with pytest.raises(ValueError, match=f"got {m!r}|got {m}"):
        bubble_entropy(np.arange(50.0), m=m)


@pytest.mark.parametrize(("length", "m"), [(10, 2), (12, 11)])
def test_too_short_for_bubble_entropy(length, m):
    with pytest.raises(ValueError, match=f"got {length}"):
        bubble_entropy(rng(7).standard_normal(length), m=m)


# --- vectorisation and series_statistic ---------------------------------------------------


@pytest.mark.parametrize(
    "stat",
    [
        autocorrelation,
        functools.partial(autocorrelation, lag=3),
        bubble_entropy,
        functools.partial(bubble_entropy, m=3),
    ],
    ids=["ac1", "ac3", "be2", "be3"],
)
def test_vectorised_equals_loop(stat):
    x = rng(8).standard_normal((3, 4, 60)).cumsum(axis=-1) * rng(9).random((3, 4, 1))
    x[1, 2] = 5.0  # a constant series among them
    result = stat(x)
    assert result.shape == (3, 4)
    loop = np.array([[stat(x[i, j]) for j in range(4)] for i in range(3)])
    np.testing.assert_allclose(result, loop, rtol=1e-12, atol=1e-15)


def test_series_statistic_layout():
    messages = rng(10).standard_normal((3, 40, 5, 2)).cumsum(axis=1)  # [E, S, A, D]
    values = series_statistic(messages, autocorrelation)
    assert values.shape == (3, 5)
    for e, a in itertools.product(range(3), range(5)):
        dims = [autocorrelation(messages[e, :, a, d]) for d in range(2)]
        assert values[e, a] == pytest.approx(np.mean(dims), rel=1e-12)


def test_series_statistic_skips_nan_dims():
    messages = rng(11).standard_normal((2, 40, 3, 2))
    messages[0, 5, 1, 0] = np.nan  # one dim of (episode 0, agent 1)
    values = series_statistic(messages, autocorrelation)
    assert values[0, 1] == pytest.approx(autocorrelation(messages[0, :, 1, 1]))
    assert np.isfinite(values).all()


def test_series_statistic_rejects_bad_input():
    with pytest.raises(ValueError, match=r"\(40, 3\)"):
        series_statistic(np.zeros((40, 3)), autocorrelation)
    with pytest.raises(ValueError, match="reduce the last"):
        series_statistic(np.zeros((2, 40, 3, 2)), lambda x: x)


# --- tables ------------------------------------------------------------------------------


def test_stat_cell_pools_agents_and_episodes():
    values = np.array([[1.0, 2.0, 100.0], [3.0, 4.0, -100.0]])
    mean, std = stat_cell(values, [0, 1])
    assert (mean, std) == pytest.approx((2.5, np.std([1, 2, 3, 4])))
    assert isinstance(mean, float) and isinstance(std, float)


def test_stat_cell_skips_nan_and_refuses_all_nan():
    values = np.array([[1.0, np.nan], [3.0, np.nan]])
    assert stat_cell(values, [0, 1]) == pytest.approx((2.0, 1.0))
    with pytest.raises(ValueError, match="no finite values"):
        stat_cell(values, [1])


@pytest.mark.parametrize(
    ("agents", "match"),
    [([], "empty"), ([0, 3], r"\[3\]"), ([-1], r"\[-1\]"), ([1, 1], "duplicates")],
)
def test_stat_cell_rejects_bad_agents(agents, match):
    with pytest.raises(ValueError, match=match):
        stat_cell(np.zeros((2, 3)), agents)


def planted_run(n_episodes=4, steps=120, n_agents=6, dims=3, seed=12) -> np.ndarray:
    """Agents 0-4 send slow sines with a little noise; agent 5 sends white noise."""
    generator = rng(seed)
    t = np.arange(steps)[None, :, None, None]
    phase = generator.uniform(0, 2 * np.pi, (n_episodes, 1, n_agents, dims))
    messages = np.sin(2 * np.pi * t / 80 + phase)
    messages = messages + 0.01 * generator.standard_normal(messages.shape)
    messages[:, :, 5] = generator.standard_normal((n_episodes, steps, dims))
    return messages


def test_statistics_table_shape_and_separation():
    messages = planted_run()
    table = statistics_table(
        [("Cooperative", messages, [0, 1, 2, 3, 4]), ("Faulty", messages, [5])]
    )
    assert isinstance(table, pd.DataFrame)
    assert list(table.columns) == list(STATISTICS_COLUMNS)
    assert table["row"].tolist() == ["Cooperative", "Faulty"]
    assert np.isfinite(table.drop(columns="row").to_numpy()).all()
    coop, faulty = table.set_index("row").loc["Cooperative"], table.set_index("row").loc["Faulty"]
    assert coop.autocorrelation_mean > 0.9 and abs(faulty.autocorrelation_mean) < 0.2
    assert coop.entropy_mean < 0.2 and faulty.entropy_mean > 0.45


def test_cooperative_row_ignores_the_planted_agent():
    messages = planted_run()
    quiet = messages.copy()
    quiet[:, :, 5] = planted_run(seed=99)[:, :, 0]  # swap the noisy agent for a smooth one
    coop = [0, 1, 2, 3, 4]
    noisy_row = statistics_table([("Cooperative", messages, coop)])
    quiet_row = statistics_table([("Cooperative", quiet, coop)])
    pd.testing.assert_frame_equal(noisy_row, quiet_row)
    everyone = statistics_table([("All", messages, [*coop, 5])])
    assert everyone.autocorrelation_mean[0] < noisy_row.autocorrelation_mean[0] - 0.05


def test_statistics_table_matches_stat_cells():
    messages = planted_run()
    table = statistics_table([("Coop", messages, [1, 3])], lag=2, m=3)
    ac = series_statistic(messages, functools.partial(autocorrelation, lag=2))
    en = series_statistic(messages, functools.partial(bubble_entropy, m=3))
    expected = [*stat_cell(ac, [1, 3]), *stat_cell(en, [1, 3])]
    np.testing.assert_allclose(table.drop(columns="row").to_numpy()[0], expected, rtol=1e-12)


def test_constant_agents_give_defined_cells():
    messages = planted_run()
    messages[:, :, 2] = 0.5  # agent 2 is silent (constant message)
    table = statistics_table([("Silent", messages, [2]), ("Mixed", messages, [1, 2])])
    assert not table.drop(columns="row").isna().any().any()
    silent = table.iloc[0]
    assert (silent.autocorrelation_mean, silent.autocorrelation_std) == (1.0, 0.0)
    assert (silent.entropy_mean, silent.entropy_std) == (0.0, 0.0)


def test_statistics_table_rejects_bad_rows():
    messages = planted_run()
    with pytest.raises(ValueError, match="empty"):
        statistics_table([])
    with pytest.raises(ValueError, match="duplicates"):
        statistics_table([("A", messages, [0]), ("A", messages, [1])])
    with pytest.raises(ValueError, match=r"'B'.*\(120, 6, 3\)"):
        statistics_table([("B", messages[0], [0])])
    with pytest.raises(ValueError, match=r"\[6\]"):
        statistics_table([("C", messages, [6])])
    with pytest.raises(ValueError, match="got 0"):
        statistics_table([("D", messages, [0])], lag=0)
    with pytest.raises(ValueError, match="got 1"):
        statistics_table([("E", messages, [0])], m=1)


def test_coherence_decay_of_ar1():
    phi = 0.8
    series = np.stack([ar1(phi, 4000, seed=s) for s in range(4)])  # [episodes, steps]
    messages = series[:, :, None, None]
    decay = coherence_decay(messages, [0], lags=range(1, 6))
    assert list(decay.columns) == list(DECAY_COLUMNS)
    assert decay["lag"].tolist() == [1, 2, 3, 4, 5]
    np.testing.assert_allclose(decay.autocorrelation_mean, phi ** np.arange(1, 6), atol=0.05)
    assert decay.autocorrelation_mean.is_monotonic_decreasing
    with pytest.raises(ValueError, match="got 4000"):
        coherence_decay(messages, [0], lags=[1, 4000])
