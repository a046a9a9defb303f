"""Assemble per-type results into the detection, filtering and adversary tables.

Tables are written in the long format of ``reference/thesis_tables.csv`` without its table
id (one line per row and column with mean and std), so ours and the thesis's line up by
key; which thesis table each one is, the report decides
(:mod:`advcomm.report.thesis_numbering`). The
per-episode values behind them (returns, the AUC's pair counts) are written as long
tables too, for the report's bootstrap intervals.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import pandas as pd

from advcomm.evaluation.roles import several_roles, type_label
from advcomm.validation import InputFileError

COLUMNS = ["row", "column", "mean", "std"]


def score_table(scores: Mapping[str, dict]) -> pd.DataFrame:
    """Mean ± std anomaly score of each agent, one row per agent type (Table 6.3 / 6.10)."""
    rows = [
        (type_label(agent_type), column, cell[0], cell[1])
        for agent_type, result in scores.items()
        for column, cell in result["detectors"]["temporal"]["scores"].items()
    ]
    return pd.DataFrame(rows, columns=COLUMNS)


# The reward columns: (label, the result's cell). The thesis's "Cooperative reward" is
# read per agent (the mean over the team's agents), the cell its numbers sit beside; the
# team's total (their sum) is ours only, in case the thesis meant that instead.
TEAM_TOTAL = "Cooperative reward (team total)"
REWARDS = (
    ("Cooperative reward", "cooperative"),
    ("Adversarial reward", "adversarial"),
    (TEAM_TOTAL, "cooperative_total"),
)
SIDES = (("with_filtering", "With filtering"), ("without_filtering", "Without filtering"))


def reward(result: Mapping[str, dict], side: str, key: str, row: str) -> tuple[float, float]:
    """Mean and std of one side's reward cell; a result written before the cell existed
    is an input-file error naming the stage to re-run, not a bare KeyError."""
    try:
        cell = result[side][key]
    except KeyError:
        raise InputFileError(
            f"the {row} result has no {key!r} reward ({side}): it predates it; re-run the "
            "stage that wrote it"
        ) from None
    return cell["mean"], cell["std"]


def with_and_without_rows(row: str, result: Mapping[str, dict]) -> list[tuple]:
    """The cells "<reward> / With|Without filtering" of one row."""
    return [
        (row, f"{label} / {side_label}", *reward(result, side, key, row))
        for label, key in REWARDS
        for side, side_label in SIDES
    ]


def filtering_table(returns: Mapping[str, dict]) -> pd.DataFrame:
    """Cooperative and adversarial reward with and without filtering (Table 6.4 / 6.11)."""
    rows = [
        cell
        for agent_type, result in returns.items()
        for cell in with_and_without_rows(type_label(agent_type), result)
    ]
    return pd.DataFrame(rows, columns=COLUMNS)


def _scalars(rates: Mapping) -> dict:
    """The rates without their per-episode counts (those go to the episode tables)."""
    return {key: value for key, value in rates.items() if key != "episodes"}


def rates_table(scores: Mapping[str, dict], returns: Mapping[str, dict], seed: int) -> pd.DataFrame:
    """Beyond the thesis: AUC and the rules' TPR/FPR per type, detector and rule, and how
    often the online filter actually silenced each side; the seed travels with the rates,
    which the report pools over seeds, so each line it writes can name its own."""
    rows = []
    for agent_type, result in scores.items():
        for detector, found in result["detectors"].items():
            for rule, rates in found["rates"].items():
                rows.append(
                    {
                        "agent_type": agent_type,
                        "seed": seed,
                        "detector": detector,
                        "window": found["window"],
                        "rule": rule,
                        **_scalars(rates),
                    }
                )
    frame = pd.DataFrame(rows)
    silenced = pd.DataFrame(
        [
            {
                "agent_type": t,
                "online_silenced_cooperative": r["with_filtering"]["silenced_fraction"][
                    "cooperative"
                ],
                "online_silenced_adversarial": r["with_filtering"]["silenced_fraction"][
                    "adversarial"
                ],
            }
            for t, r in returns.items()
        ]
    )
    return frame.merge(silenced, on="agent_type", how="left")


# The ``run`` of the multi_adversary stage's results in the episode tables.
MULTI_RUN = "multi_adversary"


def omniscient_table(omniscient: dict, malicious: dict) -> pd.DataFrame:
    """Omniscient with filtering vs malicious with and without (Table 6.6 / 6.12)."""
    rows = []
    for row, result, side in (
        ("Omniscient w/ filtering", omniscient, "with_filtering"),
        ("Malicious w/ filtering", malicious, "with_filtering"),
        ("Malicious w/o filtering", malicious, "without_filtering"),
    ):
        rows += [(row, label, *reward(result, side, key, row)) for label, key in REWARDS]
    return pd.DataFrame(rows, columns=COLUMNS)


def multi_adversary_table(runs: Mapping[int, dict]) -> pd.DataFrame:
    """Rewards with k adversaries, with and without filtering (Table 6.7 / 6.13)."""
    rows = [
        cell
        for k, result in sorted(runs.items())
        for cell in with_and_without_rows(f"{k} Adversaries", result)
    ]
    return pd.DataFrame(rows, columns=COLUMNS)


def multi_adversary_rates(runs: Mapping[int, dict], seed: int) -> pd.DataFrame:
    """Beyond the thesis: per k and rule, how well the threshold separates adversaries
    (with the seed, as :func:`rates_table`)."""
    return pd.DataFrame(
        [
            {
                "adversaries": k,
                "seed": seed,
                "team_size": result["team_size"],
                "rule": rule,
                **_scalars(rates),
            }
            for k, result in sorted(runs.items())
            for rule, rates in result["rates"].items()
        ]
    )


EPISODE_RETURN_COLUMNS = [
    "run",
    "adversaries",
    "filtering",
    "seed",
    "episode",
    "cooperative",
    "adversarial",
    "cooperative_total",
]


def episode_returns_table(runs: Mapping[tuple[str, int], dict]) -> pd.DataFrame:
    """Per-episode cooperative (per agent), adversarial and team-total reward of each
    (run, adversaries) result, with and without filtering: the samples behind Tables 6.4,
    6.6, 6.7 (6.11-6.13)."""
    rows = []
    for (run, k), result in runs.items():
        for side, label in SIDES:
            cells = result[side]
            try:
                team, adversary, total = (
                    cells[key]["episodes"]
                    for key in ("cooperative", "adversarial", "cooperative_total")
                )
                seed = cells["seed"]
            except KeyError as err:
                raise InputFileError(
                    f"the {run} result (k={k}, {label.lower()}) has no per-episode returns "
                    f"({err.args[0]}): it predates them; re-run the stage that wrote it"
                ) from None
            rows += [
                (run, k, label, seed, episode, c, a, t)
                for episode, (c, a, t) in enumerate(zip(team, adversary, total, strict=True))
            ]
    return pd.DataFrame(rows, columns=EPISODE_RETURN_COLUMNS)


# auc_episodes.csv / auc_pairs.csv: whose windows the team side counts. POOLED rows rank
# the adversaries against every team agent; in a team of several roles, rows naming the
# role the adversaries impersonate rank them against that role's agents only (the score
# JSON's ``own_role``: :func:`advcomm.evaluation.detection.own_role_rates`). The report's
# H3 verdict reads both (:mod:`advcomm.report.verdicts.detection`).
TEAM_ROLE = "team_role"
POOLED = "all"


def _episodes(rates: Mapping[str, dict], agent_type: str, detector: str, reading: str) -> dict:
    """The per-episode AUC counts of one reading; they do not depend on the rule, so they
    are read from the first rule's rates."""
    try:
        return next(iter(rates.values()))["episodes"]
    except (KeyError, StopIteration):
        raise InputFileError(
            f"the {agent_type} scores ({detector}, team {reading}) have no per-episode AUC "
            "counts: they predate them (re-run the score stage), or no window was scored"
        ) from None


