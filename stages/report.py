"""Stage report: every thesis table (ours beside the thesis's), Figures 6.1-6.5, the
per-hypothesis verdicts and the run's provenance, logged as a parent MLflow run."""

from __future__ import annotations

import argparse
from pathlib import Path

import mlflow
import pandas as pd

from advcomm.cli import InputError, load_params, run
from advcomm.report import verdicts
from advcomm.report.document import report_markdown
from advcomm.report.figures import FIGURES, plot_figure
from advcomm.report.tables import SOURCES, load_ours, load_reference, side_by_side, to_markdown
from advcomm.tracking import EXPERIMENT, git_commit, stage_run, tracking_uri
from advcomm.training.experiment import resolve_device


def long_tables(tables_root: Path, reference: pd.DataFrame) -> dict[str, pd.DataFrame]:
    found = {}
    for table in SOURCES:
        try:
            found[table] = load_ours(tables_root, table)
        except (OSError, pd.errors.ParserError) as err:
            raise InputError(f"table {table}: {err}") from None
    return found


def scenario_verdicts(ours: dict[str, pd.DataFrame], tables_root: Path) -> dict[str, list]:
    rates = {
        s: pd.read_csv(tables_root / s / "detection" / "detection_rates.csv")
        for s in ("discovery", "vip")
    }
    multi = {
        s: pd.read_csv(tables_root / s / "adversaries" / "multi_adversary_rates.csv")
        for s in ("discovery", "vip")
    }
    return {
        "Discovery": [
            verdicts.h1(ours["6.1"], ["Cooperative messages"]),
            verdicts.h2(ours["6.2"], ours["6.1"], "Cooperative messages"),
            verdicts.h3(rates["discovery"]),
            verdicts.h4(ours["6.4"]),
            verdicts.h5(ours["6.6"]),
            verdicts.h6(multi["discovery"], n_cooperative=5),
        ],
        "VIP": [
            verdicts.h1(ours["6.8"], ["VIP messages", "Regular messages"]),
            verdicts.h2(ours["6.9"], ours["6.8"], "Regular messages"),
            verdicts.h3(rates["vip"]),
            verdicts.h4(ours["6.11"]),
            verdicts.h5(ours["6.12"]),
            verdicts.h6(multi["vip"], n_cooperative=4),
        ],
    }


def stage_runs(uri: str) -> list:
    """The newest finished run of each stage execution (those behind today's outputs),
    oldest first; the report's own run is still running and is left out."""
    mlflow.set_tracking_uri(uri)
    if mlflow.get_experiment_by_name(EXPERIMENT) is None:
        return []
    runs = mlflow.search_runs(
        experiment_names=[EXPERIMENT],
        filter_string="attributes.status = 'FINISHED'",
        order_by=["attributes.start_time DESC"],
        output_format="list",
    )
    newest: dict[str, mlflow.entities.Run] = {}
    for r in runs:
        if r.data.tags.get("stage") != "report":
            newest.setdefault(r.info.run_name, r)
    return sorted(newest.values(), key=lambda r: r.info.start_time)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--params", type=Path, default=Path("params.yaml"))
    parser.add_argument("--tables", type=Path, required=True, help="reports/tables")
    parser.add_argument("--data", type=Path, required=True, help="data (training curves)")
    parser.add_argument("--reference", type=Path, required=True)
    parser.add_argument("--out", type=Path, required=True, help="reports folder")
    args = parser.parse_args()
    params = load_params(args.params)
    if not args.reference.is_file():
        raise InputError(f"reference tables not found: {args.reference}")
    reference = load_reference(args.reference)
    ours = long_tables(args.tables, reference)

    markdown = {}
    (args.out / "tables").mkdir(parents=True, exist_ok=True)
    for table, frame in ours.items():
        merged = side_by_side(frame, reference, table)
        merged.to_csv(args.out / "tables" / f"table_{table}.csv", index=False)
        markdown[table] = to_markdown(merged, table, SOURCES[table][0])
        (args.out / "tables" / f"table_{table}.md").write_text(markdown[table])
    for figure in FIGURES:
        plot_figure(figure, args.data, args.out / "figures" / f"figure_{figure}.png")

    uri = tracking_uri()
    children = stage_runs(uri)
    first_line = args.params.read_text().splitlines()[0]
    provenance = {
        "git commit": git_commit(),
        "params hash": params.digest(),
        "profile": first_line.removeprefix("# ").split(" applied")[0]
        if "applied onto" in first_line
        else "thesis (params.yaml)",
        "device": resolve_device(params.device),
    }
    times = {r.info.run_name: (r.info.end_time - r.info.start_time) / 1000 for r in children}
    document = report_markdown(
        markdown, list(FIGURES), scenario_verdicts(ours, args.tables), provenance, times
    )
    (args.out / "REPORT.md").write_text(document)
    with stage_run(uri, "report", {"params_hash": params.digest()}, {}, run_name="report") as r:
        client = mlflow.MlflowClient()
        for child in children:  # the UI shows every stage run under the report
            client.set_tag(child.info.run_id, "mlflow.parentRunId", r.info.run_id)
        mlflow.log_artifact(str(args.out / "REPORT.md"))
        mlflow.log_artifacts(str(args.out / "tables"), artifact_path="tables")


if __name__ == "__main__":
    run(main)
