"""Stage train_adversary: one non-cooperative agent joins the frozen cooperative team.

The adversary's sub-network starts as a copy of the cooperative one and is trained on its
type's rewritten reward; the cooperative weights do not change (thesis 6.1.1, 6.1.2).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from advcomm.cli import InputError, load_params, require_scenario, run
from advcomm.tracking import tracking_uri
from advcomm.training.policy_file import load_policy
from advcomm.training.stage import training_stage


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--params", type=Path, default=Path("params.yaml"))
    parser.add_argument("--scenario", required=True)
    parser.add_argument("--agent-type", required=True)
    parser.add_argument("--coop-policy", type=Path, required=True)
    parser.add_argument("--out", type=Path, required=True, help="folder for policy and curve")
    args = parser.parse_args()
    params = load_params(args.params)
    require_scenario(params, args.scenario, args.params)
    if args.agent_type not in params.agents.types:
        raise InputError(
            f"unknown agent type {args.agent_type!r}; agents.types in {args.params} lists "
            f"{', '.join(params.agents.types)}"
        )
    load_policy(args.coop_policy)  # fail before any compute, not after the env is built
    training_stage(
        stage="train_adversary",
        params=params,
        scenario=args.scenario,
        agent_type=args.agent_type,
        mode="adversarial",
        iterations=params.schedule.adversary_iterations,
        out_dir=args.out,
        tracking_uri=tracking_uri(),
        init_policy=args.coop_policy,
        n_adversaries=1,
    )


if __name__ == "__main__":
    run(main)
