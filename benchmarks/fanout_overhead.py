"""Forked jobs against a fresh local Ray: what a stage pays to run its seeds side by side.

The stage ``train_coop`` trains ``--seeds`` seeds ``--iterations`` iterations each on
``params.yaml`` with ``--profile`` merged on (the smoke profile by default, so that the
stage's fixed cost, not its training, is what is timed), ``--workers`` at a time, twice
in fresh folders: with ``parallel.address: null`` (each job a forked child of the stage's
process) and with ``parallel.address: local`` (a Ray instance the stage starts, whose
workers import the stack again). Each is timed from the stage's launch to its exit; the
two are interleaved for ``--repeats`` rounds and the medians compared. Prints both
medians, their ratio and the seconds a stage saves; ``--out`` writes the times as CSV.
Run: ``python benchmarks/fanout_overhead.py``.
"""

from __future__ import annotations

import argparse
import statistics
from pathlib import Path

from advcomm.cli import InputError, run
from parallel_seeds import stage_params, timed_rounds, write_times

ROOT = Path(__file__).resolve().parents[1]
ENGINES = {"forked": None, "local Ray": "local"}  # name -> parallel.address


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--profile", type=Path, default=ROOT / "profiles" / "smoke.yaml")
    parser.add_argument("--scenario", default="discovery")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--workers", type=int, default=3)
    parser.add_argument("--iterations", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--out", type=Path, help="CSV of the measured times")
    args = parser.parse_args()
    if args.workers < 2:
        raise InputError(f"invalid --workers={args.workers} (must be >= 2: one runs inline)")
    base = stage_params(args)

    arms = {name: (args.workers, address) for name, address in ENGINES.items()}
    times = timed_rounds("engine", arms, base, args)
    forked, ray = (statistics.median(times[name]) for name in ENGINES)
    print(
        f"train_coop, {args.scenario}, {args.seeds} seeds x {args.iterations} iterations, "
        f"{args.workers} at a time ({args.profile.name}): forked {forked:.1f} s, local Ray "
        f"{ray:.1f} s (medians of {args.repeats}); Ray takes {ray / forked:.2f}x, "
        f"{ray - forked:.1f} s more per stage"
    )
    if args.out:
        write_times(args.out, "engine", times, args)


if __name__ == "__main__":
    run(main)
