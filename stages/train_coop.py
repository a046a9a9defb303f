"""Stage train_coop: train the cooperative team of a scenario (thesis 6.1 / 6.2 intro)."""

from __future__ import annotations

from pathlib import Path

from advcomm.cli import run, stage_args, stage_parser
from advcomm.tracking import tracking_uri
from advcomm.training.stage import training_stage


def main() -> None:
    parser = stage_parser(__doc__)
    parser.add_argument("--out", type=Path, required=True, help="folder for policy and curve")
    args, params = stage_args(parser)
    training_stage(
        stage="train_coop",
        params=params,
        scenario=args.scenario,
        agent_type="cooperative",
        mode="cooperative",
        iterations=params.schedule.cooperative_iterations,
        out_dir=args.out,
        tracking_uri=tracking_uri(),
    )


if __name__ == "__main__":
    run(main)
