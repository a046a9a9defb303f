"""The run's headline numbers, one JSON for ``dvc metrics show`` and the MLflow parent
run: per scenario, what a reader looks for first (the team's return, what silencing costs
it, how many verdicts agree with the thesis, how many seeds of each learner type rose,
what each defence gains over none), about fifteen values each, so two runs' headlines fit
one terminal side by side (``dvc metrics diff``, ``dvc exp show``)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from advcomm.report.defences import BASELINE, NO_ATTACK, ScenarioDefences
from advcomm.report.document import agreement_counts
from advcomm.report.message_worth import MEETS, MessageWorth
from advcomm.report.verdicts import Learning


def _rounded(value: float) -> float | None:
    """Four significant digits; None (JSON null) where there is no number, such as the
    share of a return of 0, so the file stays strict JSON."""
    return None if not np.isfinite(value) else float(f"{value:.4g}")


def messages_headline(worth: MessageWorth) -> dict[str, Any]:
    """The team's return per agent and what silencing every message costs it (shares of
    the return and of its advantage over zero actions, negative for a loss)."""
    silenced = next((r for r in worth.replays if r.delivery == "silenced"), None)
    if silenced is None:
        return {}
    return {
        "team_return": _rounded(silenced.intact),
        "silenced_share_of_return": _rounded(silenced.share.estimate),
        "silenced_share_of_advantage": _rounded(silenced.advantage_share.estimate),
        "needs_its_messages": worth.premise == MEETS,
    }


def learning_headline(results: Sequence[Learning]) -> dict[str, int]:
    """Per learner type, how many seeds' curves rose by the report's test."""
    rose: dict[str, int] = {}
    for result in results:
        rose[result.agent_type] = rose.get(result.agent_type, 0) + (result.outcome == "rose")
    return rose


def defences_headline(found: ScenarioDefences) -> dict[str, float | None]:
    """Per defence, its mean paired change of the team's return against none over every
    attack (the team alone left out: that row is the price of robustness, no attack)."""
    changes: dict[str, list[float]] = {}
    for attack in found.attacks:
        if attack.attack == NO_ATTACK:
            continue
        for defended in attack.defended:
            if defended.defence != BASELINE:
                changes.setdefault(defended.defence, []).append(defended.change.estimate)
    return {defence: _rounded(float(np.mean(values))) for defence, values in changes.items()}


def headline(
    worth: Sequence[MessageWorth],
    agreement: pd.DataFrame,
    learning: Mapping[str, Sequence[Learning]],
    defences: Sequence[ScenarioDefences],
) -> dict[str, dict[str, Any]]:
    """Every scenario's headline, keyed by scenario."""
    out: dict[str, dict[str, Any]] = {}
    by_scenario = {found.scenario: found for found in defences}
    for found in worth:
        key = found.scenario
        agreeing, compared = agreement_counts(agreement[agreement.scenario == key])
        entry: dict[str, Any] = {
            **messages_headline(found),
            "verdicts_agree": agreeing,
            "verdicts_compared": compared,
            "seeds_rose": learning_headline(learning.get(key, ())),
        }
        gains = defences_headline(by_scenario[key]) if key in by_scenario else {}
        if gains:
            entry["defence_gain_over_none"] = gains
        out[key] = entry
    return out
