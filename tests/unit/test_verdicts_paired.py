"""Paired comparisons: the filter-on episodes replay the filter-off seeds, so H4-H6 test
the per-episode difference, bootstrapped over seeds then episodes, and count the
episodes one side wins. Checked against intervals worked out here by hand."""

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from advcomm.evaluation.tables import MULTI_RUN
from advcomm.report import verdicts
from advcomm.report.verdicts import INCONCLUSIVE, SUPPORTED, WITH, WITHOUT
from advcomm.validation import InputFileError

BOOT = verdicts.Bootstrap(resamples=500, seed=0)


def sides(on: dict, off: dict, seeds: np.ndarray, run: str = "faulty", k: int = 1):
    """A returns table of one run: columns -> per-episode values, with and without the
    filter, episodes numbered within each seed."""
    episode = pd.Series(seeds).groupby(seeds).cumcount().to_numpy()
    return pd.concat(
        [
            pd.DataFrame(
                {"run": run, "adversaries": k, "filtering": side, "seed": seeds, "episode": episode}
                | values
            )
            for side, values in ((WITH, on), (WITHOUT, off))
        ],
        ignore_index=True,
    )


def test_a_constant_paired_difference_is_its_own_interval():
    seeds = np.repeat([0, 1, 2], 5)
    rng = np.random.default_rng(0)
    team, adversary = (rng.integers(0, 50, size=15).astype(float) for _ in range(2))
    returns = sides(
        {"cooperative": team + 1.0, "adversarial": adversary - 2.0},
        {"cooperative": team, "adversarial": adversary},
        seeds,
    )
    lower, not_lower = verdicts.h4(returns, BOOT).comparisons
    assert (lower.estimate, lower.low, lower.high) == (-2.0, -2.0, -2.0)
    assert (not_lower.estimate, not_lower.low, not_lower.high) == (1.0, 1.0, 1.0)
    assert lower.outcome == not_lower.outcome == SUPPORTED and lower.n_seeds == 3


def test_the_paired_interval_is_the_bootstrap_of_the_per_episode_differences():
    on = np.array([3.0, 1.0, 4.0, 1.0, 5.0, 9.0])
    off = np.array([2.0, 7.0, 1.0, 8.0, 2.0, 8.0])
    pairs = verdicts.Pairs.of(
        pd.DataFrame({"seed": 0, "episode": np.arange(6), "r": on}),
        pd.DataFrame({"seed": 0, "episode": np.arange(6)[::-1], "r": off[::-1]}),  # reordered
        ("on", "off"),
    )
    found = verdicts.single("d", pairs.difference("r"), "<", 0.0, BOOT)
    # by hand, one seed: the generator first draws which seed fills the one seed slot
    # (always seed 0), then six episodes with replacement per resample
    rng = np.random.default_rng(BOOT.seed)
    rng.integers(0, 1, size=(BOOT.resamples, 1))
    picks = rng.integers(0, 6, size=(BOOT.resamples, 6))
    means = (on - off)[picks].mean(axis=1)
    assert found.estimate == pytest.approx((on - off).mean())
    assert (found.low, found.high) == pytest.approx(tuple(np.percentile(means, [2.5, 97.5])))


def test_pairing_narrows_the_interval_of_correlated_episodes():
    rng = np.random.default_rng(1)
    seeds = np.repeat([0, 1], 40)
    start = 20.0 * rng.standard_normal(80)  # what the episode's start is worth to both
    off = start + rng.standard_normal(80)
    on = start - 1.0 + rng.standard_normal(80)  # the filter costs the adversary 1
    returns = sides(
        {"cooperative": off, "adversarial": on}, {"cooperative": off, "adversarial": off}, seeds
    )
    paired = verdicts.h4(returns, BOOT).comparisons[0]
    unpaired = verdicts.compare(
        "d",
        {"a": verdicts.EpisodeMean(on, seeds), "b": verdicts.EpisodeMean(off, seeds)},
        verdicts.difference,
        "<",
        0.0,
        BOOT,
    )
    assert paired.high - paired.low < (unpaired.high - unpaired.low) / 5
    assert paired.outcome == SUPPORTED and unpaired.outcome == INCONCLUSIVE


