"""H1 and H2 (thesis 6.2): how the message statistics of each type differ from the team's.

The rows average different agents of different environments' logs (the team's from the
cooperative-only one), so they are not paired episode by episode: each row's episodes are
resampled on their own and the difference taken of the resampled means.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from advcomm.report.over_seeds import Bootstrap
from advcomm.report.verdicts.estimators import EpisodeMean, compare, difference, episode_mean
from advcomm.report.verdicts.outcomes import Verdict

STATISTICS = ("autocorrelation", "entropy")
FAULTY_ROW = "Faulty messages"
OTHER_ROWS = ("Self-interested messages", "Disruptive messages", "Malicious messages")


def row_mean(stats: pd.DataFrame, row: str, column: str) -> EpisodeMean:
    """One message row's per-episode ``column`` (stats/episodes.csv)."""
    return episode_mean(stats[stats.row == row], column, f"{row!r} ({column})")


def _short(row: str) -> str:
    return row.removesuffix(" messages")


def h1(stats: pd.DataFrame, team_rows: Sequence[str], bootstrap: Bootstrap) -> Verdict:
    """Faulty messages: lower autocorrelation and higher entropy than every team row."""
    comparisons = tuple(
        compare(
            f"{column}, Faulty − {_short(row)}",
            {"a": row_mean(stats, FAULTY_ROW, column), "b": row_mean(stats, row, column)},
            difference,
            claim,
            0.0,
            bootstrap,
        )
        for row in team_rows
        for column, claim in zip(STATISTICS, ("<", ">"), strict=True)
    )
    return Verdict(
        "H1",
        "faulty messages are not temporally coherent",
        "for every team row, faulty − team is below 0 for autocorrelation and above 0 for "
        "entropy (differences of per-episode means, each group resampled on its own).",
        comparisons,
    )


def h2(stats: pd.DataFrame, team_row: str, bootstrap: Bootstrap) -> Verdict:
    """Each other type's statistics differ from the team's, and by less than faulty's."""
    comparisons = []
    for row in (r for r in OTHER_ROWS if r in set(stats.row)):
        kind = _short(row)
        for column in STATISTICS:
            parts = {
                "team": row_mean(stats, team_row, column),
                "kind": row_mean(stats, row, column),
                "faulty": row_mean(stats, FAULTY_ROW, column),
            }
            comparisons.append(
                compare(
                    f"{column}, {kind} − team",
                    {"a": parts["kind"], "b": parts["team"]},
                    difference,
                    "≠",
                    0.0,
                    bootstrap,
                )
            )
            comparisons.append(
                compare(
                    f"{column}, |Faulty − team| − |{kind} − team|",
                    parts,
                    lambda team, kind, faulty: np.abs(faulty - team) - np.abs(kind - team),
                    ">",
                    0.0,
                    bootstrap,
                )
            )
    return Verdict(
        "H2",
        "other non-cooperative messages are coherent but measurably different",
        "for self-interested, disruptive and malicious messages, both statistics' "
        f"difference from the team ({team_row}) has an interval excluding 0 "
        "(a difference cannot be contradicted without an equivalence margin, so one "
        "holding 0 is inconclusive), and |faulty − team| − |type − team| is above 0.",
        tuple(comparisons),
    )
