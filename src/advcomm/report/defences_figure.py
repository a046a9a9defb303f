"""``figures/defences_<scenario>.png``: the team's return per agent under each defence
and attack, with its 95% bootstrap interval (seeds, then episodes within them), grouped
by attack so each defence reads against no defence on the same episodes."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from advcomm.report.defences import BASELINE, ScenarioDefences
from advcomm.report.plots import saved_axes
from advcomm.report.verdicts.outcomes import Comparison

GROUP_WIDTH = 0.8  # of the unit between two attacks, shared by their defences


def figure_name(scenario: str) -> str:
    """Under reports/figures/, where REPORT.md links it from."""
    return f"defences_{scenario}.png"


def returns_by_defence(found: ScenarioDefences) -> dict[str, list[Comparison]]:
    """Defence (no defence first) -> its team return on each attack, in attack order."""
    by_defence = {BASELINE: [a.baseline for a in found.attacks]}
    for a in found.attacks:
        for d in a.defended:
            by_defence.setdefault(d.defence, []).append(d.team)
    return by_defence


def plot_defences(found: ScenarioDefences, out: Path) -> None:
    """One point per defence and attack, its interval as the error bar; ``found`` must
    hold attacks (the stage ran for the scenario)."""
    by_defence = returns_by_defence(found)
    x = np.arange(len(found.attacks))
    step = GROUP_WIDTH / len(by_defence)
    with saved_axes(
        out,
        xlabel="attack",
        ylabel="team return per agent",
        title=f"Defences, {found.title}: team return ({found.attacks[0].baseline.level:.0%} "
        "interval)",
        size=(max(7.0, 1.2 * len(x)), 4.5),
    ) as ax:
        for i, (defence, returns) in enumerate(by_defence.items()):
            mean = np.array([c.estimate for c in returns])
            ends = np.array([[c.estimate - c.low, c.high - c.estimate] for c in returns]).T
            spread = np.maximum(ends, 0.0)  # a zero-width interval's ends may miss by a bit
            offset = (i - (len(by_defence) - 1) / 2) * step
            ax.errorbar(x + offset, mean, yerr=spread, fmt="o", capsize=3, label=defence)
        ax.set_xticks(x, [a.label for a in found.attacks], rotation=20, ha="right")
