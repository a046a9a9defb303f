"""Stage train_coop: train the cooperative team of a scenario (thesis 6.1 / 6.2 intro),
once per seed."""

from __future__ import annotations

from pathlib import Path

from advcomm.cli import run, stage_args, stage_parser
from advcomm.seed_jobs import SeedJob, run_per_seed
from advcomm.tracking import tracking_uri
from advcomm.training.stage import training_keys, training_stage


def train(job: SeedJob) -> None:
    training_stage(
        stage="train_coop",
        params=job.params,
        scenario=job.args.scenario,
        agent_type="cooperative",
        mode="cooperative",
        iterations=job.params.schedule_of(job.args.scenario).cooperative_iterations,
        out_dir=job.out,
        checkpoints=job.args.checkpoints,
        tracking_uri=tracking_uri(),
    )


def reuse_keys(scenario: str) -> tuple[str, ...]:
    """The params a seed's result depends on: dvc.yaml's for this stage, less seeds."""
    return training_keys(scenario, "cooperative_iterations")


def main() -> None:
    parser = stage_parser(__doc__)
    parser.add_argument("--out", type=Path, required=True, help="a seed's policy and curve")
    parser.add_argument("--checkpoints", type=Path, required=True, help="a seed's resume state")
    args, params = stage_args(parser)
    run_per_seed("train_coop", args, params, train, params_keys=reuse_keys(args.scenario))


if __name__ == "__main__":
    run(main)
