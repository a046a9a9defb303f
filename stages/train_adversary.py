"""Stage train_adversary: one non-cooperative agent joins the frozen cooperative team.

The adversary's sub-network starts as a copy of the cooperative one and is trained on its
type's rewritten reward; the cooperative weights do not change (thesis 6.1.1, 6.1.2).
Once per seed, against the team of the same seed.
"""

from __future__ import annotations

from pathlib import Path

from advcomm.cli import run, stage_args, stage_parser, trained_types
from advcomm.seed_jobs import SeedJob, run_per_seed
from advcomm.tracking import tracking_uri
from advcomm.training.policy_file import load_policy
from advcomm.training.stage import training_keys, training_stage


def train(job: SeedJob) -> None:
    training_stage(
        stage="train_adversary",
        params=job.params,
        scenario=job.args.scenario,
        agent_type=job.args.agent_type,
        mode="adversarial",
        iterations=job.params.schedule_of(job.args.scenario).adversary_iterations,
        out_dir=job.out,
        checkpoints=job.args.checkpoints,
        tracking_uri=tracking_uri(),
        init_policy=job.args.coop_policy,
        n_adversaries=1,
    )


def reuse_keys(scenario: str) -> tuple[str, ...]:
    """The params a seed's result depends on: dvc.yaml's for this stage, less seeds."""
    return training_keys(scenario, "adversary_iterations", "agents")


def main() -> None:
    parser = stage_parser(__doc__, agent_type=True)
    parser.add_argument("--coop-policy", type=Path, required=True)
    parser.add_argument("--out", type=Path, required=True, help="a seed's policy and curve")
    parser.add_argument("--checkpoints", type=Path, required=True, help="a seed's resume state")
    args, params = stage_args(parser, trained_types)
    run_per_seed(
        "train_adversary",
        args,
        params,
        train,
        params_keys=reuse_keys(args.scenario),
        check=lambda job: load_policy(job.args.coop_policy),  # before any env is built
    )


if __name__ == "__main__":
    run(main)
