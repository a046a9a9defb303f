"""Stage animations: a GIF per scenario x agent type of a filtered rollout (Appendix A):
one per ``<type>/seed_<k>_filtered.npz`` log in the rollouts folder, for the first seed
of ``seeds``. Its MLflow run joins the report's, which DVC runs before it."""

from __future__ import annotations

from pathlib import Path

from advcomm.cli import InputError, run, stage_args, stage_parser
from advcomm.messages import read_log
from advcomm.report.animation import animate
from advcomm.seed_layout import seed_entry
from advcomm.tracking import join_report_run


def main() -> None:
    parser = stage_parser(__doc__, scenario=False)
    parser.add_argument("--rollouts", type=Path, required=True, help="folder of filtered logs")
    parser.add_argument("--out", type=Path, required=True, help="folder for the GIFs")
    parser.add_argument("--every", type=int, default=2, help="draw one step in N")
    args, params = stage_args(parser)
    if args.every < 1:
        raise InputError(f"invalid --every={args.every} (must be >= 1)")
    name = seed_entry(Path("*"), params.seeds[0], "_filtered.npz")
    paths = sorted(args.rollouts.glob(str(name)))
    if not paths:
        raise InputError(f"{args.rollouts}: no filtered rollout logs ({name})")
    logs = {path.parent.name: read_log(path) for path in paths}
    for agent_type, log in logs.items():
        animate(log, args.out / f"{agent_type}_filtered.gif", every=args.every)
    join_report_run()


if __name__ == "__main__":
    run(main)
