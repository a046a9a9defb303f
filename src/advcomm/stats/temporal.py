"""Temporal coherence of message series: lag-k autocorrelation and Bubble entropy.

Both statistics reduce the **last** axis (time) and are vectorised over every other axis,
so ``[..., T]`` in gives ``[...]`` out. :func:`series_statistic` turns a message log
``[episodes, steps, agents, dims]`` into one value per (episode, agent), averaged over the
message dimensions (docs/architecture.md, "Statistics").

Defined values (no NaN from well-formed input):

- a constant series has autocorrelation ``constant_value`` (default 1.0, "perfectly
  predictable") and Bubble entropy 0.0;
- a series containing NaN or inf gives NaN for both statistics; the aggregations
  (:func:`series_statistic`, :func:`advcomm.stats.tables.stat_cell`) skip NaN.
"""

from __future__ import annotations

import operator
import warnings
from collections.abc import Callable

import numpy as np
from EntropyHub import BubbEn

# EntropyHub's BubbEn asserts N > 10.
MIN_BUBBLE_LENGTH = 11


def _as_int(value: object, name: str) -> int:
    """``value`` as an int (bools and floats are rejected), else ValueError naming it."""
    if isinstance(value, bool):
        raise ValueError(f"{name} must be an integer, got {value!r}")
    try:
        return operator.index(value)
    except TypeError:
        raise ValueError(f"{name} must be an integer, got {value!r}") from None


def _as_series(series: np.ndarray) -> np.ndarray:
    array = np.asarray(series)
    if array.ndim < 1:
        raise ValueError(f"series must have at least one axis (time last), got shape {array.shape}")
    if not (np.issubdtype(array.dtype, np.number) or array.dtype == np.bool_):
        raise ValueError(f"series must be numeric, got dtype {array.dtype}")
    return array.astype(np.float64, copy=False)


