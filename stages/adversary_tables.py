"""Stage adversary_tables: Tables 6.6/6.7 (Discovery) or 6.12/6.13 (VIP), and the
multi-adversary detection rates of the thesis rule and the robust rule (H5, H6)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from advcomm.cli import InputError, run
from advcomm.evaluation.tables import (
    MULTI_TABLE,
    OMNISCIENT_TABLE,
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
    args.tables.mkdir(parents=True, exist_ok=True)
    omniscient_table(args.scenario, omniscient, malicious).to_csv(
        args.tables / f"table_{OMNISCIENT_TABLE[args.scenario]}.csv", index=False
    )
    multi_adversary_table(args.scenario, runs).to_csv(
        args.tables / f"table_{MULTI_TABLE[args.scenario]}.csv", index=False
    )
    multi_adversary_rates(runs).to_csv(args.tables / "multi_adversary_rates.csv", index=False)


if __name__ == "__main__":
    run(main)
