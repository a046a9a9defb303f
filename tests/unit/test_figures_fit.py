"""Figures a reader can read: one panel per agent type, and every title and legend inside
the canvas, for every figure the report draws, however long its title."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest

from advcomm.report import plots
from advcomm.report.figures import plot_figure
from advcomm.report.over_seeds import Bootstrap
from advcomm.report.plots import saved_axes, text_fits
from advcomm.report.thesis_numbering import report_figures

SEEDS = (0, 1, 2)
TYPES = ("faulty", "self_interested", "disruptive", "malicious")
LONG_TITLE = "a scenario whose title is long enough to run off a narrow figure, " * 3


@pytest.fixture
def checked(monkeypatch) -> list[tuple[bool, int]]:
    """Every figure saved while the test runs: whether its text fits, and its panels."""
    seen: list[tuple[bool, int]] = []
    save = plots._save

    def checking(fig, out):
        save(fig, out)
        seen.append((text_fits(fig), len(fig.axes)))

    monkeypatch.setattr(plots, "_save", checking)
    return seen


def write_curve(path: Path, seed: int) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    iterations = np.arange(1, 31)
    pd.DataFrame(
        {
            "iteration": iterations,
            "cooperative_return": iterations * (1.0 + seed),
            "adversary_task_return": -iterations + seed,
        }
    ).to_csv(path, index=False)
    return path


def test_text_fits_catches_a_title_that_runs_off_the_canvas():
    fig, ax = plt.subplots(figsize=(3, 2))
    ax.set_title(LONG_TITLE)
    fig.canvas.draw()
    assert not text_fits(fig)
    plt.close(fig)


@pytest.mark.parametrize("name", list(report_figures(["discovery", "vip", "rendezvous"], TYPES)))
def test_every_training_figure_has_a_panel_per_type_and_fits(name, tmp_path, checked):
    figure = report_figures(["discovery", "vip", "rendezvous"], TYPES)[name]

    def curves(scenario: str, agent_type: str, seed: int) -> Path:
        return write_curve(tmp_path / scenario / agent_type / f"seed_{seed}.csv", seed)

    out = tmp_path / f"figure_{name}.png"
    plot_figure(name, figure, LONG_TITLE, curves, SEEDS, out, Bootstrap(resamples=50))
    assert out.is_file()
    assert checked == [(True, len(figure.curves))]


def test_a_single_axes_figure_wraps_its_long_title_inside(tmp_path, checked):
    """The coherence-decay and defences figures' frame."""
    with saved_axes(tmp_path / "decay.png", xlabel="lag", ylabel="r", title=LONG_TITLE) as ax:
        ax.plot([1, 2, 3], [0.9, 0.5, 0.2], label="a row whose label is long, too")
    assert checked == [(True, 1)]
