"""Stage filtered_rollouts: the same seeded episodes with the online filter on (thesis H4).

The filter-off episodes are the collect_messages log of the same policy and seed; this
stage replays them with the filter on, writes that log (its ``filtered`` flags show who
was silenced when) and both sides' returns.
"""

from __future__ import annotations

import json
from pathlib import Path

from advcomm.cli import InputError, logged_types, run, stage_args, stage_parser
from advcomm.detection import TemporalDetector
from advcomm.evaluation.returns import episode_returns
from advcomm.messages import read_log, write_log
from advcomm.rollouts.record import message_log
from advcomm.training.policy_file import load_policy


def main() -> None:
    parser = stage_parser(__doc__, agent_type=True)
    parser.add_argument("--policy", type=Path, required=True)
    parser.add_argument("--detector", type=Path, required=True)
    parser.add_argument("--unfiltered", type=Path, required=True, help="the filter-off log")
    parser.add_argument("--out-log", type=Path, required=True)
    parser.add_argument("--out", type=Path, required=True, help="returns JSON")
    args, params = stage_args(parser, logged_types)
    load_policy(args.policy)
    window = TemporalDetector.load(args.detector).window
    unfiltered = read_log(args.unfiltered)
    collected = (unfiltered.metadata["seed"], unfiltered.n_episodes)
    if collected != (params.seed, params.collect.episodes):
        raise InputError(
            f"{args.unfiltered} holds other episodes (seed, episodes) = {collected}, params "
            f"ask for {(params.seed, params.collect.episodes)}: re-run collect_messages"
        )
    filtered = message_log(
        params, args.scenario, args.agent_type, args.policy, detector=args.detector, window=window
    )
    write_log(args.out_log, filtered)
    summary = {
        "agent_type": args.agent_type,
        "with_filtering": episode_returns(filtered),
        "without_filtering": episode_returns(unfiltered),
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(summary, indent=2) + "\n")


if __name__ == "__main__":
    run(main)
