"""The frame every figure shares: headless matplotlib, labelled axes (one, or a row of
panels), legends, a PNG, and every piece of text inside the canvas.

Stages run on machines with no display, so the backend is Agg; each figure closes its
matplotlib figure once saved, since a stage may draw many. Titles are wrapped to the
figure's width and the layout is made tight before saving, so no title or legend runs
off the canvas (:func:`text_fits` checks it; the tests call it on every figure kind).
"""

from __future__ import annotations

import textwrap
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.axes import Axes
from matplotlib.figure import Figure

# Characters of a title per inch of the axes or figure it sits over (about 10 pt text).
CHARS_PER_INCH = 9
PANEL_SIZE = (4.2, 3.4)  # inches, one panel of a row


def wrapped(title: str, width_inches: float) -> str:
    """``title`` broken into lines that fit ``width_inches``."""
    return "\n".join(textwrap.wrap(title, max(20, int(width_inches * CHARS_PER_INCH))))


def text_fits(fig: Figure) -> bool:
    """Whether every artist's text of ``fig`` lies inside its canvas (the tight bounding
    box, as ``savefig(bbox_inches="tight")`` would crop to, within the figure's)."""
    renderer = fig.canvas.get_renderer()
    tight = fig.get_tightbbox(renderer)
    width, height = fig.get_size_inches()
    slack = 0.02  # inches: rounding of text extents
    return (
        tight.x0 >= -slack
        and tight.y0 >= -slack
        and tight.x1 <= width + slack
        and tight.y1 <= height + slack
    )


def _save(fig: Figure, out: Path) -> None:
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120)


@contextmanager
def saved_axes(
    out: Path, *, xlabel: str, ylabel: str, title: str, size: tuple[float, float] = (7, 4)
) -> Iterator[Axes]:
    """Axes to draw on; on leaving, labelled, given a legend and saved to ``out``."""
    fig, ax = plt.subplots(figsize=size)
    try:
        yield ax
        ax.set(xlabel=xlabel, ylabel=ylabel, title=wrapped(title, size[0]))
        ax.legend(fontsize="small")
        _save(fig, out)
    finally:
        plt.close(fig)


@contextmanager
def saved_panels(
    out: Path, titles: Sequence[str], *, xlabel: str, ylabel: str, title: str
) -> Iterator[list[Axes]]:
    """A row of panels, one per ``titles`` entry, sharing the y axis; on leaving, each
    titled and given its own legend, the figure titled over them, saved to ``out``."""
    width = PANEL_SIZE[0] * len(titles)
    fig, axes = plt.subplots(
        1, len(titles), figsize=(width, PANEL_SIZE[1]), sharey=True, squeeze=False
    )
    panels = list(axes[0])
    try:
        yield panels
        for ax, panel_title in zip(panels, titles, strict=True):
            ax.set(xlabel=xlabel, title=wrapped(panel_title, PANEL_SIZE[0]))
            ax.legend(fontsize="small")
        panels[0].set_ylabel(ylabel)
        fig.suptitle(wrapped(title, width))
        _save(fig, out)
    finally:
        plt.close(fig)
