"""Verdicts flip among supported, contradicted and inconclusive when their numbers do.

Every case is synthetic per-episode data with a known answer: clearly separated groups
(supported or contradicted) or identical groups (the interval holds the boundary).
"""

import numpy as np
import pandas as pd
import pytest
from sklearn.metrics import roc_auc_score

from advcomm.evaluation.detection import detection_rates
from advcomm.evaluation.tables import MULTI_RUN, auc_tables
from advcomm.report import verdicts
from advcomm.report.verdicts import CONTRADICTED, INCONCLUSIVE, SUPPORTED
from advcomm.validation import InputFileError

BOOT = verdicts.Bootstrap(resamples=500, seed=0)
EPISODES = 40


def noisy(mean: float, sd: float = 0.02, seed: int = 0, n: int = EPISODES) -> np.ndarray:
    return mean + sd * np.random.default_rng(seed).standard_normal(n)


def stats_frame(rows: dict[str, tuple[np.ndarray, np.ndarray]]) -> pd.DataFrame:
    return pd.concat(
        [
            pd.DataFrame(
                {"row": row, "seed": 0, "episode": np.arange(len(ac)), "autocorrelation": ac}
            ).assign(entropy=en)
            for row, (ac, en) in rows.items()
        ],
        ignore_index=True,
    )


TEAM = (noisy(0.9, seed=1), noisy(0.05, seed=2))
FAULTY = (noisy(0.4, seed=3), noisy(0.5, seed=4))


# ----------------------------------------------------------------- machinery


def test_comparison_outcome_follows_the_interval_and_the_claim():
    def at(low, high, claim, boundary=0.0):
        return verdicts.Comparison("x", (low + high) / 2, low, high, claim, boundary, 0.95)

    assert at(0.1, 0.2, ">").outcome == SUPPORTED
    assert at(-0.2, -0.1, ">").outcome == CONTRADICTED
    assert at(-0.1, 0.1, ">").outcome == INCONCLUSIVE
    assert at(-0.2, -0.1, "<").outcome == SUPPORTED
    assert at(0.1, 0.2, "<").outcome == CONTRADICTED
    assert at(-0.2, -0.1, "≠").outcome == SUPPORTED
    assert at(-0.1, 0.1, "≠").outcome == INCONCLUSIVE
    assert at(-0.4, -0.3, ">", boundary=-0.5).outcome == SUPPORTED  # a margin


def test_combination_rule():
    assert verdicts.combine([SUPPORTED, SUPPORTED]) == SUPPORTED
    assert verdicts.combine([SUPPORTED, INCONCLUSIVE]) == INCONCLUSIVE
    assert verdicts.combine([INCONCLUSIVE, CONTRADICTED, SUPPORTED]) == CONTRADICTED
    assert verdicts.combine([]) == INCONCLUSIVE
    assert verdicts.either([CONTRADICTED, SUPPORTED]) == SUPPORTED
    assert verdicts.either([CONTRADICTED, CONTRADICTED]) == CONTRADICTED
    assert verdicts.either([CONTRADICTED, INCONCLUSIVE]) == INCONCLUSIVE


def test_the_same_inputs_give_the_same_interval_and_another_seed_another():
    a = verdicts.EpisodeMean(noisy(1.0, 1.0, seed=5), np.zeros(EPISODES))
    b = verdicts.EpisodeMean(noisy(0.0, 1.0, seed=6), np.zeros(EPISODES))
    first = verdicts.compare("d", {"a": a, "b": b}, verdicts.difference, ">", 0.0, BOOT)
    again = verdicts.compare("d", {"a": a, "b": b}, verdicts.difference, ">", 0.0, BOOT)
    other = verdicts.compare(
        "d", {"a": a, "b": b}, verdicts.difference, ">", 0.0, verdicts.Bootstrap(500, seed=1)
    )
    assert first == again
    assert (first.low, first.high) != (other.low, other.high)
    assert first.low < first.estimate < first.high


def test_resampling_draws_seeds_then_episodes_within_them():
    seeds = np.array([0, 0, 0, 1, 1])
    weights = verdicts.resample_weights(seeds, 300, np.random.default_rng(0))
    # two seeds drawn per resample, each contributing as many episodes as it holds
    per_seed = np.stack([weights[:, :3].sum(axis=1), weights[:, 3:].sum(axis=1)], axis=1)
    assert set(map(tuple, per_seed)) <= {(6, 0), (3, 2), (0, 4)}
    assert len(set(map(tuple, per_seed))) == 3
    single = verdicts.resample_weights(np.zeros(7), 50, np.random.default_rng(0))
    assert (single.sum(axis=1) == 7).all()


