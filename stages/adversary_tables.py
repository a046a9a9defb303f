"""Stage adversary_tables: Tables 6.6/6.7 (Discovery) or 6.12/6.13 (VIP), the
multi-adversary detection rates of the thesis rule and the robust rule (H5, H6), and the
per-episode returns behind them (``episode_returns.csv``) for the report's verdicts."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from advcomm.cli import InputError, run
from advcomm.evaluation.tables import (
    MULTI_RUN,
    MULTI_TABLE,
    OMNISCIENT_TABLE,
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
    parser.add_argument("--scenario", required=True)
    parser.add_argument("--rollouts", type=Path, required=True)
    parser.add_argument("--multi", type=Path, required=True)
    parser.add_argument("--tables", type=Path, required=True)
    args = parser.parse_args()
    if args.scenario not in OMNISCIENT_TABLE:
        raise InputError(f"no thesis tables for scenario {args.scenario!r}")
    omniscient = read_json(args.rollouts / "omniscient.json")
    malicious = read_json(args.rollouts / "malicious.json")
    runs = {int(p.stem): read_json(p) for p in sorted(args.multi.glob("*.json"))}
    if not runs:
        raise InputError(f"{args.multi}: no multi-adversary results")
    results = {("omniscient", 1): omniscient, ("malicious", 1): malicious}
    results |= {(MULTI_RUN, k): result for k, result in runs.items()}
    frames = {  # all built before any is written: a stale input leaves no partial folder
        f"table_{OMNISCIENT_TABLE[args.scenario]}": omniscient_table(
            args.scenario, omniscient, malicious
        ),
        f"table_{MULTI_TABLE[args.scenario]}": multi_adversary_table(args.scenario, runs),
        "multi_adversary_rates": multi_adversary_rates(runs),
        "episode_returns": episode_returns_table(results),
    }
    args.tables.mkdir(parents=True, exist_ok=True)
    for name, frame in frames.items():
        frame.to_csv(args.tables / f"{name}.csv", index=False)


if __name__ == "__main__":
    run(main)
