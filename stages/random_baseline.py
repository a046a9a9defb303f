"""Stage random_baseline: a scenario's returns under random actions (the floor to beat)."""

from __future__ import annotations

import json
from pathlib import Path

from advcomm.baselines import random_policy_returns
from advcomm.cli import run, stage_args, stage_parser


def main() -> None:
    parser = stage_parser(__doc__)
    parser.add_argument("--out", type=Path, required=True)
    args, params = stage_args(parser)
    section = params.scenarios[args.scenario]
    summary = random_policy_returns(
        args.scenario,
        params.scenario_config(args.scenario),
        num_envs=section.num_envs,
        max_steps=section.max_steps,
        episodes=params.check.episodes,
        seed=params.seeds[0],  # a property of the scenario, not of a trained seed
    )
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(summary, indent=2) + "\n")


if __name__ == "__main__":
    run(main)
