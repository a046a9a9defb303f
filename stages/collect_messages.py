"""Stage collect_messages: record every message a trained policy's agents send."""

from __future__ import annotations

from pathlib import Path

from advcomm.cli import InputError, logged_types, run, stage_args, stage_parser
from advcomm.messages import write_log
from advcomm.rollouts.record import message_log
from advcomm.training.policy_file import load_policy


def main() -> None:
    parser = stage_parser(__doc__, agent_type=True)
    parser.add_argument("--policy", type=Path, required=True)
    parser.add_argument("--out", type=Path, required=True, help="message log (.npz)")
    args, params = stage_args(parser, logged_types)
    _, meta = load_policy(args.policy)
    if meta["scenario"] != args.scenario:
        raise InputError(f"{args.policy} was trained on {meta['scenario']}, not {args.scenario}")
    write_log(args.out, message_log(params, args.scenario, args.agent_type, args.policy))


if __name__ == "__main__":
    run(main)
