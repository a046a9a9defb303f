"""Per hypothesis, the comparison the thesis makes, computed from our numbers.

Each verdict states its rule and the numbers it used, so a reader can check it and a
changed number changes the verdict (tested).
"""

from __future__ import annotations

from dataclasses import dataclass

import pandas as pd

TYPE_ROWS = {"Self-interested", "Disruptive", "Malicious"}
# Below this agent-level AUC a detector is called no better than a weak guess.
SEPARATION_AUC = 0.7


@dataclass(frozen=True)
class Verdict:
    hypothesis: str
    claim: str
    supported: bool
    evidence: str

    def markdown(self) -> str:
        mark = "supported" if self.supported else "not supported"
        return f"- **{self.hypothesis}** ({self.claim}): **{mark}**. {self.evidence}"


def _value(table: pd.DataFrame, row: str, column: str) -> float:
    hit = table[(table.row == row) & (table.column == column)]
    if hit.empty:
        raise KeyError(f"no cell ({row!r}, {column!r}) in table {table.table.iloc[0]}")
    return float(hit["mean"].iloc[0])


def h1(stats: pd.DataFrame, cooperative_rows: list[str]) -> Verdict:
    """Faulty messages: lower autocorrelation and higher entropy than every team row."""
    faulty_ac = _value(stats, "Faulty messages", "Auto-correlation")
    faulty_en = _value(stats, "Faulty messages", "Entropy")
    team = [
        (_value(stats, r, "Auto-correlation"), _value(stats, r, "Entropy"))
        for r in cooperative_rows
    ]
    ok = all(faulty_ac < ac and faulty_en > en for ac, en in team)
    shown = ", ".join(
        f"{r}: {ac:.3f} / {en:.3f}" for r, (ac, en) in zip(cooperative_rows, team, strict=True)
    )
    return Verdict(
        "H1",
        "faulty messages are not temporally coherent",
        ok,
        f"Autocorrelation / entropy: faulty {faulty_ac:.3f} / {faulty_en:.3f}; {shown}.",
    )


def h2(stats: pd.DataFrame, faulty: pd.DataFrame, cooperative_row: str) -> Verdict:
    """Each other type's autocorrelation differs from the team's, but less than faulty's."""
    team = _value(stats, cooperative_row, "Auto-correlation")
    faulty_gap = abs(_value(faulty, "Faulty messages", "Auto-correlation") - team)
    gaps = {
        r.removesuffix(" messages"): abs(_value(stats, r, "Auto-correlation") - team)
        for r in stats.row.unique()
        if r.removesuffix(" messages") in TYPE_ROWS
    }
    ok = bool(gaps) and all(0 < gap < faulty_gap for gap in gaps.values())
    shown = ", ".join(f"{t} {g:.3f}" for t, g in gaps.items())
    return Verdict(
        "H2",
        "other non-cooperative messages are coherent but measurably different",
        ok,
        f"|autocorrelation − team's| = {shown}; faulty {faulty_gap:.3f}.",
    )


def h3(rates: pd.DataFrame) -> Verdict:
    """The temporal detector separates every type's adversary: AUC >= 0.7, TPR > FPR."""
    main = rates[(rates.detector == "temporal") & (rates["rule"] == "mean_std")]
    ok = bool(len(main)) and bool(((main.auc >= SEPARATION_AUC) & (main.tpr > main.fpr)).all())
    shown = ", ".join(
        f"{r.agent_type} AUC {r.auc:.2f} (TPR {r.tpr:.2f}, FPR {r.fpr:.2f})"
        for r in main.itertuples()
    )
    spatial = rates[(rates.detector == "spatial_w1") & (rates["rule"] == "mean_std")]
    ablation = ", ".join(f"{r.agent_type} {r.auc:.2f}" for r in spatial.itertuples())
    return Verdict(
        "H3",
        "temporal-graph anomaly scores separate adversaries",
        ok,
        f"{shown}. Spatial-only (W=1) AUC: {ablation}.",
    )


def h4(filtering: pd.DataFrame) -> Verdict:
    """Filtering lowers every adversary's reward or raises the team's."""
    details, ok = [], True
    for row in filtering.row.unique():
        adv_on = _value(filtering, row, "Adversarial reward / With filtering")
        adv_off = _value(filtering, row, "Adversarial reward / Without filtering")
        coop_on = _value(filtering, row, "Cooperative reward / With filtering")
        coop_off = _value(filtering, row, "Cooperative reward / Without filtering")
        helped = adv_on < adv_off or coop_on > coop_off
        ok &= helped
        details.append(
            f"{row}: adversary {adv_off:.2f}→{adv_on:.2f}, team {coop_off:.2f}→{coop_on:.2f}"
        )
    return Verdict(
        "H4", "filtering by score reduces the adversaries' impact", ok, "; ".join(details) + "."
    )


def h5(omniscient: pd.DataFrame) -> Verdict:
    """The omniscient adversary beats the malicious one under the filter, not without it."""
    omni = _value(omniscient, "Omniscient w/ filtering", "Adversarial reward")
    mal_on = _value(omniscient, "Malicious w/ filtering", "Adversarial reward")
    mal_off = _value(omniscient, "Malicious w/o filtering", "Adversarial reward")
    ok = mal_on < omni < mal_off
    return Verdict(
        "H5",
        "an adversary that knows the filter adapts but stays limited",
        ok,
        f"Adversarial reward: omniscient w/ filter {omni:.2f}, malicious w/ filter "
        f"{mal_on:.2f}, malicious w/o filter {mal_off:.2f}.",
    )


def h6(multi_rates: pd.DataFrame, n_cooperative: int) -> Verdict:
    """The thesis rule still detects (TPR > FPR) at every number of adversaries."""
    thesis_rule = multi_rates[multi_rates["rule"] == "mean_std"]
    ok = bool(len(thesis_rule)) and bool((thesis_rule.tpr > thesis_rule.fpr).all())
    shown = ", ".join(
        f"{r.adversaries} adversaries{' (majority)' if r.adversaries > n_cooperative else ''}: "
        f"TPR {r.tpr:.2f} vs FPR {r.fpr:.2f}"
        for r in thesis_rule.itertuples()
    )
    return Verdict("H6", "filtering works even when adversaries dominate", ok, shown + ".")
