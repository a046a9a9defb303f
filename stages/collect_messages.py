"""Stage collect_messages: record every message a trained policy's agents send."""

from __future__ import annotations

import argparse
from pathlib import Path

from advcomm.cli import InputError, load_params, require_scenario, run
from advcomm.messages import write_log
from advcomm.rollouts.record import message_log
from advcomm.training.policy_file import load_policy


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--params", type=Path, default=Path("params.yaml"))
    parser.add_argument("--scenario", required=True)
    parser.add_argument("--agent-type", required=True)
    parser.add_argument("--policy", type=Path, required=True)
    parser.add_argument("--out", type=Path, required=True, help="message log (.npz)")
    args = parser.parse_args()
    params = load_params(args.params)
    require_scenario(params, args.scenario, args.params)
    known = ["cooperative", *params.agents.types, "omniscient"]
    if args.agent_type not in known:
        raise InputError(f"unknown agent type {args.agent_type!r}; known: {', '.join(known)}")
    _, meta = load_policy(args.policy)
    if meta["scenario"] != args.scenario:
        raise InputError(f"{args.policy} was trained on {meta['scenario']}, not {args.scenario}")
    write_log(args.out, message_log(params, args.scenario, args.agent_type, args.policy))


if __name__ == "__main__":
    run(main)
