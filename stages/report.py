"""Stage report: every thesis table (ours, over seeds, beside the thesis's), Figures
6.1-6.5 over seeds, the per-hypothesis verdicts (bootstrap intervals over the table stages'
per-episode CSVs, seeds then episodes),
whether the team needs its messages (``tables/message_worth.csv``, from the
message_worth stage's paired replays), what each return is made of (``tables/events.csv``,
the stats and message_worth stages' event counters), whether each adversary learned
(``tables/learning_<scenario>.csv``), what each defence recovers against each attack
(``tables/defences.csv`` and ``figures/defences_<scenario>.png``, from the defences
stage's paired episodes; a scenario it has not run for is said so), how each adaptive
attacker fares against every defence (``tables/adaptive_transfer.csv``) and the run's
provenance, logged as a parent MLflow run. It reads one folder per scenario of
``params.yaml`` (``reports/scenarios/<scenario>/``); a scenario the thesis lacks gets every
table and its curves, marked "not in the thesis"."""

from __future__ import annotations

import json
from functools import partial
from pathlib import Path

import mlflow
import pandas as pd

from advcomm.adaptive import adaptive_attacks, learners
from advcomm.cli import InputError, run, stage_args, stage_parser
from advcomm.report import verdicts
from advcomm.report.adaptive import FILE as TRANSFER_FILE
from advcomm.report.adaptive import transfer_table
from advcomm.report.csv_input import read_checked
from advcomm.report.defences import scenarios_defences
from advcomm.report.defences_figure import figure_name, plot_defences
from advcomm.report.defences_text import defences_markdown, defences_table
from advcomm.report.document import agreement_table, report_markdown
from advcomm.report.events import events_csv, events_markdown, scenarios_events
from advcomm.report.figures import curve_path, plot_figure
from advcomm.report.headline import headline
from advcomm.report.message_worth import scenarios_worth, worth_markdown, worth_table
from advcomm.report.tables import load_ours, load_reference, per_seed, side_by_side, to_markdown
from advcomm.report.thesis_numbering import TableId, in_thesis, report_figures, report_tables
from advcomm.seed_layout import seed_entry
from advcomm.tracking import (
    EXPERIMENT,
    flatten,
    git_commit,
    stage_run,
    stand_for_repro,
    tracking_uri,
)


def seed_tables(
    scenarios_root: Path, tables: dict[str, TableId], seeds: list[int]
) -> dict[str, pd.DataFrame]:
    """Table id -> every seed's cells (``table, seed, row, column, mean, std``)."""
    found = {}
    for name, table in tables.items():
        try:
            found[name] = per_seed(scenarios_root, name, table, seeds)
        except (OSError, pd.errors.ParserError, KeyError) as err:
            raise InputError(f"table {name}: {err}") from None
    return found


# CSV under reports/scenarios/<scenario>/ -> the columns the verdicts read from it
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
    "detection/detection_rates.csv": ("agent_type", "seed", "detector", "rule", "tpr", "fpr"),
    "adversaries/episode_returns.csv": (
        "run",
        "adversaries",
        "filtering",
        "seed",
        "cooperative",
        "adversarial",
    ),
    "adversaries/multi_adversary_rates.csv": (
        "adversaries",
        "seed",
        "team_size",
        "rule",
        "tpr",
        "fpr",
    ),
}
NUMBERS = (
    "autocorrelation",
    "entropy",
    "cooperative",
    "adversarial",
    "pairs",
    "team_size",
    "tpr",
    "fpr",
)
TEAM_KEYS = ("title", "team_rows", "impersonated")


def read_table(path: Path, columns: tuple[str, ...]) -> pd.DataFrame:
    """A per-episode or rates CSV with the columns it must have; their numbers finite."""
    return read_checked(path, columns, NUMBERS)


def read_team(scenarios_root: Path, scenario: str) -> dict:
    """The stats stage's ``team.json``: the scenario's title, team rows, impersonated row."""
    path = scenarios_root / scenario / "stats" / "team.json"
    try:
        team = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as err:
        raise InputError(f"{path}: unreadable ({err.__class__.__name__})") from None
    missing = [key for key in TEAM_KEYS if key not in team]
    if missing:
        raise InputError(f"{path}: missing keys {missing}")
    return team


