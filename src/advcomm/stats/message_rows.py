"""The rows of the message-statistics table: one per team role, one per agent type.

Team rows come from the cooperative-only environment's log, one per team role of the
scenario (Discovery: cooperative; VIP: the VIP and the regular agents), labelled by the
scenario class; each non-cooperative row uses only the agents of that type in its own
environment's log. Which rows make up which thesis table is the report's business
(:mod:`advcomm.report.thesis_numbering`); here every row is computed once, with its
per-episode values, which the report's verdicts bootstrap over.
"""

from __future__ import annotations

from collections.abc import Mapping

import pandas as pd

from advcomm.evaluation.roles import type_label
from advcomm.messages import MessageLog
from advcomm.roles import ADVERSARY, COOPERATIVE
from advcomm.scenarios import scenario_card
from advcomm.stats.tables import (
    coherence_decay,
    episode_statistics,
    row_statistics,
    statistics_cells,
)


def team_rows(scenario: str, log: MessageLog) -> list[tuple[str, str]]:
    """(label, role) of each team role in the cooperative log, in order of appearance."""
    cls = scenario_card(scenario)
    roles = dict.fromkeys(r for r in log.roles if r != ADVERSARY)
    return [(f"{cls.role_title(role)} messages", role) for role in roles]


def row_logs(
    scenario: str, logs: Mapping[str, MessageLog]
) -> list[tuple[str, str, MessageLog, str]]:
    """(label, agent type, log, role) for every row: the team's, then each logged type's."""
    team = [
        (label, COOPERATIVE, logs[COOPERATIVE], role)
        for label, role in team_rows(scenario, logs[COOPERATIVE])
    ]
    others = [
        (f"{type_label(t)} messages", t, log, t) for t, log in logs.items() if t != COOPERATIVE
    ]
    return team + others


def message_rows(rows: list[tuple[str, str, MessageLog, str]]) -> list[tuple]:
    """(label, messages, agent indices) for every row of :func:`row_logs`."""
    return [(label, log.messages, log.agents_with_role(role)) for label, _, log, role in rows]


def message_statistics(
    scenario: str, logs: Mapping[str, MessageLog], lag: int = 1, m: int = 2
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Every row's cells (with its agent type and role) and its per-episode values with the
    seed of its log; statistics computed once per row."""
    rows = row_logs(scenario, logs)
    values = row_statistics(message_rows(rows), lag=lag, m=m)
    episodes = episode_statistics(values)
    seeds = {label: log.metadata["seed"] for label, _, log, _ in rows}
    episodes.insert(1, "seed", episodes["row"].map(seeds))
    cells = statistics_cells(values)
    cells.insert(1, "agent_type", [agent_type for _, agent_type, _, _ in rows])
    cells.insert(2, "role", [role for _, _, _, role in rows])
    return cells, episodes


def team_summary(scenario: str, logs: Mapping[str, MessageLog]) -> dict:
    """What the report checks a scenario's numbers against: its title, the team rows (H1)
    and the row an adversary impersonates (H2, H5)."""
    cls = scenario_card(scenario)
    rows = team_rows(scenario, logs[COOPERATIVE])
    return {
        "scenario": scenario,
        "title": cls.display_title(),
        "team_rows": [label for label, _ in rows],
        "impersonated": next(label for label, role in rows if role == cls.adversary_template),
    }


def decay_by_row(scenario: str, logs: Mapping[str, MessageLog], lags: range) -> pd.DataFrame:
    """Autocorrelation at each lag for every row: how fast each type's coherence decays."""
    frames = []
    for label, messages, agents in message_rows(row_logs(scenario, logs)):
        frame = coherence_decay(messages, agents, lags=lags)
        frame.insert(0, "row", label)
        frames.append(frame)
    return pd.concat(frames, ignore_index=True)
