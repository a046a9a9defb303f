"""The Defences section of REPORT.md and ``tables/defences.csv``: per scenario a table of
every attack under every defence (:mod:`advcomm.report.defences`) with each defence
against its own adaptive attacker and its worst case, the transfer matrix of adaptive
attackers (:mod:`advcomm.report.adaptive`), which defence recovers most of the oracle's
gain, which has the highest worst case, and what the ablation ensemble's guarantee
needs."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from advcomm.params import DefencesParams
from advcomm.report.adaptive import Transfer, adaptive_row, transfers
from advcomm.report.defences import (
    BASELINE,
    CEILING,
    NO_ATTACK,
    NOTHING_ABOVE_BASELINE,
    NOTHING_TO_RECOVER,
    Attack,
    Defended,
    ScenarioDefences,
    WorstCase,
    best_worst_case,
    gains,
)
from advcomm.report.defences_figure import figure_name
from advcomm.report.over_seeds import Bootstrap
from advcomm.report.verdicts.outcomes import Comparison

HEADING = "## Defences"
ENSEMBLE = "ablation_ensemble"  # the defence whose guarantee the multi-adversary rows test
MARK = "†"  # beside a multi-adversary row, pointing to the ensemble's guarantee
# name in tables/defences.csv -> the Defended field it holds
COMPARISONS = {
    "team": "team",
    "change": "change",
    "p_improvement": "improvement",
    "adversary_change": "adversary",
    "oracle_share": "share",
}


def _names(name: str) -> tuple[str, str, str]:
    """A value's columns in tables/defences.csv: it and its interval's ends."""
    return name, f"{name}_low", f"{name}_high"


COUNTS = ("adversaries", "n_seeds", "episodes_per_seed")
TABLE_COLUMNS = (
    "scenario",
    "attack",
    "adversaries",
    "defence",
    "ran",
    "n_seeds",
    "episodes_per_seed",
    *_names("team_none"),
    *(column for name in COMPARISONS for column in _names(name)),
    "worst_case",  # this row is the defence's lowest team return over the attacks
    "adaptive",  # this row's attacker was trained against this row's defence
    # on an adaptive row: the team's return against it less that against its start
    *_names("adaptation"),
    "level",
)


def _number(value: float, signed: bool = False) -> str:
    return f"{value:{'+' if signed else ''}.3g}".replace("-", "−")


def _interval(c: Comparison, signed: bool = False) -> str:
    ends = f"{_number(c.low, signed)}, {_number(c.high, signed)}"
    return f"{_number(c.estimate, signed)} [{ends}]"


def _pct(value: float) -> str:
    return f"{value:.0%}".replace("-", "−")


def _percent(c: Comparison) -> str:
    return f"{_pct(c.estimate)} [{_pct(c.low)}, {_pct(c.high)}]"


def cell(d: Defended) -> str:
    """One defence on one attack: its team return and change, P(improvement), the
    adversary's change and the share of the oracle's gain, one per line."""
    lines = [
        f"{_number(d.team.estimate)}: {_interval(d.change, signed=True)}",
        f"P {_interval(d.improvement)}",
    ]
    if d.adversary is not None:
        lines.append(f"adversary {_interval(d.adversary, signed=True)}")
    if d.share is not None:
        lines.append(f"{_percent(d.share)} of {CEILING}")
    return "<br>".join(lines)


def ensemble_ran(found: ScenarioDefences) -> bool:
    return any(d.defence == ENSEMBLE for a in found.attacks for d in a.defended)


def row_label(attack: Attack, marked: bool) -> str:
    if attack.attack == NO_ATTACK:
        return f"{attack.label} (price of robustness)"
    return f"{attack.label} {MARK}" if marked and attack.adversaries > 1 else attack.label


def _episodes(attack: Attack) -> str:
    low, high = attack.episodes
    return f"{attack.n_seeds} × {low if low == high else f'{low}–{high}'}"


def table_lines(found: ScenarioDefences) -> list[str]:
    """Rows: attacks; columns: N (seeds × episodes), no defence, then each defence."""
    names = [d.defence for d in found.attacks[0].defended]
    marked = ensemble_ran(found)
    lines = [
        f"| attack | N | {BASELINE} | {' | '.join(names)} |",
        "|---|---|---|" + "---|" * len(names),
    ]
    for a in found.attacks:
        cells = [row_label(a, marked), _episodes(a), _interval(a.baseline)]
        cells += [cell(d) for d in a.defended]
        lines.append(f"| {' | '.join(cells)} |")
    adaptive = adaptive_row(found)
    if any(d is not None for d in adaptive):
        own = [ADAPTIVE_NONE if d is None else cell(d) for d in adaptive]
        lines.append(f"| {ADAPTIVE} | | {ADAPTIVE_NONE} | {' | '.join(own)} |")
    if found.adaptations:
        bought = {a.defence: _interval(a.change, signed=True) for a in found.adaptations}
        cells = [bought.get(name, ADAPTIVE_NONE) for name in names]
        lines.append(f"| {ADAPTATION} | | {ADAPTIVE_NONE} | {' | '.join(cells)} |")
    if found.worst:
        lines.append(f"| {WORST_CASE} | | {' | '.join(worst_cell(c) for c in found.worst)} |")
    return lines


ADAPTIVE = "adaptive (against the attacker trained against the column's defence)"
ADAPTIVE_NONE = "—"  # a column without an adaptive attacker (none, the oracle)
ADAPTATION = (
    "adaptation (the team's return against the adaptive attacker − against the malicious "
    "agent it was trained from, under the column's defence, paired)"
)


def return_and_change(team: Comparison, change: Comparison | None) -> str:
    """The team's return with its interval under none (``change`` None), else the return
    and its paired change against none with the change's interval."""
    if change is None:
        return _interval(team)
    return f"{_number(team.estimate)}: {_interval(change, signed=True)}"


