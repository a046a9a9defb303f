"""Stage adversary_tables: the omniscient against the malicious agent (``omniscient.csv``;
thesis Tables 6.6/6.12) and the returns with k adversaries (``multi_adversary.csv``;
6.7/6.13), the
multi-adversary detection rates of the thesis rule and the robust rule (H5, H6), and the
per-episode returns behind them (``episode_returns.csv``) for the report's verdicts."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from advcomm.cli import InputError, run
from advcomm.evaluation.tables import (
    MULTI_RUN,
    episode_returns_table,
    multi_adversary_rates,
    multi_adversary_table,
    omniscient_table,
)


def read_json(path: Path) -> dict:
    try:
        return json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as err:
        raise InputError(f"{path}: unreadable results ({err.__class__.__name__})") from None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--rollouts", type=Path, required=True)
    parser.add_argument("--multi", type=Path, required=True)
    parser.add_argument("--tables", type=Path, required=True)
    args = parser.parse_args()
    omniscient = read_json(args.rollouts / "omniscient.json")
    malicious = read_json(args.rollouts / "malicious.json")
    runs = {int(p.stem): read_json(p) for p in sorted(args.multi.glob("*.json"))}
    if not runs:
        raise InputError(f"{args.multi}: no multi-adversary results")
    results = {("omniscient", 1): omniscient, ("malicious", 1): malicious}
    results |= {(MULTI_RUN, k): result for k, result in runs.items()}
    frames = {  # all built before any is written: a stale input leaves no partial folder
        "omniscient": omniscient_table(omniscient, malicious),
        "multi_adversary": multi_adversary_table(runs),
        "multi_adversary_rates": multi_adversary_rates(runs),
        "episode_returns": episode_returns_table(results),
    }
    args.tables.mkdir(parents=True, exist_ok=True)
    for name, frame in frames.items():
        frame.to_csv(args.tables / f"{name}.csv", index=False)


if __name__ == "__main__":
    run(main)
