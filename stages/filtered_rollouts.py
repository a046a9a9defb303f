"""Stage filtered_rollouts: the same seeded episodes with the online filter on (thesis H4).

The filter-off episodes are the collect_messages log of the same policy and seed; this
stage replays them with the filter on, writes that log (its ``filtered`` flags show who
was silenced when) and both sides' returns, once per seed.
"""

from __future__ import annotations

import json
from pathlib import Path

from advcomm.cli import logged_types, run, stage_args, stage_parser
from advcomm.detection import TemporalDetector
from advcomm.evaluation.returns import episode_returns
from advcomm.messages import read_log, write_log
from advcomm.rollouts.record import check_same_episodes, message_log
from advcomm.seed_jobs import SeedJob, run_per_seed
from advcomm.training.policy_file import load_policy


def check(job: SeedJob) -> None:
    args, params = job.args, job.params
    load_policy(args.policy)
    TemporalDetector.load(args.detector)
    check_same_episodes(args.unfiltered, params, "re-run collect_messages")


def replay(job: SeedJob) -> None:
    args = job.args
    window = TemporalDetector.load(args.detector).window
    filtered = message_log(
        job.params,
        args.scenario,
        args.agent_type,
        args.policy,
        detector=args.detector,
        window=window,
    )
    write_log(args.out_log, filtered)
    summary = {
        "agent_type": args.agent_type,
        "with_filtering": episode_returns(filtered),
        "without_filtering": episode_returns(read_log(args.unfiltered)),
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(summary, indent=2) + "\n")


def reuse_keys(scenario: str) -> tuple[str, ...]:
    """The params a seed's result depends on: dvc.yaml's for this stage, less seeds."""
    return ("collect", "agents", "detection.filter", f"scenarios.{scenario}")


def main() -> None:
    parser = stage_parser(__doc__, agent_type=True)
    parser.add_argument("--policy", type=Path, required=True)
    parser.add_argument("--detector", type=Path, required=True)
    parser.add_argument("--unfiltered", type=Path, required=True, help="the filter-off log")
    parser.add_argument("--out-log", type=Path, required=True, help="a seed's filter-on log")
    parser.add_argument("--out", type=Path, required=True, help="a seed's returns JSON")
    args, params = stage_args(parser, logged_types)
    keys = reuse_keys(args.scenario)
    run_per_seed("filtered_rollouts", args, params, replay, params_keys=keys, check=check)


if __name__ == "__main__":
    run(main)