def transfer_cell(t: Transfer) -> str:
    text = return_and_change(t.team, t.change)
    return f"**{text}**" if t.own else text


def transfer_lines(found: ScenarioDefences) -> list[str]:
    """The transfer matrix as a markdown table (empty: no adaptive attacker ran)."""
    cells = transfers(found)
    if not cells:
        return []
    deployed = list(dict.fromkeys(t.deployed for t in cells))
    lines = [
        f"Transfer, {found.title}: the team's return per agent where each attacker trained "
        f"against a defence (rows) meets each defence (columns), then its paired change "
        f"against `{BASELINE}`; in bold, the defence it was trained against.",
        "",
        f"| trained against (attack) | {' | '.join(deployed)} |",
        "|---|" + "---|" * len(deployed),
    ]
    for trained_against in dict.fromkeys(t.trained_against for t in cells):
        row = [t for t in cells if t.trained_against == trained_against]
        label = f"{trained_against} ({row[0].attack.attack})"
        lines.append(f"| {label} | {' | '.join(transfer_cell(t) for t in row)} |")
    return lines


WORST_CASE = "worst case"


def worst_cell(case: WorstCase) -> str:
    """A defence's lowest team return over the attacks, under which attack, and its
    paired change against none there."""
    return f"{return_and_change(case.team, case.change)}<br>under {case.attack.label}"


def worst_line(found: ScenarioDefences) -> str | None:
    """Which deployable defence has the highest worst case (None: no attack ran)."""
    best = best_worst_case(found.worst)
    if best is None:
        return None
    where = f"{found.title}, {WORST_CASE} over the attacks"
    under = f"{_interval(best.team)} under {best.attack.label}"
    if best.defence == BASELINE:
        return f"{where}: {NOTHING_ABOVE_BASELINE}, {under}."
    return f"{where}: {best.defence} has the highest, {under}."


def best_line(title: str, attack: Attack) -> str | None:
    """Which defence other than the oracle recovers most of its gain on ``attack`` (or
    that the oracle's gain is not clear of 0); None without an oracle or another defence."""
    oracle = attack.oracle
    if oracle is None:
        return None
    where = f"{title}, {attack.label}"
    if not gains(oracle.change):
        change = _interval(oracle.change, signed=True)
        return f"{where}: {NOTHING_TO_RECOVER.format(interval=change)}."
    others = [d for d in attack.defended if d.share is not None]
    if not others:
        return None
    best = max(others, key=lambda d: d.share.estimate)
    share = best.share
    recovers = f"recovers {_pct(share.estimate)} of the {CEILING}'s gain"
    return f"{where}: {best.defence} {recovers} [{_pct(share.low)}, {_pct(share.high)}]."


def ensemble_note(params: DefencesParams) -> str:
    ensemble = params.ablation_ensemble
    return (
        f"{MARK} {ENSEMBLE}: each agent acts on k = {ensemble.k} of the messages it hears, "
        f"deployed as the coordinate-wise median of its actions over {ensemble.samples} "
        "subsets; its guarantee needs most subsets to hold no adversary's message (with C "
        "adversaries among the N agents one hears, C(N−C, k)/C(N, k) of them do), which "
        "more adversaries make less likely."
    )