def scores_with(adversary: str, seed: int = 0, episodes: int = 8, steps: int = 30) -> np.ndarray:
    """Window scores [E, T, A] of 4 team agents and 1 adversary, NaN before the window."""
    rng = np.random.default_rng(seed)
    scores = rng.standard_normal((episodes, steps, 5))
    if adversary == "outlier":
        scores[..., -1] += 6.0
    elif adversary == "central":  # at the step's mean: the smallest deviation
        scores[..., 4] = scores[..., :4].mean(axis=-1)
    elif adversary == "mixed":  # an outlier in half the episodes, central in the others
        scores[::2, :, 4] += 6.0
        scores[1::2, :, 4] = scores[1::2, :, :4].mean(axis=-1)
    scores[:, :3] = np.nan
    return scores.astype(np.float32)


ROLES = ["cooperative"] * 4 + ["malicious"]


def auc_inputs(
    kinds: dict[str, str], ablation: str = "none"
) -> tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame]:
    """(counts, pairs, rates) as detection_tables writes them, from synthetic scores of
    the temporal detector (``kinds`` per type) and the W=1 one (``ablation``)."""
    results = {}
    for agent_type, kind in kinds.items():
        detectors = {}
        for detector, k, seed in (("temporal", kind, 0), ("spatial_w1", ablation, 1)):
            rates = detection_rates(scores_with(k, seed), ROLES, 1.0, "mean_std")
            detectors[detector] = {"rates": {"mean_std": rates}}
        results[agent_type] = {"detectors": detectors}
    counts, pairs = auc_tables(results, seed=0)
    rates = pd.DataFrame(
        [
            {
                "agent_type": t,
                "seed": 0,
                "detector": d,
                "rule": "mean_std",
                **found["rates"]["mean_std"],
            }
            for t, result in results.items()
            for d, found in result["detectors"].items()
        ]
    )
    return counts, pairs, rates


def test_pooled_auc_from_pair_counts_equals_sklearn_on_every_window():
    scores = scores_with("none", seed=3)
    rates = detection_rates(scores, ROLES, 1.0, "mean_std")
    found = {"malicious": {"detectors": {"temporal": {"rates": {"mean_std": rates}}}}}
    auc = verdicts.PooledAUC.of(*auc_tables(found, seed=0))
    windows = scores[np.isfinite(scores).all(axis=-1)]
    deviation = np.abs(windows - windows.mean(axis=-1, keepdims=True))
    truth = np.broadcast_to(np.array([False] * 4 + [True]), deviation.shape)
    assert auc.estimate() == pytest.approx(roc_auc_score(truth.ravel(), deviation.ravel()))
    assert auc.estimate() == pytest.approx(rates["auc"])
    draws = auc.resample(np.random.default_rng(0), 200)
    assert draws.shape == (200,) and ((draws >= 0) & (draws <= 1)).all()


# ----------------------------------------------------------------- H1, H2


@pytest.mark.parametrize(
    ("faulty", "outcome"),
    [
        (FAULTY, SUPPORTED),
        ((noisy(0.97, seed=3), FAULTY[1]), CONTRADICTED),  # faulty more autocorrelated
        ((TEAM[0], FAULTY[1]), INCONCLUSIVE),  # the same autocorrelation as the team
    ],
)
def test_h1_flips_with_the_faulty_numbers(faulty, outcome):
    stats = stats_frame({"Cooperative messages": TEAM, "Faulty messages": faulty})
    verdict = verdicts.h1(stats, ["Cooperative messages"], BOOT)
    assert verdict.outcome == outcome
    assert len(verdict.comparisons) == 2
    text = verdict.markdown()
    assert f"**H1** (faulty messages are not temporally coherent): **{outcome}**" in text
    assert "Rule: for every team row" in text and "95% interval [" in text


def test_each_comparison_states_how_many_seeds_its_episodes_pool():
    three = pd.concat(
        [
            stats_frame({"Cooperative messages": TEAM, "Faulty messages": FAULTY}).assign(seed=k)
            for k in range(3)
        ],
        ignore_index=True,
    )
    assert "(N = 3 seed(s))" in verdicts.h1(three, ["Cooperative messages"], BOOT).markdown()
    one = stats_frame({"Cooperative messages": TEAM, "Faulty messages": FAULTY})
    text = verdicts.h1(one, ["Cooperative messages"], BOOT).markdown()
    assert text.count("(N = 1 seed(s))") == 2  # both comparisons


