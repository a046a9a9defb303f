"""Stage random_baseline: a scenario's returns under random actions (the floor to beat)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from advcomm.baselines import random_policy_returns
from advcomm.cli import load_params, require_scenario, run


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--params", type=Path, default=Path("params.yaml"))
    parser.add_argument("--scenario", required=True)
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args()

    params = load_params(args.params)
    require_scenario(params, args.scenario, args.params)
    section = params.scenarios[args.scenario]
    summary = random_policy_returns(
        args.scenario,
        params.scenario_config(args.scenario),
        num_envs=section.num_envs,
        max_steps=section.max_steps,
        episodes=params.check.episodes,
        seed=params.seed,
    )
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(summary, indent=2) + "\n")


if __name__ == "__main__":
    run(main)
