"""The frame every figure shares: headless matplotlib, one axes, labels, legend, a PNG.

Stages run on machines with no display, so the backend is Agg; each figure closes its
matplotlib figure once saved, since a stage may draw many.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.axes import Axes


@contextmanager
def saved_axes(
    out: Path, *, xlabel: str, ylabel: str, title: str, size: tuple[float, float] = (7, 4)
) -> Iterator[Axes]:
    """Axes to draw on; on leaving, labelled, given a legend and saved to ``out``."""
    fig, ax = plt.subplots(figsize=size)
    try:
        yield ax
        ax.set(xlabel=xlabel, ylabel=ylabel, title=title)
        ax.legend(fontsize="small")
        fig.tight_layout()
        out.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(out, dpi=120)
    finally:
        plt.close(fig)