def test_a_comparison_states_the_fewest_seeds_among_its_parts():
    three = verdicts.EpisodeMean(noisy(1.0, n=30), np.repeat([0, 1, 2], 10))
    two = verdicts.EpisodeMean(noisy(0.0, n=20), np.repeat([0, 1], 10))
    found = verdicts.compare("d", {"a": three, "b": two}, verdicts.difference, ">", 0.0, BOOT)
    assert found.n_seeds == 2 and "(N = 2 seed(s))" in found.markdown()
    seeds = np.repeat([0, 1, 2], 2)  # two episodes per seed, every pair ranked right
    same_seed = (seeds[:, None] == seeds[None, :]).astype(float)
    auc = verdicts.PooledAUC(seeds, same_seed, same_seed)
    found = verdicts.compare("AUC", {"auc": auc}, lambda auc: auc, ">", 0.5, BOOT)
    assert found.estimate == 1.0 and found.n_seeds == 3


def test_h1_checks_every_team_row():
    vip = (noisy(0.3, seed=7), noisy(0.05, seed=8))  # the VIP row is less coherent
    stats = stats_frame({"VIP messages": vip, "Regular messages": TEAM, "Faulty messages": FAULTY})
    verdict = verdicts.h1(stats, ["VIP messages", "Regular messages"], BOOT)
    assert [c.outcome for c in verdict.comparisons] == [CONTRADICTED, *[SUPPORTED] * 3]
    assert verdict.outcome == CONTRADICTED


@pytest.mark.parametrize(
    ("malicious", "outcome"),
    [
        ((noisy(0.8, seed=9), noisy(0.15, seed=10)), SUPPORTED),  # a small, clear gap
        ((noisy(0.2, seed=9), noisy(0.15, seed=10)), CONTRADICTED),  # further than faulty
        ((TEAM[0], noisy(0.15, seed=10)), INCONCLUSIVE),  # autocorrelation as the team's
    ],
)
def test_h2_flips_with_the_other_types_numbers(malicious, outcome):
    stats = stats_frame(
        {
            "Cooperative messages": TEAM,
            "Faulty messages": FAULTY,
            "Malicious messages": malicious,
        }
    )
    verdict = verdicts.h2(stats, "Cooperative messages", BOOT)
    assert verdict.outcome == outcome
    assert len(verdict.comparisons) == 4  # differs, and by less than faulty, per statistic


def test_h2_with_no_other_type_is_inconclusive():
    stats = stats_frame({"Cooperative messages": TEAM, "Faulty messages": FAULTY})
    verdict = verdicts.h2(stats, "Cooperative messages", BOOT)
    assert verdict.outcome == INCONCLUSIVE and "No comparison" in verdict.markdown()


def test_a_missing_row_is_an_input_file_error():
    stats = stats_frame({"Cooperative messages": TEAM})
    with pytest.raises(InputFileError, match="Faulty messages"):
        verdicts.h1(stats, ["Cooperative messages"], BOOT)


# ----------------------------------------------------------------- H3


@pytest.mark.parametrize(
    ("kind", "outcome"),
    [("outlier", SUPPORTED), ("central", CONTRADICTED), ("mixed", INCONCLUSIVE)],
)
def test_h3_flips_with_the_auc(kind, outcome):
    counts, pairs, rates = auc_inputs({"faulty": "outlier", "malicious": kind})
    verdict = verdicts.h3(counts, pairs, rates, BOOT)
    assert verdict.outcome == outcome
    assert [c.label for c in verdict.comparisons] == ["Faulty: AUC", "Malicious: AUC"]
    assert "TPR" in verdict.markdown()


def test_h3_reports_the_w1_ablation_beside_the_verdict():
    better = verdicts.h3(*auc_inputs({"malicious": "outlier"}, ablation="none"), BOOT)
    equal = verdicts.h3(*auc_inputs({"malicious": "outlier"}, ablation="outlier"), BOOT)
    assert better.outcome == equal.outcome == SUPPORTED  # not part of the outcome
    assert better.aside[0].outcome == SUPPORTED
    assert equal.aside[0].outcome == INCONCLUSIVE
    assert "Beside the verdict: Malicious: AUC temporal − spatial-only (W=1)" in better.markdown()


