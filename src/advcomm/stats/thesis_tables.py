"""Which message statistics make up thesis Tables 6.1, 6.2, 6.5 (Discovery), 6.8, 6.9 (VIP).

Cooperative rows come from the cooperative-only environment's log; each
non-cooperative row uses only the agents of that type in its own environment's log.
"""

from __future__ import annotations

from collections.abc import Mapping

import pandas as pd

from advcomm.messages import MessageLog
from advcomm.stats.tables import coherence_decay, statistics_table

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


def message_rows(scenario: str, logs: Mapping[str, MessageLog]) -> list[tuple]:
    """(label, messages, agent indices) for every row any table of ``scenario`` needs."""
    cooperative = logs["cooperative"]
    rows = [
        (label, cooperative.messages, cooperative.agents_with_role(role))
        for label, role in COOPERATIVE_ROWS[scenario]
    ]
    for agent_type, label in TYPE_ROWS.items():
        if agent_type in logs:
            log = logs[agent_type]
            rows.append((label, log.messages, log.agents_with_role(agent_type)))
    return rows


def thesis_statistics_tables(
    scenario: str, logs: Mapping[str, MessageLog], lag: int = 1, m: int = 2
) -> dict[str, pd.DataFrame]:
    """Table id -> its rows (statistics computed once per row, shared across tables)."""
    every_row = statistics_table(message_rows(scenario, logs), lag=lag, m=m).set_index("row")
    tables = {}
    for table, agent_types in TABLES[scenario].items():
        labels = [label for label, _ in COOPERATIVE_ROWS[scenario]]
        labels += [TYPE_ROWS[t] for t in agent_types if t in logs]
        tables[table] = every_row.loc[labels].reset_index()
    return tables


def decay_by_row(scenario: str, logs: Mapping[str, MessageLog], lags: range) -> pd.DataFrame:
    """Autocorrelation at each lag for every row: how fast each type's coherence decays."""
    frames = []
    for label, messages, agents in message_rows(scenario, logs):
        frame = coherence_decay(messages, agents, lags=lags)
        frame.insert(0, "row", label)
        frames.append(frame)
    return pd.concat(frames, ignore_index=True)
