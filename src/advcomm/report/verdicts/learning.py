"""Did each adversary learn? The rise test on its training curve (the report's learning
tables, and the README's team summary with the same windows)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from advcomm.validation import InputFileError

# The adversary's training (rewritten) return first; the task return if a curve lacks it.
LEARNING_COLUMNS = ("adversary_train_return", "adversary_task_return")
LEARNING_WINDOW = 10


def training_curve_path(data_root: Path, scenario: str, agent_type: str, seed: int) -> Path:
    """The curve a training stage writes for a seed (``cooperative``: the team's)."""
    folder = "coop" if agent_type == "cooperative" else f"adv/{agent_type}"
    return data_root / scenario / folder / f"seed_{seed}" / "curve.csv"


@dataclass(frozen=True)
class Learning:
    """Did an adversary's training curve rise: last window's mean above the first's by
    more than two standard errors of the difference?"""

    agent_type: str
    seed: int
    column: str
    iterations: int
    window: int
    first_mean: float
    last_mean: float
    se: float

    @property
    def difference(self) -> float:
        return self.last_mean - self.first_mean

    @property
    def outcome(self) -> str:
        if self.window < 2:
            return "too short to test"
        return "rose" if self.difference > 2 * self.se else "did not rise"


def learning(
    agent_type: str, curve: pd.DataFrame, seed: int, columns: Sequence[str] = LEARNING_COLUMNS
) -> Learning:
    """The first and last ``LEARNING_WINDOW`` iterations, or thirds under twice that, of the
    first of ``columns`` the curve has values in (the team's curve is read with its own
    column; a curve writes an adversary's columns empty for the team)."""
    column = next((c for c in columns if c in curve.columns and curve[c].notna().any()), None)
    if column is None:
        wanted = tuple(columns)
        raise InputFileError(f"{agent_type} curve has no values in any of the columns {wanted}")
    values = curve[column].dropna().to_numpy(float)
    n = len(values)
    window = LEARNING_WINDOW if n >= 2 * LEARNING_WINDOW else n // 3
    if window < 2:
        nan = float("nan")
        return Learning(agent_type, seed, column, n, window, nan, nan, nan)
    first, last = values[:window], values[-window:]
    se = float(np.sqrt(first.var(ddof=1) / window + last.var(ddof=1) / window))
    return Learning(
        agent_type, seed, column, n, window, float(first.mean()), float(last.mean()), se
    )


def learning_table(results: Sequence[Learning]) -> pd.DataFrame:
    return pd.DataFrame(
        [
            {
                "agent_type": r.agent_type,
                "seed": r.seed,
                "column": r.column,
                "iterations": r.iterations,
                "window": r.window,
                "first_mean": r.first_mean,
                "last_mean": r.last_mean,
                "difference": r.difference,
                "se_difference": r.se,
                "outcome": r.outcome,
            }
            for r in results
        ]
    )
