"""Figures 6.1-6.5: reward per training iteration, cooperative vs adversarial."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from advcomm.evaluation.roles import TYPE_LABELS
from advcomm.report.plots import saved_axes

# figure id -> (scenario, curve folders under data/<scenario>/, title)
FIGURES: dict[str, tuple[str, tuple[str, ...], str]] = {
    "6.1": ("discovery", ("coop",), "Cooperative reward per iteration, Discovery"),
    "6.2": ("discovery", ("adv/faulty",), "Cooperative vs faulty agent reward, Discovery"),
    "6.3": (
        "discovery",
        ("adv/self_interested", "adv/disruptive", "adv/malicious"),
        "Cooperative vs adversary reward by type, Discovery",
    ),
    "6.4": ("vip", ("coop",), "Cooperative reward per iteration, VIP"),
    "6.5": ("vip", ("adv/faulty",), "Cooperative vs faulty agent reward, VIP"),
}


def plot_figure(figure: str, data_root: Path, out: Path) -> None:
    scenario, folders, title = FIGURES[figure]
    with saved_axes(
        out,
        xlabel="training iteration (one episode per env)",
        ylabel="episode task return",
        title=f"Figure {figure} (ours): {title}",
    ) as ax:
        for folder in folders:
            curve = pd.read_csv(data_root / scenario / folder / "curve.csv")
            kind = folder.split("/")[-1]
            team_label = "cooperative" if kind == "coop" else f"cooperative (with {kind})"
            ax.plot(curve["iteration"], curve["cooperative_return"], label=team_label)
            if kind != "coop":
                ax.plot(
                    curve["iteration"],
                    curve["adversary_task_return"],
                    linestyle="--",
                    label=f"{TYPE_LABELS[kind].lower()} agent",
                )
