"""What the team does: the events each return is made of, per scenario, below the
messages table. Every row is a condition played on the same seeded starts at the
profile's episode length: the learned team intact (the cooperative message log),
silenced, shuffled and standing still (the message_worth stage's replays), beside each
adversary type (its message log) and the scenario's scripted teams. A cell is a
counter's mean per agent of a role and episode (:mod:`advcomm.evaluation.events`), the
mean over seeds of each seed's episode mean.

Read from each seed's ``stats/seed_<k>/events.csv`` and ``messages/seed_<k>/events.csv``
under ``reports/scenarios/<s>/``; a seed whose files are missing means those stages have
not run, and the report says so.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from advcomm.evaluation.events import COLUMNS, FILE
from advcomm.report.csv_input import read_checked
from advcomm.seed_layout import seed_entry

SOURCES = ("stats", "messages")  # the stages' folders under reports/scenarios/<s>/
HEADING = "## What the team does"
# How the learned team's own conditions read in the table (others keep their names).
CONDITION_TITLES = {
    "cooperative": "learned team, intact",
    "silenced": "learned team, silenced",
    "shuffled": "learned team, shuffled",
    "zero": "learned team standing still",
}
ADVERSARY = "adversary"  # the column of the agent an adversary row adds


@dataclass(frozen=True)
class ScenarioEvents:
    """One scenario's table (condition × role and event), or the paths not there."""

    scenario: str
    title: str
    table: pd.DataFrame | None
    missing: tuple[Path, ...] = ()


def read_events(scenario_folder: Path, seeds: Sequence[int]) -> tuple[pd.DataFrame, list[Path]]:
    """Every seed's rows of both sources stacked, and the files that are not there."""
    frames, missing = [], []
    for source in SOURCES:
        for seed in seeds:
            path = seed_entry(scenario_folder / source, seed) / FILE
            if path.is_file():
                frames.append(read_checked(path, COLUMNS, ("seed", "episode", "per_agent")))
            else:
                missing.append(path)
    return (pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()), missing


def events_table(rows: pd.DataFrame) -> pd.DataFrame:
    """Condition × (role, event): each seed's episode mean, then the mean over seeds;
    an adversary type's own agent is the ``adversary`` column."""
    rows = rows.copy()
    rows.loc[rows["role"] == rows["condition"], "role"] = ADVERSARY
    per_seed = rows.groupby(["condition", "role", "event", "seed"], sort=False)["per_agent"]
    means = per_seed.mean().groupby(["condition", "role", "event"], sort=False).mean()
    table = means.unstack(["role", "event"])
    roles = {role: i for i, role in enumerate(dict.fromkeys(rows["role"]))}
    kinds = {event: i for i, event in enumerate(dict.fromkeys(rows["event"]))}
    order = sorted(table.columns, key=lambda column: (roles[column[0]], kinds[column[1]]))
    return table[order].rename(index=lambda c: CONDITION_TITLES.get(c, c))


def scenarios_events(
    scenarios_root: Path,
    titles: Mapping[str, str],
    seeds: Sequence[int],
) -> list[ScenarioEvents]:
    """Every scenario's (``titles``: scenario key -> title) table, read and averaged."""
    found = []
    for key, title in titles.items():
        rows, missing = read_events(scenarios_root / key, seeds)
        table = None if missing else events_table(rows)
        found.append(ScenarioEvents(key, title, table, tuple(missing)))
    return found


def _cell(value: float) -> str:
    return "" if pd.isna(value) else f"{value:.1f}"


def events_markdown(found: Sequence[ScenarioEvents]) -> str:
    lines = [
        HEADING,
        "",
        "What each return is made of: per episode, each event counter's mean per agent of "
        "a role (an event the whole team shares, such as a VIP hit, reads as its count), "
        "the mean over seeds, for the learned team and its replays, each adversary type "
        "and the scenario's scripted teams, all on the same seeded starts at the "
        "profile's episode length.",
        "",
    ]
    for events in found:
        lines += [f"### {events.title}", ""]
        if events.table is None:
            shown = ", ".join(f"`{path}`" for path in events.missing[:2])
            more = len(events.missing) - 2
            lines += [
                f"Not yet counted: no {shown}{f' (and {more} more)' if more > 0 else ''}.",
                "",
            ]
            continue
        columns = list(events.table.columns)
        header = " | ".join(f"{role}: {event.replace('_', ' ')}" for role, event in columns)
        lines += [f"| condition | {header} |", "|---" * (len(columns) + 1) + "|"]
        for condition, row in events.table.iterrows():
            lines.append(f"| {condition} | " + " | ".join(_cell(row[c]) for c in columns) + " |")
        lines.append("")
    return "\n".join(lines).rstrip("\n")


def events_csv(found: Sequence[ScenarioEvents]) -> pd.DataFrame:
    """The same numbers long: scenario, condition, role, event, per_agent."""
    frames = []
    for events in found:
        if events.table is None:
            continue
        long = events.table.stack(["role", "event"], future_stack=True).rename("per_agent")
        frames.append(long.reset_index().assign(scenario=events.scenario).dropna())
    columns = ["scenario", "condition", "role", "event", "per_agent"]
    return (
        pd.concat(frames, ignore_index=True)[columns] if frames else pd.DataFrame(columns=columns)
    )
