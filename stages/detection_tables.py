"""Stage detection_tables: the anomaly scores by agent type (``scores.csv``; thesis Tables
6.3/6.10) and the returns with and without filtering (``filtering.csv``; 6.4/6.11), plus the
detection rates (AUC, TPR, FPR, W=1 ablation, window-level score spread) the thesis does
not report, and the per-episode values the report's verdicts bootstrap over:
``episode_returns.csv`` (H4), ``auc_episodes.csv`` and ``auc_pairs.csv`` (H3)."""

from __future__ import annotations

import json
from pathlib import Path

from advcomm.cli import InputError, run, stage_args, stage_parser
from advcomm.evaluation.tables import (
    auc_tables,
    episode_returns_table,
    filtering_table,
    rates_table,
    score_table,
)


def read_results(folder: Path, agent_types: list[str]) -> dict[str, dict]:
    results = {}
    for agent_type in agent_types:
        path = folder / f"{agent_type}.json"
        try:
            results[agent_type] = json.loads(path.read_text())
        except (OSError, json.JSONDecodeError) as err:
            raise InputError(f"{path}: unreadable results ({err.__class__.__name__})") from None
    return results


def main() -> None:
    parser = stage_parser(__doc__)
    parser.add_argument("--scores", type=Path, required=True)
    parser.add_argument("--rollouts", type=Path, required=True)
    parser.add_argument("--tables", type=Path, required=True)
    args, params = stage_args(parser)
    scores = read_results(args.scores, params.agents.types)
    returns = read_results(args.rollouts, params.agents.types)
    counts, pairs = auc_tables(scores, params.seed)
    frames = {  # all built before any is written: a stale input leaves no partial folder
        "scores": score_table(scores),
        "filtering": filtering_table(returns),
        "detection_rates": rates_table(scores, returns),
        "episode_returns": episode_returns_table({(t, 1): r for t, r in returns.items()}),
        "auc_episodes": counts,
        "auc_pairs": pairs,
    }
    args.tables.mkdir(parents=True, exist_ok=True)
    for name, frame in frames.items():
        frame.to_csv(args.tables / f"{name}.csv", index=False)


if __name__ == "__main__":
    run(main)
