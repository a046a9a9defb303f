"""Stage adversary_tables: the omniscient against the malicious agent (``omniscient.csv``;
thesis Tables 6.6/6.12) and the returns with k adversaries (``multi_adversary.csv``;
6.7/6.13; both with the team's total per episode beside the per-agent mean), the
multi-adversary detection rates of the thesis rule and the robust rule with their seed
(H5, H6), and the per-episode returns behind them (``episode_returns.csv``) for the
report's verdicts. One folder per seed, ``<tables>/seed_<k>/``; the report pools them."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from advcomm.cli import InputError, run, stage_args, stage_parser
from advcomm.evaluation.tables import (
    MULTI_RUN,
    episode_returns_table,
    multi_adversary_rates,
    multi_adversary_table,
    omniscient_table,
    write_tables,
)
from advcomm.seed_layout import seed_entry


def read_json(path: Path) -> dict:
    try:
        return json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as err:
        raise InputError(f"{path}: unreadable results ({err.__class__.__name__})") from None


def seed_tables(rollouts: Path, multi: Path, seed: int) -> dict[str, pd.DataFrame]:
    omniscient = read_json(seed_entry(rollouts / "omniscient", seed, ".json"))
    malicious = read_json(seed_entry(rollouts / "malicious", seed, ".json"))
    folder = seed_entry(multi, seed)
    runs = {int(p.stem): read_json(p) for p in sorted(folder.glob("*.json"))}
    if not runs:
        raise InputError(f"{folder}: no multi-adversary results")
    results = {("omniscient", 1): omniscient, ("malicious", 1): malicious}
    results |= {(MULTI_RUN, k): result for k, result in runs.items()}
    return {
        "omniscient": omniscient_table(omniscient, malicious),
        "multi_adversary": multi_adversary_table(runs),
        "multi_adversary_rates": multi_adversary_rates(runs, seed),
        "episode_returns": episode_returns_table(results),
    }


def main() -> None:
    parser = stage_parser(__doc__, scenario=False)
    parser.add_argument("--rollouts", type=Path, required=True)
    parser.add_argument("--multi", type=Path, required=True)
    parser.add_argument("--tables", type=Path, required=True)
    args, params = stage_args(parser)
    frames = {seed: seed_tables(args.rollouts, args.multi, seed) for seed in params.seeds}
    for seed, tables in frames.items():  # all built before any is written
        write_tables(seed_entry(args.tables, seed), tables)


if __name__ == "__main__":
    run(main)
