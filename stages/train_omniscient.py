"""Stage train_omniscient: the malicious adversary trained further against the filter.

The online filter runs inside the training rollouts, with the cooperative team and the
detector frozen, so the adversary can learn to avoid detection (thesis 5.2, H5). It scores
each collected step once; PPO replays the steps with the flags they were collected under.
"""

from __future__ import annotations

from pathlib import Path

from advcomm.cli import InputError, run, stage_args, stage_parser
from advcomm.detection import TemporalDetector
from advcomm.tracking import tracking_uri
from advcomm.training.policy_file import load_policy
from advcomm.training.stage import training_stage


def main() -> None:
    parser = stage_parser(__doc__)
    parser.add_argument("--malicious-policy", type=Path, required=True)
    parser.add_argument("--detector", type=Path, required=True)
    parser.add_argument("--out", type=Path, required=True, help="folder for policy and curve")
    args, params = stage_args(parser)
    _, meta = load_policy(args.malicious_policy)
    window = TemporalDetector.load(args.detector).window
    if meta["agent_type"] != "malicious":
        raise InputError(f"{args.malicious_policy} is a {meta['agent_type']} policy, not malicious")
    training_stage(
        stage="train_omniscient",
        params=params,
        scenario=args.scenario,
        agent_type="omniscient",  # the malicious reward; the filter is what differs
        mode="adversarial",
        iterations=params.schedule.omniscient_iterations,
        out_dir=args.out,
        tracking_uri=tracking_uri(),
        init_policy=args.malicious_policy,
        n_adversaries=1,
        message_filter={
            "detector": str(args.detector),
            "window": window,
            **params.detection.filter.model_dump(),
        },
    )


if __name__ == "__main__":
    run(main)