def pooled_table(folder: Path, file: str, columns: tuple[str, ...], seeds: list[int]):
    """One CSV of every seed's folder (``<folder>/seed_<k>/<file>``), stacked."""
    frames = [read_table(seed_entry(folder, seed) / file, columns) for seed in seeds]
    return pd.concat(frames, ignore_index=True)


def episode_tables(
    scenarios_root: Path, scenarios: list[str], seeds: list[int]
) -> dict[str, dict[str, pd.DataFrame]]:
    """Scenario -> every CSV the verdicts read, each seed's stacked, checked before
    anything is computed."""
    found = {}
    for scenario in scenarios:
        found[scenario] = {}
        for name, columns in EPISODE_FILES.items():
            folder, file = name.split("/")
            found[scenario][name] = pooled_table(
                scenarios_root / scenario / folder, file, columns, seeds
            )
    return found


def scenario_verdicts(
    tables: dict[str, dict[str, pd.DataFrame]],
    teams: dict[str, dict],
    bootstrap: verdicts.Bootstrap,
) -> dict[str, list[verdicts.Verdict]]:
    """Scenario title -> its six verdicts, H1-H6."""
    found = {}
    for scenario, team in teams.items():
        t = tables[scenario]
        stats = t["stats/episodes.csv"]
        multi_rates = t["adversaries/multi_adversary_rates.csv"]
        found[team["title"]] = [
            verdicts.h1(stats, tuple(team["team_rows"]), bootstrap),
            verdicts.h2(stats, team["impersonated"], bootstrap),
            verdicts.h3(
                t["detection/auc_episodes.csv"],
                t["detection/auc_pairs.csv"],
                t["detection/detection_rates.csv"],
                bootstrap,
                several_roles=len(team["team_rows"]) > 1,
            ),
            verdicts.h4(t["detection/episode_returns.csv"], bootstrap),
            verdicts.h5(
                stats, t["adversaries/episode_returns.csv"], team["impersonated"], bootstrap
            ),
            verdicts.h6(
                t["adversaries/episode_returns.csv"],
                multi_rates,
                int(multi_rates["team_size"].iloc[0]),
                bootstrap,
            ),
        ]
    return found


def adversary_learning(
    scenarios_root: Path, scenarios: list[str], agent_types: list[str], seeds: list[int]
) -> dict[str, list[verdicts.Learning]]:
    """Scenario -> whether each adversary type's (``agent_types``: the trained types, the
    omniscient agent and the adaptive attackers) training curve rose, for every seed."""
    found = {}
    for scenario in scenarios:
        results = []
        for agent_type in agent_types:
            for seed in seeds:
                path = curve_path(scenarios_root, scenario, agent_type, seed)
                try:
                    curve = pd.read_csv(path)
                except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError) as err:
                    raise InputError(f"{path}: unreadable ({err.__class__.__name__})") from None
                results.append(verdicts.learning(agent_type, curve, seed))
        found[scenario] = results
    return found


