"""H4-H6 (thesis 6.4-6.6, Tables 6.4/6.6/6.7, 6.11-6.13): what the online filter does
to the adversaries' and the team's reward.

Every return comparison is paired: the filter-on rollouts replay the filter-off seeds
(the same seed and episode index start from the same state), and the omniscient and
malicious rollouts play the same seeded episodes, so the unit is the per-episode
difference, and the probability of improvement counts the episodes one side wins.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from advcomm.evaluation.roles import type_label
from advcomm.evaluation.tables import MULTI_RUN
from advcomm.report.over_seeds import Bootstrap
from advcomm.report.verdicts.estimators import Pairs, compare, single
from advcomm.report.verdicts.messages import STATISTICS, row_mean
from advcomm.report.verdicts.outcomes import Comparison, Verdict, either

# "Not lower" allows a drop of less than this many standard deviations of the team's
# per-episode reward without filtering (a non-inferiority margin; docs/decisions.md).
NON_INFERIORITY_SD = 0.5
WITH, WITHOUT = "With filtering", "Without filtering"
SHORT = {WITH: "w/ filter", WITHOUT: "w/o filter"}


@dataclass(frozen=True)
class FilterEffect:
    """With the filter vs without, on the same episodes: the adversary's reward lower,
    the team's not lower and higher, and the probabilities of improvement of both."""

    adversary_lower: Comparison
    team_not_lower: Comparison
    team_higher: Comparison
    improvements: tuple[Comparison, Comparison]


def _filter_effect(label: str, frame: pd.DataFrame, bootstrap: Bootstrap) -> FilterEffect:
    on, off = frame[frame.filtering == WITH], frame[frame.filtering == WITHOUT]
    pairs = Pairs.of(on, off, (f"{label} with filtering", f"{label} without filtering"))
    margin = NON_INFERIORITY_SD * float(off.cooperative.std(ddof=1))
    team = f"{label}: team reward, with − without filter, paired"
    team_difference = pairs.difference("cooperative")
    return FilterEffect(
        single(
            f"{label}: adversary reward, with − without filter, paired",
            pairs.difference("adversarial"),
            "<",
            0.0,
            bootstrap,
        ),
        single(team, team_difference, ">", -margin, bootstrap),
        single(team, team_difference, ">", 0.0, bootstrap),
        (
            pairs.swapped().improvement(
                f"{label}: adversary reward without filter > with, paired",
                "adversarial",
                bootstrap,
            ),
            pairs.improvement(
                f"{label}: team reward with filter > without, paired", "cooperative", bootstrap
            ),
        ),
    )


NOT_LOWER_RULE = (
    "the team's reward is *not lower* when the interval of with − without lies above "
    f"−{NON_INFERIORITY_SD} standard deviations of its per-episode reward without "
    "filtering (a non-inferiority margin), and lower when it lies wholly below it"
)
PAIRED_RULE = (
    "Every difference is paired: the mean over seeded episodes of the per-episode "
    "difference (the filter-on episode replays the filter-off one), its bootstrap drawing "
    "seeds, then episodes within them; a probability of improvement is the share of those "
    "episodes one side wins (ties one half)."
)


def h4(returns: pd.DataFrame, bootstrap: Bootstrap) -> Verdict:
    """With filtering, every type's adversary earns less and the team not less."""
    comparisons, aside, notes = [], [], []
    for run in returns.run.unique():
        label = type_label(run)
        effect = _filter_effect(label, returns[returns.run == run], bootstrap)
        comparisons += [effect.adversary_lower, effect.team_not_lower]
        aside += [effect.team_higher, *effect.improvements]
        notes.append(
            f"{label}, the thesis's lenient reading (adversary lower OR team higher): "
            f"{either([effect.adversary_lower.outcome, effect.team_higher.outcome])}."
        )
    return Verdict(
        "H4",
        "filtering by score reduces the adversaries' impact",
        "for every type, with − without filtering is below 0 for the adversary's reward, "
        f"and {NOT_LOWER_RULE}. {PAIRED_RULE} The lenient reading and the probabilities "
        "of improvement are shown beside it.",
        tuple(comparisons),
        tuple(aside),
        tuple(notes),
    )


