"""Stage train_ensemble: the ablation ensemble's team (Sun et al., ICLR 2023), once per seed.

From that seed's cooperative policy, the team trains further acting on ``k`` random
messages of those each agent hears (``defences.ablation_ensemble.k``), with no adversary
present; stage ``defences`` deploys it as the median action over several such subsets.
"""

from __future__ import annotations

from pathlib import Path

from advcomm.cli import run, stage_args, stage_parser
from advcomm.defences.ablation_ensemble import check_k
from advcomm.seed_jobs import SeedJob, run_per_seed
from advcomm.tracking import tracking_uri
from advcomm.training.policy_file import check_policy_scenario, load_policy
from advcomm.training.stage import training_keys, training_stage


def check(job: SeedJob) -> None:
    check_policy_scenario(job.args.cooperative_policy, job.params, job.args.scenario)
    _, meta = load_policy(job.args.cooperative_policy)
    check_k(job.params.defences.ablation_ensemble.k, tuple(meta["roles"]))


def train(job: SeedJob) -> None:
    params = job.params
    training_stage(
        stage="train_ensemble",
        params=params,
        scenario=job.args.scenario,
        agent_type="cooperative",
        mode="cooperative",
        iterations=params.schedule_of(job.args.scenario).ensemble_iterations,
        out_dir=job.out,
        checkpoints=job.args.checkpoints,
        tracking_uri=tracking_uri(),
        init_policy=job.args.cooperative_policy,
        message_ablation={"k": params.defences.ablation_ensemble.k, "seed": params.seed},
    )


def reuse_keys(scenario: str) -> tuple[str, ...]:
    """The params a seed's result depends on: dvc.yaml's for this stage, less seeds."""
    return training_keys(scenario, "ensemble_iterations", "defences.ablation_ensemble.k")


def main() -> None:
    parser = stage_parser(__doc__)
    parser.add_argument("--cooperative-policy", type=Path, required=True)
    parser.add_argument("--out", type=Path, required=True, help="a seed's policy and curve")
    parser.add_argument("--checkpoints", type=Path, required=True, help="a seed's resume state")
    args, params = stage_args(parser)
    keys = reuse_keys(args.scenario)
    run_per_seed("train_ensemble", args, params, train, params_keys=keys, check=check)


if __name__ == "__main__":
    run(main)
