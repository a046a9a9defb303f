"""Adaptive attacks in the Defences section: each defence against the attacker trained
against it (the table's ``adaptive`` row) and every such attacker against every defence
(the transfer matrix, ``tables/adaptive_transfer.csv``; its markdown is
:func:`advcomm.report.defences_text.transfer_lines`), which shows whether an attacker
tuned to one defence breaks the others. Both read the defences stage's attack rows: an
adaptive attacker is one more attack that every defence meets on the same episodes."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from advcomm.report.defences import BASELINE, Attack, Defended, ScenarioDefences
from advcomm.report.verdicts.outcomes import Comparison

FILE = "adaptive_transfer.csv"  # under reports/tables/


@dataclass(frozen=True)
class Transfer:
    """The team's return where ``deployed`` meets the attacker trained against
    ``trained_against``, and its paired change against none (None for none itself)."""

    trained_against: str
    attack: Attack
    deployed: str
    team: Comparison
    change: Comparison | None

    @property
    def own(self) -> bool:
        """The defence against its own adaptive attacker: the ``adaptive`` row's cell."""
        return self.deployed == self.trained_against


def adaptive_attack_rows(found: ScenarioDefences) -> dict[str, Attack]:
    """Defence -> the report row of the attacker trained against it, where it ran."""
    rows = {(a.attack, a.adversaries): a for a in found.attacks}
    return {
        defence: rows[(name, 1)] for defence, name in found.adaptive.items() if (name, 1) in rows
    }


def adaptive_row(found: ScenarioDefences) -> list[Defended | None]:
    """Per defence column (none excluded), the defence against its own adaptive attacker;
    None where it has none (the oracle) or it did not run."""
    own = adaptive_attack_rows(found)
    if not found.attacks:
        return []
    columns = [d.defence for d in found.attacks[0].defended]
    return [
        next(d for d in own[c].defended if d.defence == c) if c in own else None for c in columns
    ]


def transfers(found: ScenarioDefences) -> list[Transfer]:
    """Every adaptive attacker (rows, in ``defences.run`` order) under none and every
    defence (columns)."""
    found_rows = []
    for trained_against, attack in adaptive_attack_rows(found).items():
        found_rows.append(Transfer(trained_against, attack, BASELINE, attack.baseline, None))
        found_rows += [
            Transfer(trained_against, attack, d.defence, d.team, d.change) for d in attack.defended
        ]
    return found_rows


COLUMNS = (
    "scenario",
    "trained_against",
    "attack",
    "deployed",
    "own",
    "n_seeds",
    "team",
    "team_low",
    "team_high",
    "change",
    "change_low",
    "change_high",
    "level",
)


def _ends(name: str, c: Comparison | None) -> dict[str, float]:
    values = (np.nan,) * 3 if c is None else (c.estimate, c.low, c.high)
    return dict(zip((name, f"{name}_low", f"{name}_high"), values, strict=True))


def transfer_table(found: Sequence[ScenarioDefences]) -> pd.DataFrame:
    """``tables/adaptive_transfer.csv``: one row per scenario, adaptive attacker and
    deployed defence."""
    rows = [
        {
            "scenario": scenario.scenario,
            "trained_against": t.trained_against,
            "attack": t.attack.attack,
            "deployed": t.deployed,
            "own": t.own,
            "n_seeds": t.attack.n_seeds,
            **_ends("team", t.team),
            **_ends("change", t.change),
            "level": t.team.level,
        }
        for scenario in found
        for t in transfers(scenario)
    ]
    return pd.DataFrame(rows, columns=list(COLUMNS))