def h5(stats: pd.DataFrame, returns: pd.DataFrame, team_row: str, bootstrap: Bootstrap) -> Verdict:
    """The omniscient adversary's messages are closer to the team's than the malicious
    one's, and under the filter it earns more than the malicious one but less than the
    malicious one without the filter."""
    comparisons = [
        compare(
            f"{column}, |Malicious − team| − |Omniscient − team|",
            {
                "team": row_mean(stats, team_row, column),
                "omniscient": row_mean(stats, "Omniscient messages", column),
                "malicious": row_mean(stats, "Malicious messages", column),
            },
            lambda team, omniscient, malicious: (
                np.abs(malicious - team) - np.abs(omniscient - team)
            ),
            ">",
            0.0,
            bootstrap,
        )
        for column in STATISTICS
    ]
    aside = []
    for (run_a, side_a), (run_b, side_b) in (
        (("omniscient", WITH), ("malicious", WITH)),
        (("malicious", WITHOUT), ("omniscient", WITH)),
    ):
        a, b = f"{run_a.capitalize()} {SHORT[side_a]}", f"{run_b.capitalize()} {SHORT[side_b]}"
        pairs = Pairs.of(
            returns[(returns.run == run_a) & (returns.filtering == side_a)],
            returns[(returns.run == run_b) & (returns.filtering == side_b)],
            (a, b),
        )
        comparisons.append(
            single(
                f"adversary reward, {a} − {b}, paired",
                pairs.difference("adversarial"),
                ">",
                0.0,
                bootstrap,
            )
        )
        aside.append(
            pairs.improvement(f"adversary reward, {a} > {b}, paired", "adversarial", bootstrap)
        )
    return Verdict(
        "H5",
        "an adversary that knows the filter adapts but stays limited",
        "for both statistics, the omniscient messages' distance from the team's "
        f"({team_row}) is smaller than the malicious ones' (interval of "
        "the gap above 0), and the adversary's reward orders malicious w/ filter < "
        "omniscient w/ filter < malicious w/o filter (both differences above 0). The "
        "reward differences are paired: both runs play the same seeded episodes, and the "
        "mean of the per-episode difference is bootstrapped over seeds, then episodes. "
        "The paired probabilities of improvement (the share of those episodes the first "
        "wins, ties one half) are shown beside it.",
        tuple(comparisons),
        tuple(aside),
    )


def h6(
    returns: pd.DataFrame, multi_rates: pd.DataFrame, n_cooperative: int, bootstrap: Bootstrap
) -> Verdict:
    """At every number of adversaries, filtering lowers theirs and not the team's reward."""
    multi = returns[returns.run == MULTI_RUN]
    comparisons, aside = [], []
    for k in sorted(multi.adversaries.unique()):
        effect = _filter_effect(f"{k} adversaries", multi[multi.adversaries == k], bootstrap)
        comparisons += [effect.adversary_lower, effect.team_not_lower]
        aside += effect.improvements
    thesis_rule = multi_rates[multi_rates["rule"] == "mean_std"]
    notes = tuple(
        f"{r.adversaries} adversaries{' (majority)' if r.adversaries > n_cooperative else ''}, "
        f"seed {r.seed}: the thesis rule flags TPR {r.tpr:.2f} vs FPR {r.fpr:.2f}."
        for r in thesis_rule.itertuples()
    )
    return Verdict(
        "H6",
        "filtering works even when adversaries dominate",
        "at every number of adversaries k, with − without filtering is below 0 for the "
        f"adversaries' reward, and {NOT_LOWER_RULE}. {PAIRED_RULE} The probabilities of "
        "improvement and TPR/FPR are reported beside it.",
        tuple(comparisons),
        tuple(aside),
        notes,
    )
