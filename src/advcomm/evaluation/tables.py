"""Assemble per-type results into the thesis's detection and filtering tables.

Tables are written in the long format of ``reference/thesis_tables.csv`` (one row per
table, row, column with mean and std), so ours and the thesis's line up by key.
"""

from __future__ import annotations

from collections.abc import Mapping

import pandas as pd

from advcomm.evaluation.roles import TYPE_LABELS

DETECTION_TABLE = {"discovery": "6.3", "vip": "6.10"}
FILTERING_TABLE = {"discovery": "6.4", "vip": "6.11"}
COLUMNS = ["table", "row", "column", "mean", "std"]


def score_table(scenario: str, scores: Mapping[str, dict]) -> pd.DataFrame:
    """Table 6.3 / 6.10: mean ± std anomaly score of each agent, one row per agent type."""
    rows = [
        (DETECTION_TABLE[scenario], TYPE_LABELS[agent_type], column, mean, std)
        for agent_type, result in scores.items()
        for column, (mean, std) in result["detectors"]["temporal"]["scores"].items()
    ]
    return pd.DataFrame(rows, columns=COLUMNS)


REWARDS = (("Cooperative reward", "cooperative"), ("Adversarial reward", "adversarial"))
SIDES = (("with_filtering", "With filtering"), ("without_filtering", "Without filtering"))


def with_and_without_rows(table: str, row: str, result: Mapping[str, dict]) -> list[tuple]:
    """The four cells "<reward> / With|Without filtering" of one row."""
    return [
        (table, row, f"{reward} / {label}", result[side][key]["mean"], result[side][key]["std"])
        for reward, key in REWARDS
        for side, label in SIDES
    ]


def filtering_table(scenario: str, returns: Mapping[str, dict]) -> pd.DataFrame:
    """Table 6.4 / 6.11: cooperative and adversarial reward with and without filtering."""
    rows = [
        cell
        for agent_type, result in returns.items()
        for cell in with_and_without_rows(
            FILTERING_TABLE[scenario], TYPE_LABELS[agent_type], result
        )
    ]
    return pd.DataFrame(rows, columns=COLUMNS)


def rates_table(scores: Mapping[str, dict], returns: Mapping[str, dict]) -> pd.DataFrame:
    """Beyond the thesis: AUC and the rules' TPR/FPR per type, detector and rule, and how
    often the online filter actually silenced each side."""
    rows = []
    for agent_type, result in scores.items():
        for detector, found in result["detectors"].items():
            for rule, rates in found["rates"].items():
                rows.append(
                    {
                        "agent_type": agent_type,
                        "detector": detector,
                        "window": found["window"],
                        "rule": rule,
                        **rates,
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


OMNISCIENT_TABLE = {"discovery": "6.6", "vip": "6.12"}
MULTI_TABLE = {"discovery": "6.7", "vip": "6.13"}


def omniscient_table(scenario: str, omniscient: dict, malicious: dict) -> pd.DataFrame:
    """Table 6.6 / 6.12: omniscient with filtering vs malicious with and without."""
    table = OMNISCIENT_TABLE[scenario]
    rows = []
    for label, result, side in (
        ("Omniscient w/ filtering", omniscient, "with_filtering"),
        ("Malicious w/ filtering", malicious, "with_filtering"),
        ("Malicious w/o filtering", malicious, "without_filtering"),
    ):
        for column, key in (
            ("Cooperative reward", "cooperative"),
            ("Adversarial reward", "adversarial"),
        ):
            cell = result[side][key]
            rows.append((table, label, column, cell["mean"], cell["std"]))
    return pd.DataFrame(rows, columns=COLUMNS)


def multi_adversary_table(scenario: str, runs: Mapping[int, dict]) -> pd.DataFrame:
    """Table 6.7 / 6.13: rewards with k adversaries, with and without filtering."""
    rows = [
        cell
        for k, result in sorted(runs.items())
        for cell in with_and_without_rows(MULTI_TABLE[scenario], f"{k} Adversaries", result)
    ]
    return pd.DataFrame(rows, columns=COLUMNS)


def multi_adversary_rates(runs: Mapping[int, dict]) -> pd.DataFrame:
    """Beyond the thesis: per k and rule, how well the threshold separates adversaries."""
    return pd.DataFrame(
        [
            {"adversaries": k, "rule": rule, **rates}
            for k, result in sorted(runs.items())
            for rule, rates in result["rates"].items()
        ]
    )
