"""Stage train_adversary: one non-cooperative agent joins the frozen cooperative team.

The adversary's sub-network starts as a copy of the cooperative one and is trained on its
type's rewritten reward; the cooperative weights do not change (thesis 6.1.1, 6.1.2).
"""

from __future__ import annotations

from pathlib import Path

from advcomm.cli import run, stage_args, stage_parser, trained_types
from advcomm.tracking import tracking_uri
from advcomm.training.policy_file import load_policy
from advcomm.training.stage import training_stage


def main() -> None:
    parser = stage_parser(__doc__, agent_type=True)
    parser.add_argument("--coop-policy", type=Path, required=True)
    parser.add_argument("--out", type=Path, required=True, help="folder for policy and curve")
    args, params = stage_args(parser, trained_types)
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
