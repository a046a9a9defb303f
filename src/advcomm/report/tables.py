"""Our table CSVs in the long format of ``reference/thesis_tables.csv``, side by side.

Each table id names a scenario's table kind (:mod:`advcomm.report.thesis_numbering`); the
statistics table (wide: one row per message type) is cut to the id's types beside the team
rows and reshaped to the thesis's two columns.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from advcomm.report.thesis_numbering import TableId

STAT_COLUMNS = {"autocorrelation": "Auto-correlation", "entropy": "Entropy"}
NOT_IN_THESIS = "not in the thesis"


def table_path(scenarios_root: Path, table: TableId) -> Path:
    return scenarios_root / table.scenario / table.source.folder / table.source.file


def load_ours(scenarios_root: Path, name: str, table: TableId) -> pd.DataFrame:
    """Our values of ``table`` as ``table, row, column, mean, std``."""
    frame = pd.read_csv(table_path(scenarios_root, table))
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


def load_reference(path: Path) -> pd.DataFrame:
    return pd.read_csv(path, dtype={"table": str})


def side_by_side(ours: pd.DataFrame, reference: pd.DataFrame, table: str) -> pd.DataFrame:
    """One line per (row, column): ours and the thesis's mean and std, in thesis order;
    cells the thesis lacks (ours only) come last."""
    thesis = reference[reference.table == table][["row", "column", "mean", "std"]]
    thesis = thesis.assign(order=range(len(thesis)))
    ours = ours[["row", "column", "mean", "std"]].assign(order=lambda f: len(thesis) + f.index)
    merged = thesis.merge(ours, on=["row", "column"], how="outer", suffixes=("_thesis", "_ours"))
    merged["order"] = merged["order_thesis"].fillna(merged["order_ours"])
    merged = merged.sort_values("order", kind="stable")
    return merged[["row", "column", "mean_ours", "std_ours", "mean_thesis", "std_thesis"]]


def cell(mean: float, std: float, missing: str = "—") -> str:
    return missing if pd.isna(mean) else f"{mean:.4g} ± {std:.3g}"


def to_markdown(frame: pd.DataFrame, table: str, title: str = "", in_thesis: bool = True) -> str:
    """Markdown with one column pair per thesis column: ours, then the thesis's (marked
    "not in the thesis" for a table the thesis does not have)."""
    absent = "—" if in_thesis else NOT_IN_THESIS
    columns = list(dict.fromkeys(frame["column"]))
    header = ["", *[part for c in columns for part in (f"{c} — ours", f"{c} — thesis")]]
    lines = [
        f"**Table {table}**{' — ' + title if title else ''}"
        + ("" if in_thesis else f" ({NOT_IN_THESIS})"),
        "",
        "| " + " | ".join(header) + " |",
        "|" + "---|" * len(header),
    ]
    for row, group in frame.groupby("row", sort=False):
        by_column = group.set_index("column")
        values = []
        for column in columns:
            if column in by_column.index:
                record = by_column.loc[column]
                values += [
                    cell(record["mean_ours"], record["std_ours"]),
                    cell(record["mean_thesis"], record["std_thesis"], absent),
                ]
            else:
                values += ["—", absent]
        lines.append("| " + " | ".join([str(row), *values]) + " |")
    return "\n".join(lines) + "\n"
