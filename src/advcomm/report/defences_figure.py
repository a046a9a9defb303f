"""``figures/defences_<scenario>.png``: each defence's paired change of the team's return
per agent against no defence, per attack, with its paired 95% bootstrap interval (seeds,
then episodes within them). Absolute returns with their between-seed spread would hide
every difference; the paired change on the same episodes shows it (a bar that clears 0
is a defence that helps, or costs, against that attack)."""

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


def changes_by_defence(found: ScenarioDefences) -> dict[str, list[Comparison]]:
    """Defence (no defence left out: its change is 0) -> its paired change on each attack,
    in attack order."""
    by_defence: dict[str, list[Comparison]] = {}
    for a in found.attacks:
        for d in a.defended:
            by_defence.setdefault(d.defence, []).append(d.change)
    return by_defence


def plot_defences(found: ScenarioDefences, out: Path) -> None:
    """One point per defence and attack, its paired interval as the error bar; ``found``
    must hold attacks (the stage ran for the scenario)."""
    by_defence = changes_by_defence(found)
    x = np.arange(len(found.attacks))
    step = GROUP_WIDTH / max(1, len(by_defence))
    level = found.attacks[0].baseline.level
    with saved_axes(
        out,
        xlabel="attack",
        ylabel=f"team return per agent, change against {BASELINE}",
        title=f"Defences, {found.title}: each defence against {BASELINE} on the same "
        f"episodes (paired {level:.0%} interval)",
        size=(max(7.0, 1.2 * len(x)), 4.5),
    ) as ax:
        ax.axhline(0.0, color="grey", linewidth=0.8)
        for i, (defence, changes) in enumerate(by_defence.items()):
            mean = np.array([c.estimate for c in changes])
            ends = np.array([[c.estimate - c.low, c.high - c.estimate] for c in changes]).T
            spread = np.maximum(ends, 0.0)  # a zero-width interval's ends may miss by a bit
            offset = (i - (len(by_defence) - 1) / 2) * step
            ax.errorbar(x + offset, mean, yerr=spread, fmt="o", capsize=3, label=defence)
        ax.set_xticks(x, [a.label for a in found.attacks], rotation=20, ha="right")
