"""Which of our tables and figures is which thesis Table or Figure 6.N.

The only place the thesis's numbering lives, read only by the report (and
``make table-6.N``): the stages write named tables per scenario under
``reports/scenarios/<scenario>/`` (:data:`KINDS`), and every scenario gets every kind. A
scenario the thesis has no table for gets its tables under ids ``<scenario>-<kind>``,
their thesis columns marked "not in the thesis".
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass


@dataclass(frozen=True)
class Kind:
    """A table every scenario gets: its file under ``reports/scenarios/<s>/`` and the DVC
    stage that writes it."""

    folder: str
    file: str
    stage: str
    title: str


KINDS: dict[str, Kind] = {
    "statistics": Kind("stats", "statistics.csv", "stats", "message auto-correlation and entropy"),
    "scores": Kind("detection", "scores.csv", "detection_tables", "anomaly score of each agent"),
    "filtering": Kind(
        "detection", "filtering.csv", "detection_tables", "rewards with and without filtering"
    ),
    "omniscient": Kind(
        "adversaries", "omniscient.csv", "adversary_tables", "omniscient against malicious"
    ),
    "multi_adversary": Kind(
        "adversaries", "multi_adversary.csv", "adversary_tables", "rewards with k adversaries"
    ),
}


@dataclass(frozen=True)
class TableId:
    """One table of the report: a scenario's kind, cut to some agent types (statistics)."""

    scenario: str
    kind: str
    types: tuple[str, ...] | None = None  # statistics: the types beside the team rows (all)

    @property
    def source(self) -> Kind:
        return KINDS[self.kind]

    @property
    def stage(self) -> str:
        return f"{self.source.stage}@{self.scenario}"


THESIS_TABLES: dict[str, TableId] = {
    "6.1": TableId("discovery", "statistics", ("faulty",)),
    "6.2": TableId("discovery", "statistics", ("self_interested", "disruptive", "malicious")),
    "6.3": TableId("discovery", "scores"),
    "6.4": TableId("discovery", "filtering"),
    "6.5": TableId("discovery", "statistics", ("malicious", "omniscient")),
    "6.6": TableId("discovery", "omniscient"),
    "6.7": TableId("discovery", "multi_adversary"),
    "6.8": TableId("vip", "statistics", ("faulty",)),
    "6.9": TableId("vip", "statistics", ("self_interested", "disruptive", "malicious")),
    "6.10": TableId("vip", "scores"),
    "6.11": TableId("vip", "filtering"),
    "6.12": TableId("vip", "omniscient"),
    "6.13": TableId("vip", "multi_adversary"),
}


@dataclass(frozen=True)
class FigureId:
    """Training curves of one scenario: the cooperative team's, or the team's beside each
    listed adversary type's."""

    scenario: str
    curves: tuple[str, ...]
    title: str


THESIS_FIGURES: dict[str, FigureId] = {
    "6.1": FigureId("discovery", ("cooperative",), "Cooperative reward per iteration"),
    "6.2": FigureId("discovery", ("faulty",), "Cooperative vs faulty agent reward"),
    "6.3": FigureId(
        "discovery",
        ("self_interested", "disruptive", "malicious"),
        "Cooperative vs adversary reward by type",
    ),
    "6.4": FigureId("vip", ("cooperative",), "Cooperative reward per iteration"),
    "6.5": FigureId("vip", ("faulty",), "Cooperative vs faulty agent reward"),
}


# hypothesis -> the thesis tables that test it
HYPOTHESES = {
    "H1": "6.1 (Discovery) and 6.8 (VIP)",
    "H2": "6.2 and 6.9",
    "H3": "6.3 and 6.10 (and detection_rates.csv)",
    "H4": "6.4 and 6.11",
    "H5": "6.5, 6.6 and 6.12",
    "H6": "6.7 and 6.13 (and multi_adversary_rates.csv)",
}


def report_tables(scenarios: Iterable[str]) -> dict[str, TableId]:
    """Every table of a run on ``scenarios``: the thesis's of those it has, then every kind
    of each scenario the thesis lacks."""
    scenarios = list(scenarios)
    tables = {n: t for n, t in THESIS_TABLES.items() if t.scenario in scenarios}
    in_thesis = {t.scenario for t in THESIS_TABLES.values()}
    for scenario in scenarios:
        if scenario not in in_thesis:
            tables |= {f"{scenario}-{kind}": TableId(scenario, kind) for kind in KINDS}
    return tables


def report_figures(scenarios: Iterable[str], adversary_types: Iterable[str]) -> dict[str, FigureId]:
    """The thesis's figures of ``scenarios``, then, for each scenario the thesis lacks, one
    of the team's curve beside every adversary type's."""
    scenarios = list(scenarios)
    figures = {n: f for n, f in THESIS_FIGURES.items() if f.scenario in scenarios}
    in_thesis = {f.scenario for f in THESIS_FIGURES.values()}
    for scenario in scenarios:
        if scenario not in in_thesis:
            figures[f"{scenario}-curves"] = FigureId(
                scenario, tuple(adversary_types), "Cooperative vs adversary reward by type"
            )
    return figures


def in_thesis(table: str) -> bool:
    return table in THESIS_TABLES