def autocorrelation(series: np.ndarray, lag: int = 1, constant_value: float = 1.0) -> np.ndarray:
    """Lag-``k`` autocorrelation of each series along the last axis (numpy only).

    The standard sample ACF estimator (as in ``statsmodels.tsa.stattools.acf``): with
    ``x̄`` the mean of the whole series of length ``T``,

    ``r_k = Σ_{t=0}^{T-k-1} (x_t - x̄)(x_{t+k} - x̄) / Σ_{t=0}^{T-1} (x_t - x̄)²``.

    One mean and one variance for the whole series, so ``|r_k| <= 1`` always; this differs
    slightly (O(k/T)) from ``np.corrcoef(x[:-k], x[k:])``, which re-centres and re-scales each
    of the two overlapping segments. White noise gives ``r_k ≈ 0``, a slow signal ``≈ 1``,
    an AR(1) process with coefficient ``φ`` gives ``≈ φ^k``, and ``+1, -1, +1, ...`` gives
    ``-(T-1)/T``.

    Args:
        series: ``[..., T]``, any numeric dtype (computed in float64).
        lag: ``k``, an integer with ``1 <= k < T``.
        constant_value: the value for a constant series (``max == min``, or a variance that
            underflows to 0), where the estimator is 0/0. The default 1.0 reads a constant
            message as perfectly predictable; pass ``np.nan`` to have the aggregations
            exclude such series instead.

    Returns:
        float64 ``[...]``. NaN only where the series holds NaN/inf, or is constant and
        ``constant_value`` is NaN.
    """
    x = _as_series(series)
    length = x.shape[-1]
    lag = _as_int(lag, "lag")
    if not 1 <= lag < length:
        raise ValueError(f"lag must satisfy 1 <= lag < series length ({length}), got {lag}")
    centred = x - x.mean(axis=-1, keepdims=True)
    numerator = np.sum(centred[..., :-lag] * centred[..., lag:], axis=-1)
    denominator = np.sum(centred * centred, axis=-1)
    # ptp, not the variance: the mean of a constant float series can be off by an ulp.
    constant = (np.ptp(x, axis=-1) == 0) | (denominator == 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = numerator / denominator
    return np.where(constant, constant_value, r)


def _bubble_entropy_1d(x: np.ndarray, m: int) -> float:
    if not np.all(np.isfinite(x)):
        return np.nan
    bubb, _renyi = BubbEn(x, m=m)
    # bubb[j] is the entropy for embedding dimension j + 2, so bubb[-1] is dimension m.
    return float(bubb[-1]) + 0.0  # + 0.0 turns EntropyHub's -0.0 into 0.0


def bubble_entropy(series: np.ndarray, m: int = 2) -> np.ndarray:
    """Bubble entropy (Manis et al. 2017) of each series along the last axis.

    Computed with EntropyHub's ``BubbEn(x, m=m)`` (time delay 1, natural log) on each series
    in turn. ``BubbEn`` returns ``(Bubb, H)``: ``H[d-1]`` is the order-2 Rényi entropy of
    the bubble-sort swap counts of the embedding vectors of dimension ``d`` (``H[0] = 0``),
    and ``Bubb[j] = (H[j+2] - H[j+1]) / log((j+3)/(j+1))`` is the Bubble entropy for
    embedding dimension ``j + 2``, i.e. ``Bubb`` covers dimensions ``2..m``. This function
    returns ``Bubb[-1] = Bubb[m-2]``, the value for dimension ``m``:
    ``(H_{m+1} - H_m) / log((m+1)/(m-1))``.

    A constant or monotone series (every window sorts with the same number of swaps) has
    entropy 0.0; i.i.d. noise tends to ``log(1.8) / log(3) ≈ 0.535`` for ``m = 2`` (swap
    counts uniform on {0, 1} at dimension 2; 1/6, 2/6, 2/6, 1/6 on {0..3} at dimension 3).
    The measure is ordinal: a Gaussian random walk scores ``log 2 / log 3 ≈ 0.631``, *above*
    i.i.d. noise, while smooth signals (a slow sine, an integrated random walk) score near 0.

    Cost: EntropyHub bubble-sorts in pure Python, about 0.5 ms per 200-step series
    (19,200 series in about 10 s).

    Args:
        series: ``[..., T]``, any numeric dtype (computed in float64), with ``T > 10``
            (``BubbEn``'s minimum) and ``T > m + 1``.
        m: the embedding dimension, an integer ``>= 2``.

    Returns:
        float64 ``[...]``; NaN exactly where the series holds NaN/inf.
    """
    x = _as_series(series)
    m = _as_int(m, "m")
    if m < 2:
        raise ValueError(f"m (embedding dimension) must be an integer >= 2, got {m}")
    length = x.shape[-1]
    if length < max(MIN_BUBBLE_LENGTH, m + 2):
        raise ValueError(
            f"bubble entropy needs a series length > 10 and > m + 1 (m={m}), got {length}"
        )
    flat = x.reshape(-1, length)
    out = np.fromiter((_bubble_entropy_1d(row, m) for row in flat), np.float64, len(flat))
    return out.reshape(x.shape[:-1])


def series_statistic(messages: np.ndarray, stat: Callable[[np.ndarray], np.ndarray]) -> np.ndarray:
    """Apply a per-series statistic to a message log; one value per (episode, agent).

    Args:
        messages: ``[episodes, steps, agents, dims]``.
        stat: maps ``[..., T]`` to ``[...]`` along the last axis, e.g.
            :func:`autocorrelation` or ``functools.partial(bubble_entropy, m=3)``.

    Returns:
        float64 ``[episodes, agents]``: the statistic of each (episode, agent, dim) series
        over the steps, NaN-mean over the dims (NaN only if every dim is NaN).
    """
    array = np.asarray(messages)
    if array.ndim != 4:
        raise ValueError(
            f"messages must have shape [episodes, steps, agents, dims], got {array.shape}"
        )
    per_dim = np.asarray(stat(np.moveaxis(array, 1, -1)), dtype=np.float64)  # [E, A, D]
    expected = (array.shape[0], array.shape[2], array.shape[3])
    if per_dim.shape != expected:
        raise ValueError(
            f"stat must reduce the last (time) axis: expected shape {expected}, got {per_dim.shape}"
        )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", category=RuntimeWarning)  # all-NaN slices -> NaN
        return np.nanmean(per_dim, axis=-1)
