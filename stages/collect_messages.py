"""Stage collect_messages: record every message a trained policy's agents send, once per
seed (that seed's policy, evaluated on episodes seeded with it)."""

from __future__ import annotations

from pathlib import Path

from advcomm.cli import logged_types, run, stage_args, stage_parser
from advcomm.messages import write_log
from advcomm.rollouts.record import message_log
from advcomm.seed_jobs import SeedJob, run_per_seed
from advcomm.training.policy_file import check_policy_scenario


def check(job: SeedJob) -> None:
    check_policy_scenario(job.args.policy, job.params, job.args.scenario)


def collect(job: SeedJob) -> None:
    args = job.args
    write_log(args.out, message_log(job.params, args.scenario, args.agent_type, args.policy))


def reuse_keys(scenario: str) -> tuple[str, ...]:
    """The params a seed's result depends on: dvc.yaml's for this stage, less seeds."""
    return ("collect", "agents", f"scenarios.{scenario}")


def main() -> None:
    parser = stage_parser(__doc__, agent_type=True)
    parser.add_argument("--policy", type=Path, required=True)
    parser.add_argument("--out", type=Path, required=True, help="a seed's message log (.npz)")
    args, params = stage_args(parser, logged_types)
    keys = reuse_keys(args.scenario)
    run_per_seed("collect_messages", args, params, collect, params_keys=keys, check=check)


if __name__ == "__main__":
    run(main)
