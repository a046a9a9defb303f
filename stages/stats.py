"""Stage stats: temporal coherence of each agent type's messages (thesis H1, H2).

Writes per seed (``<tables>/seed_<k>/``) ``statistics.csv`` (one row per team role and per
agent type; the report cuts the thesis's Tables 6.1/6.2/6.5 and 6.8/6.9 from it) and the
per-episode values of every row (``episodes.csv``, for the report's bootstrap intervals)
and each log's event counters per episode and role (``events.csv``);
then ``team.json`` (the scenario's
title, team rows and impersonated row), a metrics JSON for DVC, and the coherence decay
over lags 1..N (CSV and plot, the mean over seeds), which the thesis does not show.
"""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from advcomm.cli import logged_types, run, stage_args, stage_parser
from advcomm.evaluation import events
from advcomm.evaluation.events import event_rows
from advcomm.messages import read_log
from advcomm.report.plots import saved_axes
from advcomm.seed_layout import seed_entry
from advcomm.stats.message_rows import decay_by_row, message_statistics, team_summary


def main() -> None:
    parser = stage_parser(__doc__)
    parser.add_argument("--logs", type=Path, required=True, help="<type>/seed_<k>.npz logs")
    parser.add_argument("--tables", type=Path, required=True, help="folder for table CSVs")
    parser.add_argument("--metrics", type=Path, required=True)
    parser.add_argument("--figure", type=Path, required=True)
    args, params = stage_args(parser)
    logs = {
        seed: {
            agent_type: read_log(seed_entry(args.logs / agent_type, seed, ".npz"))
            for agent_type in logged_types(params)
        }
        for seed in params.seeds
    }

    s = params.stats
    metrics, decays = {}, []
    for seed, seed_logs in logs.items():
        statistics, episodes = message_statistics(
            args.scenario, seed_logs, lag=s.lag, m=s.entropy_m
        )
        folder = seed_entry(args.tables, seed)
        folder.mkdir(parents=True, exist_ok=True)
        statistics.to_csv(folder / "statistics.csv", index=False)
        episodes.to_csv(folder / "episodes.csv", index=False)
        counted = [event_rows(kind, seed, log.roles, log.events) for kind, log in seed_logs.items()]
        pd.concat(counted, ignore_index=True).to_csv(folder / events.FILE, index=False)
        by_row = statistics.drop(columns=["agent_type", "role"]).set_index("row")
        metrics[f"seed_{seed}"] = by_row.to_dict(orient="index")
        decay = decay_by_row(args.scenario, seed_logs, range(1, s.decay_lags + 1))
        decays.append(decay.assign(seed=seed))
    team = team_summary(args.scenario, logs[params.seeds[0]])
    (args.tables / "team.json").write_text(json.dumps(team, indent=2) + "\n")
    args.metrics.parent.mkdir(parents=True, exist_ok=True)
    args.metrics.write_text(json.dumps(metrics, indent=2) + "\n")

    decay = pd.concat(decays).groupby(["row", "lag"], sort=False, as_index=False).mean()
    args.figure.parent.mkdir(parents=True, exist_ok=True)
    decay.drop(columns="seed").to_csv(args.figure.with_suffix(".csv"), index=False)
    with saved_axes(
        args.figure,
        xlabel="lag (steps)",
        ylabel="autocorrelation",
        title=f"{args.scenario}: message coherence decay by agent type "
        f"(mean of {len(logs)} seed(s); bars: within-seed std)",
        size=(6, 4),
    ) as ax:
        for row, frame in decay.groupby("row", sort=False):
            ax.errorbar(
                frame["lag"],
                frame["autocorrelation_mean"],
                yerr=frame["autocorrelation_std"],
                label=row,
                capsize=2,
            )


if __name__ == "__main__":
    run(main)
