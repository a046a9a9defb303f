"""Figures 6.1-6.5 (and a scenario's curves beyond the thesis): reward per training
iteration, cooperative vs adversarial, from the learning stage's copies of the curves:
the mean over seeds, shaded by its 95% bootstrap interval over seeds, one panel per agent
type."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from advcomm.evaluation.roles import type_label
from advcomm.report.over_seeds import Bootstrap, band_over_seeds
from advcomm.report.plots import saved_panels
from advcomm.report.thesis_numbering import FigureId
from advcomm.seed_layout import seed_entry


def curve_path(scenarios_root: Path, scenario: str, agent_type: str, seed: int) -> Path:
    """The learning stage's copy of a seed's training curve."""
    learning = scenarios_root / scenario / "learning"
    return seed_entry(learning, seed) / "curves" / f"{agent_type}.csv"


def curves_over_seeds(paths: Sequence[Path], column: str) -> tuple[np.ndarray, np.ndarray]:
    """The iterations every seed's curve has, and ``[seeds, iterations]`` of ``column``."""
    frames = [pd.read_csv(path).set_index("iteration")[column] for path in paths]
    aligned = pd.concat(frames, axis=1, join="inner")
    return aligned.index.to_numpy(), aligned.to_numpy(float).T


def plot_figure(
    name: str,
    figure: FigureId,
    title: str,
    curves: Callable[[str, str, int], Path],
    seeds: Sequence[int],
    out: Path,
    bootstrap: Bootstrap,
) -> None:
    """One panel per agent type of the figure (the team, and the adversary beside it),
    so no two types' bands overlap; ``curves(scenario, agent_type, seed)`` is the path of
    a training curve."""
    panel_titles = [
        "the team alone" if t == "cooperative" else f"with a {type_label(t).lower()} agent"
        for t in figure.curves
    ]
    with saved_panels(
        out,
        panel_titles,
        xlabel="training iteration (one episode per env)",
        ylabel="episode task return",
        title=f"Figure {name} (ours, {len(seeds)} seed(s)): {figure.title}, {title}",
    ) as panels:
        for ax, agent_type in zip(panels, figure.curves, strict=True):
            paths = [curves(figure.scenario, agent_type, seed) for seed in seeds]
            lines = [("cooperative_return", "-", "cooperative")]
            if agent_type != "cooperative":
                lines.append(
                    ("adversary_task_return", "--", f"{type_label(agent_type).lower()} agent")
                )
            for column, style, label in lines:
                x, values = curves_over_seeds(paths, column)
                mean, low, high = band_over_seeds(values, bootstrap)
                (drawn,) = ax.plot(x, mean, linestyle=style, label=label)
                if len(seeds) > 1:
                    ax.fill_between(x, low, high, color=drawn.get_color(), alpha=0.2)