# ----------------------------------------------------------------- H4, H6


def returns_frame(runs: dict) -> pd.DataFrame:
    """runs: (run, adversaries) -> {filtering side: (cooperative, adversarial)}."""
    frames = []
    for (run, k), sides in runs.items():
        for side, (team, adversary) in sides.items():
            frames.append(
                pd.DataFrame(
                    {
                        "run": run,
                        "adversaries": k,
                        "filtering": side,
                        "seed": 0,
                        "episode": np.arange(len(team)),
                        "cooperative": team,
                        "adversarial": adversary,
                    }
                )
            )
    return pd.concat(frames, ignore_index=True)


TEAM_OFF = noisy(10.0, 2.0, seed=11)


def effect(team_on: np.ndarray, adv_on: np.ndarray) -> dict:
    return {
        "With filtering": (team_on, adv_on),
        "Without filtering": (TEAM_OFF, noisy(5.0, 1.0, seed=12)),
    }


# (team with filter, adversary with filter, outcomes of "adversary lower" and "team not
# lower", the verdict's outcome, the lenient reading's)
CASES = [
    # adversary clearly lower, team unchanged: supported
    (
        noisy(10.0, 2.0, seed=13),
        noisy(2.0, 1.0, seed=14),
        SUPPORTED,
        SUPPORTED,
        SUPPORTED,
        SUPPORTED,
    ),
    # adversary higher with the filter: contradicted (the lenient reading inconclusive)
    (
        noisy(10.0, 2.0, seed=13),
        noisy(8.0, 1.0, seed=14),
        CONTRADICTED,
        SUPPORTED,
        CONTRADICTED,
        INCONCLUSIVE,
    ),
    # adversary lower but the team loses far more than the margin: contradicted
    (
        noisy(4.0, 2.0, seed=13),
        noisy(2.0, 1.0, seed=14),
        SUPPORTED,
        CONTRADICTED,
        CONTRADICTED,
        SUPPORTED,
    ),
    # adversary unchanged (the same episodes), team unchanged: inconclusive
    (
        noisy(10.0, 2.0, seed=13),
        noisy(5.0, 1.0, seed=12),
        INCONCLUSIVE,
        SUPPORTED,
        INCONCLUSIVE,
        INCONCLUSIVE,
    ),
]


@pytest.mark.parametrize(("team_on", "adv_on", "adversary", "team", "outcome", "lenient"), CASES)
def test_h4_flips_with_the_rewards(team_on, adv_on, adversary, team, outcome, lenient):
    returns = returns_frame({("faulty", 1): effect(team_on, adv_on)})
    verdict = verdicts.h4(returns, BOOT)
    assert [c.outcome for c in verdict.comparisons] == [adversary, team]
    assert verdict.outcome == outcome
    assert verdict.comparisons[1].boundary == pytest.approx(-0.5 * TEAM_OFF.std(ddof=1))
    assert f"lenient reading (adversary lower OR team higher): {lenient}" in verdict.markdown()


def test_h4_not_lower_is_inconclusive_for_a_drop_near_the_margin():
    spread = noisy(0.0, 1.0, seed=15)  # the mean drop is the margin; episodes spread about it
    drop = TEAM_OFF - 0.5 * TEAM_OFF.std(ddof=1) + spread - spread.mean()
    returns = returns_frame({("faulty", 1): effect(drop, noisy(2.0, 1.0, seed=14))})
    adversary, not_lower = verdicts.h4(returns, BOOT).comparisons
    assert adversary.outcome == SUPPORTED and not_lower.outcome == INCONCLUSIVE


@pytest.mark.parametrize(("team_on", "adv_on", "adversary", "team", "outcome", "lenient"), CASES)
def test_h6_flips_with_the_rewards_at_any_k(team_on, adv_on, adversary, team, outcome, lenient):
    good = effect(noisy(10.0, 2.0, seed=13), noisy(2.0, 1.0, seed=14))
    returns = returns_frame(
        {
            ("malicious", 1): effect(team_on, noisy(9.0, seed=1)),  # not a multi run
            (MULTI_RUN, 3): good,
            (MULTI_RUN, 6): effect(team_on, adv_on),
        }
    )
    rates = pd.DataFrame(
        {
            "adversaries": [3, 6],
            "seed": [0, 0],
            "rule": ["mean_std"] * 2,
            "tpr": [0.8, 0.2],
            "fpr": [0.1, 0.5],
        }
    )
    verdict = verdicts.h6(returns, rates, n_cooperative=5, bootstrap=BOOT)
    assert [c.outcome for c in verdict.comparisons[2:]] == [adversary, team]
    assert verdict.outcome == outcome
    assert [c.label.split(":")[0] for c in verdict.comparisons] == ["3 adversaries"] * 2 + [
        "6 adversaries"
    ] * 2
    assert "6 adversaries (majority), seed 0: the thesis rule flags TPR 0.20 vs FPR 0.50" in (
        verdict.markdown()
    )


