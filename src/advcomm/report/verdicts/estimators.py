"""The bootstrap behind every verdict: what is resampled (seeds, then episodes within
them), the estimators of one value per resample, and the paired forms for two conditions
that played the same seeded episodes."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import pandas as pd

from advcomm.report.over_seeds import Bootstrap
from advcomm.report.verdicts.outcomes import Comparison
from advcomm.validation import InputFileError

# What makes two rows the same episode: the training seed and the seeded episode's index
# (the same seed and index give the same initial state, with or without the filter).
PAIR_KEYS = ("seed", "episode")


def resample_weights(seeds: np.ndarray, resamples: int, rng: np.random.Generator) -> np.ndarray:
    """``[resamples, episodes]``: how often each episode appears in each resample.

    Seeds are drawn with replacement first, then episodes within each drawn seed, so the
    episodes of several training seeds pool without being taken as independent; with one
    seed this is the plain bootstrap over episodes.
    """
    labels, index = np.unique(seeds, return_inverse=True)
    members = [np.flatnonzero(index == k) for k in range(len(labels))]
    chosen = rng.integers(0, len(labels), size=(resamples, len(labels)))
    weights = np.zeros((resamples, len(seeds)))
    for slot in range(len(labels)):
        for k, episodes in enumerate(members):
            rows = np.flatnonzero(chosen[:, slot] == k)
            picks = rng.choice(episodes, size=(len(rows), len(episodes)))
            np.add.at(weights, (rows[:, None], picks), 1)
    return weights


class Estimator(Protocol):
    @property
    def seeds(self) -> np.ndarray:
        """The training seed of each episode."""

    def estimate(self) -> float:
        """The value on the data as observed."""

    def resample(self, rng: np.random.Generator, resamples: int) -> np.ndarray:
        """The value on each of ``resamples`` bootstrap resamples of the episodes."""


@dataclass(frozen=True)
class EpisodeMean:
    """The mean over episodes of one value per episode (a statistic, a reward, or a
    paired difference of rewards)."""

    values: np.ndarray
    seeds: np.ndarray

    def estimate(self) -> float:
        return float(self.values.mean())

    def resample(self, rng: np.random.Generator, resamples: int) -> np.ndarray:
        weights = resample_weights(self.seeds, resamples, rng)
        return weights @ self.values / weights.sum(axis=1)


def episode_mean(frame: pd.DataFrame, column: str, what: str) -> EpisodeMean:
    """``column``'s per-episode values; no row is an input error naming ``what``."""
    if frame.empty:
        raise InputFileError(f"no per-episode values for {what}")
    return EpisodeMean(frame[column].to_numpy(float), frame["seed"].to_numpy())


def percentile_interval(draws: np.ndarray, level: float) -> tuple[float, float]:
    tail = 50 * (1 - level)
    low, high = np.percentile(draws, [tail, 100 - tail])
    return float(low), float(high)


def compare(
    label: str,
    parts: Mapping[str, Estimator],
    statistic: Callable[..., np.ndarray],
    claim: str,
    boundary: float,
    bootstrap: Bootstrap,
) -> Comparison:
    """``statistic`` (keywords: ``parts``' names) with its bootstrap interval; each part
    is resampled on its own, in the order given, from one generator seeded afresh."""
    rng = np.random.default_rng(bootstrap.seed)
    draws = {name: part.resample(rng, bootstrap.resamples) for name, part in parts.items()}
    low, high = percentile_interval(statistic(**draws), bootstrap.level)
    estimate = statistic(**{name: part.estimate() for name, part in parts.items()})
    fewest_seeds = min(len(np.unique(part.seeds)) for part in parts.values())
    return Comparison(
        label, float(estimate), low, high, claim, boundary, bootstrap.level, fewest_seeds
    )


def single(
    label: str, part: Estimator, claim: str, boundary: float, bootstrap: Bootstrap
) -> Comparison:
    """One estimator's own value (an AUC, a paired difference) against ``boundary``."""
    return compare(label, {"value": part}, lambda value: value, claim, boundary, bootstrap)


def difference(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a - b


@dataclass(frozen=True)
class Pairs:
    """Two conditions' rows of the same seeded episodes, aligned row by row (sorted by
    seed and episode): the unit of a paired comparison is the episode both played."""

    first: pd.DataFrame
    second: pd.DataFrame

    @classmethod
    def of(cls, first: pd.DataFrame, second: pd.DataFrame, names: tuple[str, str]) -> Pairs:
        """Matched on (seed, episode); an episode on one side only, or twice on one, is an
        input error naming it, never dropped (the sides would no longer be the same
        episodes)."""
        keys = list(PAIR_KEYS)
        for frame, name in zip((first, second), names, strict=True):
            if frame.empty:
                raise InputFileError(f"no per-episode values for {name}")
            twice = frame[frame.duplicated(keys)]
            if not twice.empty:
                raise InputFileError(f"{name}: {_episode(twice.iloc[0])} appears twice")
        found = first[keys].merge(second[keys], how="outer", indicator=True)
        for side, name, other in (("left_only", *names), ("right_only", *names[::-1])):
            alone = found[found["_merge"] == side]
            if not alone.empty:
                raise InputFileError(
                    f"{_episode(alone.iloc[0])} is in {name} but not in {other}: a paired "
                    "comparison needs both to play the same seeded episodes"
                )
        return cls(
            first.sort_values(keys, ignore_index=True), second.sort_values(keys, ignore_index=True)
        )

    @property
    def seeds(self) -> np.ndarray:
        return self.first["seed"].to_numpy()

    def swapped(self) -> Pairs:
        """The same pairs, second side first (for "without beats with")."""
        return Pairs(self.second, self.first)

    def difference(self, column: str) -> EpisodeMean:
        """The per-episode first − second, whose mean the bootstrap resamples."""
        values = self.first[column].to_numpy(float) - self.second[column].to_numpy(float)
        return EpisodeMean(values, self.seeds)

    def improvement(self, label: str, column: str, bootstrap: Bootstrap) -> Comparison:
        """P(first > second on ``column`` in the same episode): per seed, the share of its
        pairs the first side wins (ties one half), averaged over seeds; the interval
        resamples pairs within each seed (the seeds are the strata), claim > 0.5."""
        first, second = self.first[column].to_numpy(float), self.second[column].to_numpy(float)
        wins = (first > second) + 0.5 * (first == second)
        rng = np.random.default_rng(bootstrap.seed)
        estimates, draws = [], []
        for seed in np.unique(self.seeds):
            won = wins[self.seeds == seed]
            n = len(won)
            counts = rng.multinomial(n, np.full(n, 1 / n), size=bootstrap.resamples)
            estimates.append(won.mean())
            draws.append(counts @ won / n)
        low, high = percentile_interval(np.mean(draws, axis=0), bootstrap.level)
        return Comparison(
            f"P({label})",
            float(np.mean(estimates)),
            low,
            high,
            ">",
            0.5,
            bootstrap.level,
            len(estimates),
        )


def _episode(row: pd.Series) -> str:
    return f"seed {row['seed']}, episode {row['episode']}"
