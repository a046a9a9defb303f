"""Stage report: every thesis table (ours beside the thesis's), Figures 6.1-6.5, the
per-hypothesis verdicts (bootstrap intervals over the table stages' per-episode CSVs),
whether each adversary learned (``tables/learning_<scenario>.csv``) and the run's
provenance, logged as a parent MLflow run."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mlflow
import numpy as np
import pandas as pd

from advcomm.cli import InputError, run, stage_args, stage_parser
from advcomm.devices import resolve_device
from advcomm.report import verdicts
from advcomm.report.document import agreement_table, report_markdown
from advcomm.report.figures import FIGURES, plot_figure
from advcomm.report.tables import SOURCES, load_ours, load_reference, side_by_side, to_markdown
from advcomm.tracking import EXPERIMENT, git_commit, stage_run, tracking_uri


def long_tables(tables_root: Path) -> dict[str, pd.DataFrame]:
    found = {}
    for table in SOURCES:
        try:
            found[table] = load_ours(tables_root, table)
        except (OSError, pd.errors.ParserError) as err:
            raise InputError(f"table {table}: {err}") from None
    return found


# CSV under reports/tables/<scenario>/ -> the columns the verdicts read from it
EPISODE_FILES: dict[str, tuple[str, ...]] = {
    "stats/episodes.csv": ("row", "seed", "episode", "autocorrelation", "entropy"),
    "detection/episode_returns.csv": ("run", "filtering", "seed", "cooperative", "adversarial"),
    "detection/auc_episodes.csv": (
        "agent_type",
        "detector",
        "seed",
        "episode",
        "adversary_windows",
        "team_windows",
    ),
    "detection/auc_pairs.csv": (
        "agent_type",
        "detector",
        "seed",
        "episode_adversary",
        "episode_team",
        "pairs",
    ),
    "detection/detection_rates.csv": ("agent_type", "detector", "rule", "tpr", "fpr"),
    "adversaries/episode_returns.csv": (
        "run",
        "adversaries",
        "filtering",
        "seed",
        "cooperative",
        "adversarial",
    ),
    "adversaries/multi_adversary_rates.csv": ("adversaries", "rule", "tpr", "fpr"),
}


@dataclass(frozen=True)
class Team:
    """What a scenario's numbers are checked against: its title, the team rows of H1, the
    row an adversary impersonates (H2, H5) and the team's size (H6's majority)."""

    title: str
    rows: tuple[str, ...]
    impersonated: str
    size: int


TEAMS = {
    "discovery": Team("Discovery", ("Cooperative messages",), "Cooperative messages", 5),
    "vip": Team("VIP", ("VIP messages", "Regular messages"), "Regular messages", 4),
}
NUMBERS = ("autocorrelation", "entropy", "cooperative", "adversarial", "pairs", "tpr", "fpr")


def read_table(path: Path, columns: tuple[str, ...]) -> pd.DataFrame:
    """A per-episode or rates CSV with the columns it must have; their numbers finite."""
    try:
        frame = pd.read_csv(path)
    except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError) as err:
        raise InputError(f"{path}: unreadable ({err.__class__.__name__})") from None
    missing = [c for c in columns if c not in frame.columns]
    if missing:
        raise InputError(f"{path}: missing columns {missing}")
    numbers = [c for c in columns if c in NUMBERS]
    values = frame[numbers].apply(pd.to_numeric, errors="coerce").to_numpy(float)
    if not np.isfinite(values).all():
        raise InputError(f"{path}: non-finite values in {numbers}")
    return frame


def episode_tables(tables_root: Path) -> dict[str, dict[str, pd.DataFrame]]:
    """Scenario -> every CSV the verdicts read, checked before anything is computed."""
    return {
        scenario: {
            name: read_table(tables_root / scenario / name, columns)
            for name, columns in EPISODE_FILES.items()
        }
        for scenario in TEAMS
    }


def scenario_verdicts(
    tables: dict[str, dict[str, pd.DataFrame]], bootstrap: verdicts.Bootstrap
) -> dict[str, list[verdicts.Verdict]]:
    """Scenario title -> its six verdicts, H1-H6."""
    found = {}
    for scenario, team in TEAMS.items():
        t = tables[scenario]
        stats = t["stats/episodes.csv"]
        found[team.title] = [
            verdicts.h1(stats, team.rows, bootstrap),
            verdicts.h2(stats, team.impersonated, bootstrap),
            verdicts.h3(
                t["detection/auc_episodes.csv"],
                t["detection/auc_pairs.csv"],
                t["detection/detection_rates.csv"],
                bootstrap,
            ),
            verdicts.h4(t["detection/episode_returns.csv"], bootstrap),
            verdicts.h5(stats, t["adversaries/episode_returns.csv"], team.impersonated, bootstrap),
            verdicts.h6(
                t["adversaries/episode_returns.csv"],
                t["adversaries/multi_adversary_rates.csv"],
                team.size,
                bootstrap,
            ),
        ]
    return found


def adversary_learning(
    data_root: Path, agent_types: list[str]
) -> dict[str, list[verdicts.Learning]]:
    """Scenario -> whether each adversary type's training curve rose."""
    found = {}
    for scenario in TEAMS:
        results = []
        for agent_type in [*agent_types, "omniscient"]:
            path = data_root / scenario / "adv" / agent_type / "curve.csv"
            try:
                curve = pd.read_csv(path)
            except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError) as err:
                raise InputError(f"{path}: unreadable ({err.__class__.__name__})") from None
            results.append(verdicts.learning(agent_type, curve))
        found[scenario] = results
    return found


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
    parser = stage_parser(__doc__, scenario=False)
    parser.add_argument("--tables", type=Path, required=True, help="reports/tables")
    parser.add_argument("--data", type=Path, required=True, help="data (training curves)")
    parser.add_argument("--reference", type=Path, required=True)
    parser.add_argument(
        "--thesis-verdicts", type=Path, required=True, help="reference/thesis_verdicts.csv"
    )
    parser.add_argument("--out", type=Path, required=True, help="reports folder")
    args, params = stage_args(parser)
    if not args.reference.is_file():
        raise InputError(f"reference tables not found: {args.reference}")
    reference = load_reference(args.reference)
    thesis_verdicts = read_table(args.thesis_verdicts, ("scenario", "hypothesis", "outcome"))
    ours = long_tables(args.tables)
    episodes = episode_tables(args.tables)
    learning = adversary_learning(args.data, params.agents.types)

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
    bootstrap = verdicts.Bootstrap(seed=params.seed)
    for scenario, results in learning.items():
        verdicts.learning_table(results).to_csv(
            args.out / "tables" / f"learning_{scenario}.csv", index=False
        )
    found = scenario_verdicts(episodes, bootstrap)
    titles = {scenario: team.title for scenario, team in TEAMS.items()}
    agreement = agreement_table(found, thesis_verdicts, titles)
    agreement.to_csv(args.out / "tables" / "verdicts.csv", index=False)
    document = report_markdown(
        markdown,
        list(FIGURES),
        found,
        bootstrap,
        {TEAMS[scenario].title: results for scenario, results in learning.items()},
        provenance,
        times,
        agreement,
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