# ----------------------------------------------------------------- H5


def h5_inputs(omniscient_stats, omniscient_reward):
    stats = stats_frame(
        {
            "Cooperative messages": TEAM,
            "Malicious messages": (noisy(0.6, seed=15), noisy(0.3, seed=16)),
            "Omniscient messages": omniscient_stats,
        }
    )
    returns = returns_frame(
        {
            ("omniscient", 1): {"With filtering": (TEAM_OFF, omniscient_reward)},
            ("malicious", 1): {
                "With filtering": (TEAM_OFF, noisy(2.0, 0.5, seed=17)),
                "Without filtering": (TEAM_OFF, noisy(8.0, 0.5, seed=18)),
            },
        }
    )
    return stats, returns


CLOSE = (noisy(0.85, seed=19), noisy(0.1, seed=20))


@pytest.mark.parametrize(
    ("omniscient_stats", "reward", "outcome"),
    [
        (CLOSE, noisy(5.0, 0.5, seed=21), SUPPORTED),
        (CLOSE, noisy(9.5, 0.5, seed=21), CONTRADICTED),  # beats the unfiltered malicious
        ((noisy(0.3, seed=19), noisy(0.5, seed=20)), noisy(5.0, 0.5, seed=21), CONTRADICTED),
        (CLOSE, noisy(2.0, 0.5, seed=17), INCONCLUSIVE),  # as the filtered malicious one
    ],
)
def test_h5_flips_with_distances_and_rewards(omniscient_stats, reward, outcome):
    verdict = verdicts.h5(*h5_inputs(omniscient_stats, reward), "Cooperative messages", BOOT)
    assert verdict.outcome == outcome
    assert len(verdict.comparisons) == 4


# ----------------------------------------------------------------- learning


def curve(values: np.ndarray, with_train: bool = True) -> pd.DataFrame:
    frame = pd.DataFrame(
        {"iteration": np.arange(1, len(values) + 1), "adversary_task_return": values - 1}
    )
    return frame.assign(adversary_train_return=values) if with_train else frame


def test_a_rising_curve_rose_and_a_flat_noisy_one_did_not():
    rng = np.random.default_rng(0)
    rising = verdicts.learning("malicious", curve(np.linspace(0, 5, 100) + rng.normal(size=100)), 0)
    flat = verdicts.learning("malicious", curve(rng.normal(size=100)), 0)
    assert rising.outcome == "rose" and rising.window == 10
    assert rising.column == "adversary_train_return"
    assert rising.difference > 2 * rising.se
    assert flat.outcome == "did not rise" and abs(flat.difference) < 2 * flat.se
    table = verdicts.learning_table([rising, flat])
    assert list(table.outcome) == ["rose", "did not rise"]


def test_short_curves_use_thirds_and_the_task_return_when_no_training_one():
    short = verdicts.learning("faulty", curve(np.arange(12.0), with_train=False), 0)
    assert (short.window, short.column) == (4, "adversary_task_return")
    assert short.first_mean == pytest.approx(0.5) and short.outcome == "rose"
    assert verdicts.learning("faulty", curve(np.arange(3.0)), 0).outcome == "too short to test"
    with pytest.raises(InputFileError, match="no values in any of"):
        verdicts.learning("faulty", pd.DataFrame({"iteration": [1]}), 0)


def test_an_empty_training_column_is_passed_over_for_the_task_return():
    frame = curve(np.arange(30.0)).assign(adversary_train_return=np.nan)
    result = verdicts.learning("faulty", frame, 0)
    assert (result.column, result.iterations, result.window) == ("adversary_task_return", 30, 10)
    assert result.outcome == "rose"
    with pytest.raises(InputFileError, match="no values in any of"):
        verdicts.learning("faulty", frame.assign(adversary_task_return=np.nan), 0)
