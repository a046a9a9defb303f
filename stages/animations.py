"""Stage animations: a GIF per scenario x agent type of a filtered rollout (Appendix A):
one per ``<type>_filtered.npz`` log in the rollouts folder."""

from __future__ import annotations

import argparse
from pathlib import Path

from advcomm.cli import InputError, run
from advcomm.messages import read_log
from advcomm.report.animation import animate


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--rollouts", type=Path, required=True, help="folder of filtered logs")
    parser.add_argument("--out", type=Path, required=True, help="folder for the GIFs")
    parser.add_argument("--every", type=int, default=2, help="draw one step in N")
    args = parser.parse_args()
    if args.every < 1:
        raise InputError(f"invalid --every={args.every} (must be >= 1)")
    paths = sorted(args.rollouts.glob("*_filtered.npz"))
    if not paths:
        raise InputError(f"{args.rollouts}: no filtered rollout logs (*_filtered.npz)")
    logs = {path: read_log(path) for path in paths}
    for path, log in logs.items():
        animate(log, args.out / f"{path.stem}.gif", every=args.every)


if __name__ == "__main__":
    run(main)
