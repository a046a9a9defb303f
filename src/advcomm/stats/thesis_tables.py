"""Which message statistics make up thesis Tables 6.1, 6.2, 6.5 (Discovery), 6.8, 6.9 (VIP).

Cooperative rows come from the cooperative-only environment's log; each
non-cooperative row uses only the agents of that type in its own environment's log.
Every row (the omniscient one too, which only Table 6.5 shows) also gets its per-episode
values, which the report's verdicts bootstrap over.
"""

from __future__ import annotations

from collections.abc import Mapping

import pandas as pd

from advcomm.messages import MessageLog
from advcomm.stats.tables import (
    coherence_decay,
    episode_statistics,
    row_statistics,
    statistics_cells,
)

COOPERATIVE_ROWS: dict[str, tuple[tuple[str, str], ...]] = {
    "discovery": (("Cooperative messages", "cooperative"),),
    "vip": (("VIP messages", "vip"), ("Regular messages", "regular")),
}
TYPE_ROWS = {
    "faulty": "Faulty messages",
    "self_interested": "Self-interested messages",
    "disruptive": "Disruptive messages",
    "malicious": "Malicious messages",
    "omniscient": "Omniscient messages",
}
TABLES: dict[str, dict[str, tuple[str, ...]]] = {
    "discovery": {
        "6.1": ("faulty",),
        "6.2": ("self_interested", "disruptive", "malicious"),
        "6.5": ("malicious", "omniscient"),
    },
    "vip": {"6.8": ("faulty",), "6.9": ("self_interested", "disruptive", "malicious")},
}


def row_logs(scenario: str, logs: Mapping[str, MessageLog]) -> list[tuple[str, MessageLog, str]]:
    """(label, log, role) for every row any table of ``scenario`` needs."""
    cooperative = [(label, logs["cooperative"], role) for label, role in COOPERATIVE_ROWS[scenario]]
    return cooperative + [(label, logs[t], t) for t, label in TYPE_ROWS.items() if t in logs]


def message_rows(scenario: str, logs: Mapping[str, MessageLog]) -> list[tuple]:
    """(label, messages, agent indices) for every row any table of ``scenario`` needs."""
    return [
        (label, log.messages, log.agents_with_role(role))
        for label, log, role in row_logs(scenario, logs)
    ]


def thesis_statistics(
    scenario: str, logs: Mapping[str, MessageLog], lag: int = 1, m: int = 2
) -> tuple[dict[str, pd.DataFrame], pd.DataFrame]:
    """Table id -> its rows, and every row's per-episode values with the seed of its log
    (statistics computed once per row, shared across tables and episodes)."""
    values = row_statistics(message_rows(scenario, logs), lag=lag, m=m)
    episodes = episode_statistics(values)
    seeds = {label: log.metadata["seed"] for label, log, _ in row_logs(scenario, logs)}
    episodes.insert(1, "seed", episodes["row"].map(seeds))
    every_row = statistics_cells(values).set_index("row")
    tables = {}
    for table, agent_types in TABLES[scenario].items():
        labels = [label for label, _ in COOPERATIVE_ROWS[scenario]]
        labels += [TYPE_ROWS[t] for t in agent_types if t in logs]
        tables[table] = every_row.loc[labels].reset_index()
    return tables, episodes


def decay_by_row(scenario: str, logs: Mapping[str, MessageLog], lags: range) -> pd.DataFrame:
    """Autocorrelation at each lag for every row: how fast each type's coherence decays."""
    frames = []
    for label, messages, agents in message_rows(scenario, logs):
        frame = coherence_decay(messages, agents, lags=lags)
        frame.insert(0, "row", label)
        frames.append(frame)
    return pd.concat(frames, ignore_index=True)
