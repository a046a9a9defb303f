"""Statistics tables in the shape of thesis Tables 6.1/6.2/6.8/6.9, and coherence decay.

A cell is ``mean ± std`` of the per-(episode, agent) values (each already averaged over the
message dims, :func:`advcomm.stats.temporal.series_statistic`) over the chosen agents and
all episodes. ``std`` is the population standard deviation (``ddof=0``); NaN values are
skipped, and a cell with no finite value is an error rather than a NaN in a table.
"""

from __future__ import annotations

import functools
import warnings
from collections.abc import Iterable, Sequence

import numpy as np
import pandas as pd

from advcomm.stats.temporal import _as_int, autocorrelation, bubble_entropy, series_statistic

STATISTICS_COLUMNS = (
    "row",
    "autocorrelation_mean",
    "autocorrelation_std",
    "entropy_mean",
    "entropy_std",
)
DECAY_COLUMNS = ("lag", "autocorrelation_mean", "autocorrelation_std")


def _check_agents(agent_indices: Sequence[int], n_agents: int) -> list[int]:
    agents = [_as_int(agent, "agent index") for agent in agent_indices]
    if not agents:
        raise ValueError("agent_indices is empty: a cell needs at least one agent")
    bad = [agent for agent in agents if not 0 <= agent < n_agents]
    if bad:
        raise ValueError(f"agent indices {bad} out of range for {n_agents} agents")
    if len(set(agents)) != len(agents):
        raise ValueError(f"agent indices {agents} contain duplicates")
    return agents


def stat_cell(values: np.ndarray, agent_indices: Sequence[int]) -> tuple[float, float]:
    """``(mean, std)`` of ``values[:, agent_indices]`` over those agents and all episodes.

    Args:
        values: ``[episodes, agents]``, e.g. from :func:`series_statistic`.
        agent_indices: the agents of the row's type (distinct, ``0 <= i < agents``).

    Returns:
        ``(nanmean, nanstd)`` as Python floats, ``std`` with ``ddof=0``.

    Raises:
        ValueError: on a bad shape or index, or when no selected value is finite.
    """
    array = np.asarray(values, dtype=np.float64)
    if array.ndim != 2:
        raise ValueError(f"values must have shape [episodes, agents], got {array.shape}")
    agents = _check_agents(agent_indices, array.shape[1])
    selected = array[:, agents]
    finite = selected[np.isfinite(selected)]
    if finite.size == 0:
        raise ValueError(
            f"no finite values for agents {agents} over {array.shape[0]} episodes "
            "(every series was NaN/inf)"
        )
    return float(finite.mean()), float(finite.std())


def _check_messages(messages: np.ndarray, label: str) -> np.ndarray:
    array = np.asarray(messages)
    if array.ndim != 4:
        raise ValueError(
            f"messages for row {label!r} must have shape [episodes, steps, agents, dims], "
            f"got {array.shape}"
        )
    return array


def row_statistics(
    rows: list[tuple[str, np.ndarray, list[int]]], lag: int = 1, m: int = 2
) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Label -> (autocorrelation, entropy), each ``[episodes, agents of the row]``.

    Computed once per row (Bubble entropy is the slow part) and shared by the table cells
    (:func:`statistics_cells`) and the per-episode values (:func:`episode_statistics`).

    Args:
        rows: ``(label, messages [episodes, steps, agents, dims], agent indices)``; only the
            listed agents' messages are analysed (e.g. the cooperative agents of a run with
            a planted adversary). Labels must be distinct.
        lag: the autocorrelation lag.
        m: the Bubble entropy embedding dimension.
    """
    if not rows:
        raise ValueError("rows is empty: a statistics table needs at least one row")
    labels = [row[0] for row in rows]
    duplicates = sorted({label for label in labels if labels.count(label) > 1})
    if duplicates:
        raise ValueError(f"row labels must be distinct, got duplicates {duplicates}")
    values = {}
    for label, messages, agent_indices in rows:
        array = _check_messages(messages, label)
        chosen = array[:, :, _check_agents(agent_indices, array.shape[2]), :]
        ac = series_statistic(chosen, functools.partial(autocorrelation, lag=lag))
        en = series_statistic(chosen, functools.partial(bubble_entropy, m=m))
        values[label] = (ac, en)
    return values


def statistics_cells(values: dict[str, tuple[np.ndarray, np.ndarray]]) -> pd.DataFrame:
    """One row per label: autocorrelation and Bubble entropy cells over (episode, agent).

    Returns:
        columns ``row, autocorrelation_mean, autocorrelation_std, entropy_mean,
        entropy_std``, in the order of ``values``.
    """
    records = []
    for label, (ac, en) in values.items():
        every = list(range(ac.shape[1]))
        records.append((label, *stat_cell(ac, every), *stat_cell(en, every)))
    return pd.DataFrame.from_records(records, columns=list(STATISTICS_COLUMNS))


def episode_statistics(values: dict[str, tuple[np.ndarray, np.ndarray]]) -> pd.DataFrame:
    """One line per (label, episode): each statistic averaged over the row's agents in that
    episode, the unit the report's bootstrap resamples.

    Returns:
        columns ``row, episode, autocorrelation, entropy``; NaN values are skipped, so a
        value is NaN only where every agent's series was (never for a message log).
    """
    frames = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", category=RuntimeWarning)  # all-NaN episode -> NaN
        for label, (ac, en) in values.items():
            frames.append(
                pd.DataFrame(
                    {
                        "row": label,
                        "episode": np.arange(ac.shape[0]),
                        "autocorrelation": np.nanmean(ac, axis=1),
                        "entropy": np.nanmean(en, axis=1),
                    }
                )
            )
    return pd.concat(frames, ignore_index=True)


def statistics_table(
    rows: list[tuple[str, np.ndarray, list[int]]], lag: int = 1, m: int = 2
) -> pd.DataFrame:
    """One row per (label, message log, agents): autocorrelation and Bubble entropy cells
    (:func:`row_statistics`, then :func:`statistics_cells`)."""
    return statistics_cells(row_statistics(rows, lag=lag, m=m))


def coherence_decay(
    messages: np.ndarray, agents: Sequence[int], lags: Iterable[int] = range(1, 11)
) -> pd.DataFrame:
    """Autocorrelation cell of the given agents' messages as a function of the lag.

    Args:
        messages: ``[episodes, steps, agents, dims]``.
        agents: the agent indices to pool.
        lags: each ``1 <= lag < steps``.

    Returns:
        columns ``lag, autocorrelation_mean, autocorrelation_std``, one row per lag.
    """
    array = _check_messages(messages, "coherence_decay")
    chosen = array[:, :, _check_agents(agents, array.shape[2]), :]
    lag_list = [_as_int(lag, "lag") for lag in lags]
    if not lag_list:
        raise ValueError("lags is empty")
    every = list(range(chosen.shape[2]))
    records = []
    for lag in lag_list:
        values = series_statistic(chosen, functools.partial(autocorrelation, lag=lag))
        records.append((lag, *stat_cell(values, every)))
    return pd.DataFrame.from_records(records, columns=list(DECAY_COLUMNS))