def scenario_markdown(found: ScenarioDefences, params: DefencesParams) -> list[str]:
    lines = [f"### {found.title}", ""]
    if not found.attacks:
        return [*lines, f"Defences were not run for {found.title}: no `{found.folder}`.", ""]
    lines += [*table_lines(found), ""]
    transfer = transfer_lines(found)
    if transfer:
        lines += [*transfer, ""]
    if ensemble_ran(found) and any(a.adversaries > 1 for a in found.attacks):
        lines += [ensemble_note(params), ""]
    if found.attacks[0].oracle is None:
        lines += [f"No {CEILING} ran: no ceiling to measure the defences' recovery against.", ""]
    attacked = [best_line(found.title, a) for a in found.attacks if a.adversaries > 0]
    attacked.append(worst_line(found))
    lines += [f"- {line}" for line in attacked if line is not None]
    return [*lines, "", f"![Defences, {found.title}](figures/{figure_name(found.scenario)})", ""]


def defences_markdown(
    found: Sequence[ScenarioDefences], params: DefencesParams, bootstrap: Bootstrap
) -> str:
    """The section REPORT.md shows after the learning summary."""
    lines = [
        HEADING,
        "",
        "Each defence meets every attack on the same seeded evaluation episodes as no "
        f"defence (`{BASELINE}`). N: seeds × episodes per seed. The `{BASELINE}` column is "
        "the team's return per agent; each defence's cell gives its return, then its "
        f"change (the defence − {BASELINE} on the same episode), P: the share of paired "
        "episodes the defence wins (ties one half, averaged over seeds), the adversary's "
        f"change, and the share of the {CEILING}'s gain it recovers (per resample, its mean "
        f"change over the {CEILING}'s; only where the {CEILING} gains). Each value has its "
        f"{bootstrap.level:.0%} bootstrap interval (seeds, then episodes within them). With "
        "no adversary, a defence's change is its price of robustness.",
        "",
    ]
    for scenario in found:
        lines += scenario_markdown(scenario, params)
    return "\n".join(lines).rstrip("\n")


def _columns(name: str, c: Comparison | None) -> dict[str, float]:
    values = (np.nan,) * 3 if c is None else (c.estimate, c.low, c.high)
    return dict(zip(_names(name), values, strict=True))


def attack_rows(
    scenario: str,
    a: Attack,
    worst: frozenset[tuple[str, str, int]],
    adaptive: Mapping[str, str],
    adaptations: Mapping[str, Comparison],
) -> list[dict]:
    """One row per defence other than none, beside the team's return under none;
    ``worst``: the (defence, attack, adversaries) of each defence's worst case;
    ``adaptive``: defence -> the attack trained against it; ``adaptations``: defence ->
    what that attacker's training bought it (:class:`Adaptation`)."""
    rows = []
    for d in a.defended:
        row = {
            "scenario": scenario,
            "attack": a.attack,
            "adversaries": a.adversaries,
            "defence": d.defence,
            "ran": True,
            "n_seeds": a.n_seeds,
            "episodes_per_seed": a.episodes[0],
            **_columns("team_none", a.baseline),
        }
        for name, field in COMPARISONS.items():
            row |= _columns(name, getattr(d, field))
        row["worst_case"] = (d.defence, a.attack, a.adversaries) in worst
        row["adaptive"] = adaptive.get(d.defence) == a.attack and a.adversaries == 1
        row |= _columns("adaptation", adaptations.get(d.defence) if row["adaptive"] else None)
        rows.append({**row, "level": d.change.level})
    return rows


def defences_table(found: Sequence[ScenarioDefences]) -> pd.DataFrame:
    """The same numbers, one row per scenario, attack, adversaries and defence; a scenario
    the stage has not run for is one row with ``ran`` false."""
    rows = []
    for scenario in found:
        if not scenario.attacks:
            rows.append({"scenario": scenario.scenario, "ran": False})
        worst = frozenset(
            (c.defence, c.attack.attack, c.attack.adversaries) for c in scenario.worst
        )
        adaptations = {a.defence: a.change for a in scenario.adaptations}
        for a in scenario.attacks:
            rows += attack_rows(scenario.scenario, a, worst, scenario.adaptive, adaptations)
    table = pd.DataFrame(rows, columns=list(TABLE_COLUMNS))
    return table.astype(dict.fromkeys(COUNTS, "Int64"))  # a not-run row leaves them blank
