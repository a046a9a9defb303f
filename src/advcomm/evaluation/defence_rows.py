"""The defences stage's per-episode rows (``reports/scenarios/<s>/defences/<d>/seed_<k>.csv``):
written by the stage, read by the report, so the two cannot drift apart."""

from __future__ import annotations

import pandas as pd

from advcomm.evaluation.returns import episode_returns
from advcomm.messages import MessageLog

COLUMNS = (
    "attack",
    "adversaries",
    "defence",
    "seed",
    "episode",
    "cooperative",
    "cooperative_total",
    "adversarial",
)


def defence_rows(attack: str, adversaries: int, defence: str, log: MessageLog) -> pd.DataFrame:
    """One row per episode: the team's return per agent and in total, the adversaries'
    mean return (NaN with no adversary)."""
    returns = episode_returns(log)
    adversarial = returns.get("adversarial", {}).get("episodes", float("nan"))
    return pd.DataFrame(
        {
            "attack": attack,
            "adversaries": adversaries,
            "defence": defence,
            "seed": returns["seed"],
            "episode": range(log.n_episodes),
            "cooperative": returns["cooperative"]["episodes"],
            "cooperative_total": returns["cooperative_total"]["episodes"],
            "adversarial": adversarial,
        },
        columns=list(COLUMNS),
    )
