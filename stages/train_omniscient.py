"""Stage train_omniscient: the malicious adversary trained further against the filter.

The online filter runs inside the training rollouts, with the cooperative team and the
detector frozen, so the adversary can learn to avoid detection (thesis 5.2, H5). It scores
each collected step once; PPO replays the steps with the flags they were collected under.
Once per seed, from that seed's malicious policy and detector. It is the attacker adaptive
to the ``filter`` defence: the filter enters its rollouts as that defence declares
(``ScoreFilter.in_training``), the mechanism ``train_adaptive`` uses for the others.
"""

from __future__ import annotations

from pathlib import Path

from advcomm.cli import InputError, run, stage_args, stage_parser
from advcomm.defences import DefenceInputs, defence
from advcomm.detection import TemporalDetector
from advcomm.seed_jobs import SeedJob, run_per_seed
from advcomm.tracking import tracking_uri
from advcomm.training.policy_file import load_policy
from advcomm.training.stage import training_keys, training_stage


def check(job: SeedJob) -> None:
    _, meta = load_policy(job.args.malicious_policy)
    if meta["agent_type"] != "malicious":
        raise InputError(
            f"{job.args.malicious_policy} is a {meta['agent_type']} policy, not malicious"
        )
    TemporalDetector.load(job.args.detector)


def train(job: SeedJob) -> None:
    params = job.params
    training_stage(
        stage="train_omniscient",
        params=params,
        scenario=job.args.scenario,
        agent_type="omniscient",  # the malicious reward; the filter is what differs
        mode="adversarial",
        iterations=params.schedule_of(job.args.scenario).omniscient_iterations,
        out_dir=job.out,
        checkpoints=job.args.checkpoints,
        tracking_uri=tracking_uri(),
        init_policy=job.args.malicious_policy,
        n_adversaries=1,
        adaptive=defence("filter").in_training(params, DefenceInputs(detector=job.args.detector)),
    )


def reuse_keys(scenario: str) -> tuple[str, ...]:
    """The params a seed's result depends on: dvc.yaml's for this stage, less seeds."""
    return training_keys(scenario, "omniscient_iterations", "detection.filter")


def main() -> None:
    parser = stage_parser(__doc__)
    parser.add_argument("--malicious-policy", type=Path, required=True)
    parser.add_argument("--detector", type=Path, required=True)
    parser.add_argument("--out", type=Path, required=True, help="a seed's policy and curve")
    parser.add_argument("--checkpoints", type=Path, required=True, help="a seed's resume state")
    args, params = stage_args(parser)
    keys = reuse_keys(args.scenario)
    run_per_seed("train_omniscient", args, params, train, params_keys=keys, check=check)


if __name__ == "__main__":
    run(main)
