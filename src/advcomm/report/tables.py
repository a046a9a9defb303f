"""Our table CSVs in the long format of ``reference/thesis_tables.csv``, side by side.

Each table id names a scenario's table kind (:mod:`advcomm.report.thesis_numbering`); the
statistics table (wide: one row per message type) is cut to the id's types beside the team
rows and reshaped to the thesis's two columns. The stages write one table per seed; a
cell of ours is the mean over seeds of the per-seed value, with its IQM, its 95%
bootstrap interval over seeds and N (:mod:`advcomm.report.over_seeds`). The reward
tables' team total is a column of ours the thesis lacks, after the thesis's columns.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import pandas as pd

from advcomm.evaluation.tables import TEAM_TOTAL
from advcomm.report.over_seeds import Bootstrap, over_seeds
from advcomm.report.thesis_numbering import TableId
from advcomm.seed_layout import seed_entry

STAT_COLUMNS = {"autocorrelation": "Auto-correlation", "entropy": "Entropy"}
NOT_IN_THESIS = "not in the thesis"
AGGREGATES = (
    "*Cooperative reward* is per agent: each cooperative agent's episode return, averaged "
    "over the team, the reading the thesis's numbers stand beside; *Cooperative reward "
    "(team total)* is the sum of those returns over the team, ours only (the thesis's "
    'tables do not say which they show; its Figure 6.3 caption says "total cooperative '
    'reward").'
)


OURS = ["mean", "iqm", "low", "high", "n_seeds", "std"]


def table_path(scenarios_root: Path, table: TableId, seed: int) -> Path:
    folder = scenarios_root / table.scenario / table.source.folder
    return seed_entry(folder, seed) / table.source.file


def load_seed(scenarios_root: Path, name: str, table: TableId, seed: int) -> pd.DataFrame:
    """One seed's values of ``table`` as ``table, row, column, mean, std``."""
    frame = pd.read_csv(table_path(scenarios_root, table, seed))
    if table.kind != "statistics":
        return frame.assign(table=name)[["table", "row", "column", "mean", "std"]]
    shown = frame  # every row, unless the thesis's table shows only some types
    if table.types is not None:
        shown = frame[(frame.agent_type == "cooperative") | frame.agent_type.isin(table.types)]
    rows = [
        (name, record["row"], label, record[f"{stat}_mean"], record[f"{stat}_std"])
        for record in shown.to_dict(orient="records")
        for stat, label in STAT_COLUMNS.items()
    ]
    return pd.DataFrame(rows, columns=["table", "row", "column", "mean", "std"])


def per_seed(scenarios_root: Path, name: str, table: TableId, seeds: Sequence[int]) -> pd.DataFrame:
    """Every seed's values of ``table``: ``table, seed, row, column, mean, std``."""
    frames = [load_seed(scenarios_root, name, table, s).assign(seed=s) for s in seeds]
    return pd.concat(frames, ignore_index=True)[["table", "seed", "row", "column", "mean", "std"]]


def load_ours(seeds_frame: pd.DataFrame, bootstrap: Bootstrap) -> pd.DataFrame:
    """A cell per (row, column): the per-seed means' mean, IQM, interval and N, and the
    mean within-seed std (the spread the thesis's ± describes)."""
    rows = []
    for (row, column), cells in seeds_frame.groupby(["row", "column"], sort=False):
        summary = over_seeds(cells["mean"].to_numpy(float), bootstrap)
        rows.append(
            (
                row,
                column,
                summary.mean,
                summary.iqm,
                summary.low,
                summary.high,
                summary.n,
                float(cells["std"].mean()),
            )
        )
    return pd.DataFrame(rows, columns=["row", "column", *OURS])


def load_reference(path: Path) -> pd.DataFrame:
    return pd.read_csv(path, dtype={"table": str})


def side_by_side(ours: pd.DataFrame, reference: pd.DataFrame, table: str) -> pd.DataFrame:
    """One line per (row, column): ours and the thesis's mean and std, in thesis order;
    cells the thesis lacks (ours only) come last."""
    thesis = reference[reference.table == table][["row", "column", "mean", "std"]]
    thesis = thesis.assign(order=range(len(thesis)))
    thesis = thesis.rename(columns={"mean": "mean_thesis", "std": "std_thesis"})
    ours = ours[["row", "column", *OURS]].rename(columns={c: f"{c}_ours" for c in OURS})
    ours = ours.rename(columns={"n_seeds_ours": "n_seeds"})
    ours = ours.assign(order_ours=lambda f: len(thesis) + f.index)
    merged = thesis.merge(ours, on=["row", "column"], how="outer")
    merged["order"] = merged["order"].fillna(merged["order_ours"])
    merged = merged.sort_values("order", kind="stable")
    merged["n_seeds"] = merged["n_seeds"].astype("Int64")  # blank where we have no cell
    columns = [f"{c}_ours" if c != "n_seeds" else c for c in OURS]
    return merged[["row", "column", *columns, "mean_thesis", "std_thesis"]]


def thesis_cell(mean: float, std: float, missing: str = "—") -> str:
    return missing if pd.isna(mean) else f"{mean:.4g} ± {std:.3g}"


def our_cell(record: pd.Series) -> str:
    """``mean [low, high] (N)``: the mean over N seeds and its 95% interval."""
    if pd.isna(record["mean_ours"]):
        return "—"
    low, high = record["low_ours"], record["high_ours"]
    return f"{record['mean_ours']:.4g} [{low:.4g}, {high:.4g}] ({int(record['n_seeds'])})"


def to_markdown(frame: pd.DataFrame, table: str, title: str = "", in_thesis: bool = True) -> str:
    """Markdown with one column pair per column: ours, then the thesis's, marked "not in
    the thesis" for a table or a column (the reward tables' team total) the thesis does
    not have; a reward table says which aggregate each cooperative column is."""
    columns = list(dict.fromkeys(frame["column"]))
    theirs = set(frame.loc[frame["mean_thesis"].notna(), "column"]) if in_thesis else set()
    absent = {c: "—" if c in theirs else NOT_IN_THESIS for c in columns}
    header = ["", *[part for c in columns for part in (f"{c} — ours", f"{c} — thesis")]]
    legend = (
        "Ours: mean over seeds [95% bootstrap interval over seeds] (N seeds); "
        "the thesis's: mean ± std."
    )
    if any(c.startswith(TEAM_TOTAL) for c in columns):
        legend += " " + AGGREGATES
    lines = [
        f"**Table {table}**{' — ' + title if title else ''}"
        + ("" if in_thesis else f" ({NOT_IN_THESIS})"),
        "",
        "| " + " | ".join(header) + " |",
        "|" + "---|" * len(header),
    ]
    footer = ["", legend]
    for row, group in frame.groupby("row", sort=False):
        by_column = group.set_index("column")
        values = []
        for column in columns:
            if column in by_column.index:
                record = by_column.loc[column]
                values += [
                    our_cell(record),
                    thesis_cell(record["mean_thesis"], record["std_thesis"], absent[column]),
                ]
            else:
                values += ["—", absent[column]]
        lines.append("| " + " | ".join([str(row), *values]) + " |")
    return "\n".join(lines + footer) + "\n"