def training_devices(runs: list) -> str:
    """The devices the training runs behind the outputs ran on (their ``device`` tag)."""
    return ", ".join(sorted({r.data.tags["device"] for r in runs if "device" in r.data.tags}))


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
    parser.add_argument(
        "--scenarios", type=Path, required=True, help="reports/scenarios: the stages' tables"
    )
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
    scenarios = list(params.scenarios)
    teams = {scenario: read_team(args.scenarios, scenario) for scenario in scenarios}
    titles = {scenario: team["title"] for scenario, team in teams.items()}
    seeds = list(params.seeds)
    tables = report_tables(scenarios)
    by_seed = seed_tables(args.scenarios, tables, seeds)
    episodes = episode_tables(args.scenarios, scenarios, seeds)
    learning = adversary_learning(args.scenarios, scenarios, learners(params), seeds)
    bootstrap = verdicts.Bootstrap(seed=seeds[0])
    worth = scenarios_worth(args.scenarios, titles, seeds, bootstrap)
    events = scenarios_events(args.scenarios, titles, seeds)
    defences = scenarios_defences(
        args.scenarios,
        titles,
        seeds,
        params.defences.run,
        bootstrap,
        adaptive_attacks(params),
    )

    markdown = {}
    (args.out / "tables" / "seeds").mkdir(parents=True, exist_ok=True)
    for name, frame in by_seed.items():
        frame.to_csv(args.out / "tables" / "seeds" / f"table_{name}.csv", index=False)
        merged = side_by_side(load_ours(frame, bootstrap), reference, name)
        merged.to_csv(args.out / "tables" / f"table_{name}.csv", index=False)
        table = tables[name]
        title = f"{titles[table.scenario]}: {table.source.title}"
        markdown[name] = to_markdown(merged, name, title, in_thesis(name))
        (args.out / "tables" / f"table_{name}.md").write_text(markdown[name])
    figures = report_figures(scenarios, params.agents.types)
    for name, figure in figures.items():
        out = args.out / "figures" / f"figure_{name}.png"
        curves = partial(curve_path, args.scenarios)
        plot_figure(name, figure, titles[figure.scenario], curves, seeds, out, bootstrap)
    for found in defences:
        if found.attacks:
            plot_defences(found, args.out / "figures" / figure_name(found.scenario))

    uri = tracking_uri()
    children = stage_runs(uri)
    first_line = args.params.read_text().splitlines()[0]
    provenance = {
        "git commit": git_commit(),
        "params hash": params.digest(),
        "profile": first_line.removeprefix("# ").split(" applied")[0]
        if "applied onto" in first_line
        else "thesis (params.yaml)",
        "training device": training_devices(children) or params.device,
        "seeds pooled": ", ".join(map(str, seeds)),
    }
    times = {r.info.run_name: (r.info.end_time - r.info.start_time) / 1000 for r in children}
    for scenario, results in learning.items():
        verdicts.learning_table(results).to_csv(
            args.out / "tables" / f"learning_{scenario}.csv", index=False
        )
    found = scenario_verdicts(episodes, teams, bootstrap)
    agreement = agreement_table(found, thesis_verdicts, titles)
    agreement.to_csv(args.out / "tables" / "verdicts.csv", index=False)
    worth_table(worth).to_csv(args.out / "tables" / "message_worth.csv", index=False)
    events_csv(events).to_csv(args.out / "tables" / "events.csv", index=False)
    defences_table(defences).to_csv(args.out / "tables" / "defences.csv", index=False)
    transfer_table(defences).to_csv(args.out / "tables" / TRANSFER_FILE, index=False)
    document = report_markdown(
        markdown,
        list(figures),
        found,
        bootstrap,
        {titles[scenario]: results for scenario, results in learning.items()},
        provenance,
        times,
        agreement,
        sections_first=[worth_markdown(worth, bootstrap), events_markdown(events)],
        sections_after=[defences_markdown(defences, params.defences, bootstrap)],
    )
    (args.out / "REPORT.md").write_text(document)
    headlines = headline(worth, agreement, learning, defences)
    metrics_file = args.out / "metrics" / "headline.json"
    metrics_file.parent.mkdir(parents=True, exist_ok=True)
    metrics_file.write_text(json.dumps(headlines, indent=2) + "\n")
    logged = {"params_hash": params.digest(), "seeds": ",".join(map(str, seeds))}
    with stage_run(uri, "report", logged, {"seeds": logged["seeds"]}, run_name="report") as r:
        stand_for_repro(r.info.run_id, provenance["git commit"], children)
        mlflow.log_metrics(numeric_leaves(headlines))
        mlflow.log_artifact(str(args.out / "REPORT.md"))
        mlflow.log_artifact(str(metrics_file))
        mlflow.log_artifacts(str(args.out / "tables"), artifact_path="tables")


def numeric_leaves(headlines: dict) -> dict[str, float]:
    """The headline as MLflow metrics: flat keys, numbers only (a yes/no as 1/0)."""
    return {
        key: float(value)
        for key, value in flatten(headlines).items()
        if isinstance(value, bool | int | float)
    }


if __name__ == "__main__":
    run(main)