def test_an_episode_without_its_partner_is_an_error_naming_it():
    seeds = np.repeat([0, 1], 4)
    values = {"cooperative": np.ones(8), "adversarial": np.ones(8)}
    returns = sides(values, values, seeds)
    lone = returns.drop(returns[(returns.filtering == WITH) & (returns.seed == 1)].index[3])
    with pytest.raises(
        InputFileError,
        match="seed 1, episode 3 is in Faulty without filtering but not in Faulty with filtering",
    ):
        verdicts.h4(lone, BOOT)
    twice = pd.concat([returns, returns.iloc[[0]]], ignore_index=True)
    with pytest.raises(InputFileError, match="seed 0, episode 0 appears twice"):
        verdicts.h4(twice, BOOT)


def test_the_paired_probability_of_improvement_counts_the_pairs():
    on = pd.DataFrame(
        {"seed": [0, 0, 0, 0, 1, 1], "episode": [0, 1, 2, 3, 0, 1], "r": [3, 2, 1, 5, 1, 1]}
    )
    off = on.assign(r=[1, 2, 3, 4, 0, 2])
    pairs = verdicts.Pairs.of(on, off, ("on", "off"))
    found = pairs.improvement("on > off", "r", BOOT)
    # seed 0 wins 1, ties 1 (a half), loses 1, wins 1: 0.625; seed 1 wins 1 of 2: 0.5.
    # (Every pair of seed 0's episodes, unpaired, would give 8.5 / 16.)
    assert found.estimate == pytest.approx((0.625 + 0.5) / 2)
    assert found.low <= found.estimate <= found.high
    assert found.label == "P(on > off)" and found.n_seeds == 2 and found.claim == ">"
    assert "(N = 2 seed(s))" in found.markdown()
    reverse = pairs.swapped().improvement("off > on", "r", BOOT)
    assert reverse.estimate == pytest.approx(1 - found.estimate)
    always = verdicts.Pairs.of(on.assign(r=10), off, ("on", "off")).improvement("x", "r", BOOT)
    assert (always.estimate, always.low, always.high, always.outcome) == (1, 1, 1, SUPPORTED)
    ties = verdicts.Pairs.of(off, off, ("a", "b")).improvement("x", "r", BOOT)
    assert (ties.low, ties.high, ties.outcome) == (0.5, 0.5, INCONCLUSIVE)


def test_the_paired_probability_of_improvement_of_a_unit_shift_is_phi_of_one_over_root_two():
    rng = np.random.default_rng(2)
    seeds = np.repeat([0, 1, 2], 300)
    episode = np.tile(np.arange(300), 3)
    first = pd.DataFrame({"seed": seeds, "episode": episode, "r": rng.normal(1.0, 1.0, 900)})
    second = first.assign(r=rng.normal(0.0, 1.0, 900))
    found = verdicts.Pairs.of(first, second, ("x", "y")).improvement("x > y", "r", BOOT)
    expected = stats.norm.cdf(1 / np.sqrt(2))  # P(X - Y > 0), X - Y ~ N(1, 2)
    assert found.low < expected < found.high
    assert found.estimate == pytest.approx(expected, abs=0.03)


def test_every_return_comparison_and_its_rule_says_it_is_paired():
    seeds = np.repeat([0, 1], 10)
    rng = np.random.default_rng(2)

    def values() -> dict:
        return {"cooperative": rng.normal(size=20), "adversarial": rng.normal(size=20)}

    detection = sides(values(), values(), seeds)
    multi = sides(values(), values(), seeds, run=MULTI_RUN, k=3)
    omniscient = sides(values(), values(), seeds, run="omniscient")
    malicious = sides(values(), values(), seeds, run="malicious")
    stats = pd.DataFrame(
        {
            "row": np.repeat(
                ["Cooperative messages", "Malicious messages", "Omniscient messages"], 20
            ),
            "seed": np.tile(seeds, 3),
            "episode": 0,
            "autocorrelation": rng.random(60),
            "entropy": rng.random(60),
        }
    )
    rates = pd.DataFrame(
        {"adversaries": [3], "seed": [0], "rule": ["mean_std"], "tpr": [0.5], "fpr": [0.1]}
    )
    found = [
        verdicts.h4(detection, BOOT),
        verdicts.h5(stats, pd.concat([omniscient, malicious]), "Cooperative messages", BOOT),
        verdicts.h6(multi, rates, n_cooperative=4, bootstrap=BOOT),
    ]
    for verdict in found:
        assert "paired" in verdict.rule
        returns = [c for c in (*verdict.comparisons, *verdict.aside) if "reward" in c.label]
        assert returns and all(", paired" in c.label for c in returns)
        assert "paired" in verdict.markdown()
