"""Stage detection_tables: the anomaly scores by agent type (``scores.csv``; thesis Tables
6.3/6.10) and the returns with and without filtering (``filtering.csv``; 6.4/6.11; the
team's total per episode beside the thesis's per-agent mean), plus the detection rates
(AUC, TPR, FPR, W=1 ablation, window-level score spread, each line with its seed) the
thesis does not report, and the per-episode values the report's verdicts bootstrap over:
``episode_returns.csv`` (H4), ``auc_episodes.csv`` and ``auc_pairs.csv`` (H3; by
``team_role``: ``all`` team agents, and in a team of several roles also the role the
adversary impersonates). One folder per seed, ``<tables>/seed_<k>/``; the report pools
them."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from advcomm.cli import InputError, run, stage_args, stage_parser
from advcomm.evaluation.tables import (
    auc_tables,
    episode_returns_table,
    filtering_table,
    rates_table,
    score_table,
    write_tables,
)
from advcomm.seed_layout import seed_entry


def read_results(folder: Path, agent_types: list[str], seed: int) -> dict[str, dict]:
    """Each type's result of one seed: ``<folder>/<type>/seed_<k>.json``."""
    results = {}
    for agent_type in agent_types:
        path = seed_entry(folder / agent_type, seed, ".json")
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
    frames = {seed: seed_tables(args, params.agents.types, seed) for seed in params.seeds}
    for seed, tables in frames.items():  # all built before any is written
        write_tables(seed_entry(args.tables, seed), tables)


def seed_tables(args, agent_types: list[str], seed: int) -> dict[str, pd.DataFrame]:
    scores = read_results(args.scores, agent_types, seed)
    returns = read_results(args.rollouts, agent_types, seed)
    counts, pairs = auc_tables(scores, seed)
    return {
        "scores": score_table(scores),
        "filtering": filtering_table(returns),
        "detection_rates": rates_table(scores, returns, seed),
        "episode_returns": episode_returns_table({(t, 1): r for t, r in returns.items()}),
        "auc_episodes": counts,
        "auc_pairs": pairs,
    }


if __name__ == "__main__":
    run(main)
