"""Figures 6.1-6.5 (and a scenario's curves beyond the thesis): reward per training
iteration, cooperative vs adversarial, from the learning stage's copies of the curves."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pandas as pd

from advcomm.evaluation.roles import type_label
from advcomm.report.plots import saved_axes
from advcomm.report.thesis_numbering import FigureId


def curve_path(scenarios_root: Path, scenario: str, agent_type: str) -> Path:
    """The learning stage's copy of a training curve."""
    return scenarios_root / scenario / "learning" / "curves" / f"{agent_type}.csv"


def plot_figure(
    name: str, figure: FigureId, title: str, curves: Callable[[str, str], Path], out: Path
) -> None:
    """``curves(scenario, agent_type)`` is the path of a training curve."""
    with saved_axes(
        out,
        xlabel="training iteration (one episode per env)",
        ylabel="episode task return",
        title=f"Figure {name} (ours): {figure.title}, {title}",
    ) as ax:
        for agent_type in figure.curves:
            curve = pd.read_csv(curves(figure.scenario, agent_type))
            team = agent_type == "cooperative"
            label = "cooperative" if team else f"cooperative (with {agent_type})"
            ax.plot(curve["iteration"], curve["cooperative_return"], label=label)
            if not team:
                ax.plot(
                    curve["iteration"],
                    curve["adversary_task_return"],
                    linestyle="--",
                    label=f"{type_label(agent_type).lower()} agent",
                )
