"""Stage stats: temporal coherence of each agent type's messages (thesis H1, H2).

Writes ``statistics.csv`` (one row per team role and per agent type; the report cuts the
thesis's Tables 6.1/6.2/6.5 and 6.8/6.9 from it), the per-episode values of every row
(``episodes.csv``, for the report's bootstrap intervals), ``team.json`` (the scenario's
title, team rows and impersonated row), a metrics JSON for DVC, and the coherence decay
over lags 1..N (CSV and plot), which the thesis does not show.
"""

from __future__ import annotations

import json
from pathlib import Path

from advcomm.cli import logged_types, run, stage_args, stage_parser
from advcomm.messages import read_log
from advcomm.report.plots import saved_axes
from advcomm.stats.message_rows import decay_by_row, message_statistics, team_summary


def main() -> None:
    parser = stage_parser(__doc__)
    parser.add_argument("--logs", type=Path, required=True, help="folder of <type>.npz logs")
    parser.add_argument("--tables", type=Path, required=True, help="folder for table CSVs")
    parser.add_argument("--metrics", type=Path, required=True)
    parser.add_argument("--figure", type=Path, required=True)
    args, params = stage_args(parser)
    logs = {
        agent_type: read_log(args.logs / f"{agent_type}.npz") for agent_type in logged_types(params)
    }

    s = params.stats
    statistics, episodes = message_statistics(args.scenario, logs, lag=s.lag, m=s.entropy_m)
    args.tables.mkdir(parents=True, exist_ok=True)
    statistics.to_csv(args.tables / "statistics.csv", index=False)
    episodes.to_csv(args.tables / "episodes.csv", index=False)
    team = team_summary(args.scenario, logs)
    (args.tables / "team.json").write_text(json.dumps(team, indent=2) + "\n")
    metrics = statistics.drop(columns=["agent_type", "role"]).set_index("row")
    metrics = metrics.to_dict(orient="index")
    args.metrics.parent.mkdir(parents=True, exist_ok=True)
    args.metrics.write_text(json.dumps(metrics, indent=2) + "\n")

    decay = decay_by_row(args.scenario, logs, range(1, s.decay_lags + 1))
    args.figure.parent.mkdir(parents=True, exist_ok=True)
    decay.to_csv(args.figure.with_suffix(".csv"), index=False)
    with saved_axes(
        args.figure,
        xlabel="lag (steps)",
        ylabel="autocorrelation",
        title=f"{args.scenario}: message coherence decay by agent type",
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
