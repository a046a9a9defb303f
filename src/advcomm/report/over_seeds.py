"""Aggregates over training seeds, after Agarwal et al. (2021): the mean and the
interquartile mean of the per-seed values, a 95% bootstrap interval over seeds, N, and a
pointwise band over seeds for curves. (The paired probability of improvement lives with
the verdicts: :meth:`advcomm.report.verdicts.estimators.Pairs.improvement`.)

``scipy.stats.bootstrap`` draws the intervals: rliable, which the protocol comes from,
installs beside our pinned stack but does not import (docs/decisions.md, "Seeds").
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats

IQM_TRIM = 0.25  # the interquartile mean drops the lowest and highest quarter


@dataclass(frozen=True)
class Bootstrap:
    """How every interval is drawn; the seed makes the same inputs give the same interval
    (and the same verdict)."""

    resamples: int = 2000
    seed: int = 0
    level: float = 0.95


@dataclass(frozen=True)
class SeedSummary:
    mean: float
    iqm: float
    low: float
    high: float
    n: int


def over_seeds(values: Sequence[float], bootstrap: Bootstrap) -> SeedSummary:
    """The mean of one value per seed, its IQM and its percentile bootstrap interval over
    seeds (a stratified bootstrap with one stratum: the seeds are the runs). One seed
    gives the value as its own interval: N says how little that is."""
    v = np.asarray(values, dtype=float)
    if len(v) == 0:
        raise ValueError("no per-seed values to aggregate")
    mean, iqm = float(v.mean()), float(stats.trim_mean(v, IQM_TRIM))
    if len(v) == 1 or np.all(v == v[0]):
        return SeedSummary(mean, iqm, mean, mean, len(v))
    interval = stats.bootstrap(
        (v,),
        np.mean,
        n_resamples=bootstrap.resamples,
        confidence_level=bootstrap.level,
        method="percentile",
        rng=np.random.default_rng(bootstrap.seed),
    ).confidence_interval
    return SeedSummary(mean, iqm, float(interval.low), float(interval.high), len(v))


def band_over_seeds(curves: np.ndarray, bootstrap: Bootstrap) -> tuple[np.ndarray, ...]:
    """``[seeds, points]`` -> the mean curve and the low and high edges of its pointwise
    percentile bootstrap interval over seeds (the mean itself under one seed)."""
    curves = np.asarray(curves, dtype=float)
    mean = curves.mean(axis=0)
    if len(curves) == 1:
        return mean, mean, mean
    rng = np.random.default_rng(bootstrap.seed)
    picks = rng.integers(0, len(curves), size=(bootstrap.resamples, len(curves)))
    means = curves[picks].mean(axis=1)
    tail = 50 * (1 - bootstrap.level)
    low, high = np.percentile(means, [tail, 100 - tail], axis=0)
    return mean, low, high
