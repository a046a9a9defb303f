"""Our table CSVs in the long format of ``reference/thesis_tables.csv``, side by side.

Every table id maps to the stage output that holds it; the statistics tables (wide:
one row per message type) are reshaped to the thesis's two columns.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

# table id -> (scenario, stage folder under reports/tables/<scenario>/, DVC stage)
SOURCES: dict[str, tuple[str, str, str]] = {
    "6.1": ("discovery", "stats", "stats@discovery"),
    "6.2": ("discovery", "stats", "stats@discovery"),
    "6.3": ("discovery", "detection", "detection_tables@discovery"),
    "6.4": ("discovery", "detection", "detection_tables@discovery"),
    "6.5": ("discovery", "stats", "stats@discovery"),
    "6.6": ("discovery", "adversaries", "adversary_tables@discovery"),
    "6.7": ("discovery", "adversaries", "adversary_tables@discovery"),
    "6.8": ("vip", "stats", "stats@vip"),
    "6.9": ("vip", "stats", "stats@vip"),
    "6.10": ("vip", "detection", "detection_tables@vip"),
    "6.11": ("vip", "detection", "detection_tables@vip"),
    "6.12": ("vip", "adversaries", "adversary_tables@vip"),
    "6.13": ("vip", "adversaries", "adversary_tables@vip"),
}
STAT_COLUMNS = {"autocorrelation": "Auto-correlation", "entropy": "Entropy"}


def table_path(tables_root: Path, table: str) -> Path:
    scenario, folder, _ = SOURCES[table]
    return tables_root / scenario / folder / f"table_{table}.csv"


def load_ours(tables_root: Path, table: str) -> pd.DataFrame:
    """Our values of ``table`` as ``table, row, column, mean, std``."""
    frame = pd.read_csv(table_path(tables_root, table), dtype={"table": str})
    if SOURCES[table][1] != "stats":
        return frame
    rows = [
        (table, record["row"], label, record[f"{stat}_mean"], record[f"{stat}_std"])
        for record in frame.to_dict(orient="records")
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


def cell(mean: float, std: float) -> str:
    return "—" if pd.isna(mean) else f"{mean:.4g} ± {std:.3g}"


def to_markdown(frame: pd.DataFrame, table: str, title: str = "") -> str:
    """Markdown with one column pair per thesis column: ours, then the thesis's."""
    columns = list(dict.fromkeys(frame["column"]))
    header = ["", *[part for c in columns for part in (f"{c} — ours", f"{c} — thesis")]]
    lines = [
        f"**Table {table}**{' — ' + title if title else ''}",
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
                    cell(record["mean_thesis"], record["std_thesis"]),
                ]
            else:
                values += ["—", "—"]
        lines.append("| " + " | ".join([str(row), *values]) + " |")
    return "\n".join(lines) + "\n"