def _readings(agent_type: str, result: Mapping, detector: str, found: Mapping) -> dict:
    """Team reading -> its rates: the pooled one, and in a team of several roles the
    adversaries' own role."""
    readings = {POOLED: found["rates"]}
    if "own_role" in found:
        readings[found["own_role"]["role"]] = found["own_role"]["rates"]
    elif several_roles(result.get("roles", ())):
        raise InputFileError(
            f"the {agent_type} scores ({detector}) come from a team of several roles but "
            "have no own-role rates: they predate them; re-run the score stage"
        )
    return readings


def auc_tables(scores: Mapping[str, dict], seed: int) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Per (type, detector, team reading): each episode's window counts, and the AUC's
    pair counts per (adversary episode, team episode), from which the report resamples
    the AUC. The team reading (``team_role``) is POOLED for every type, and in a team of
    several roles also the role the adversaries impersonate (its agents' windows only).
    """
    counts, pairs = [], []
    for agent_type, result in scores.items():
        for detector, found in result["detectors"].items():
            for reading, rates in _readings(agent_type, result, detector, found).items():
                episodes = _episodes(rates, agent_type, detector, reading)
                key = {
                    "agent_type": agent_type,
                    "detector": detector,
                    TEAM_ROLE: reading,
                    "seed": seed,
                }
                counts += [
                    {**key, "episode": e, "adversary_windows": a, "team_windows": t}
                    for e, (a, t) in enumerate(
                        zip(episodes["adversary_windows"], episodes["team_windows"], strict=True)
                    )
                ]
                pairs += [
                    {**key, "episode_adversary": i, "episode_team": j, "pairs": value}
                    for i, row in enumerate(episodes["auc_pairs"])
                    for j, value in enumerate(row)
                ]
    return pd.DataFrame(counts), pd.DataFrame(pairs)


def write_tables(folder: Path, frames: Mapping[str, pd.DataFrame]) -> None:
    """``<folder>/<name>.csv`` for each frame."""
    folder.mkdir(parents=True, exist_ok=True)
    for name, frame in frames.items():
        frame.to_csv(folder / f"{name}.csv", index=False)
