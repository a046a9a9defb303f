"""Seeds side by side against seeds in turn: the speed-up of N workers over 1, one run.

The stage ``train_coop`` trains ``--seeds`` seeds on ``params.yaml`` with ``--profile``
merged on (the demo profile by default) and ``--iterations`` cooperative iterations,
twice in fresh folders: with ``parallel.workers: 1`` (the seeds one after another, in the
stage's process) and with ``parallel.workers: --workers`` (Ray tasks on a local Ray
instance the stage starts, or on the cluster at ``--address``). Each is timed from the
stage's launch to its exit, so Ray's start-up counts against the parallel run. The two
are interleaved for ``--repeats`` rounds and the medians compared. Prints both times, the
speed-up and what the seeds side by side cost against one seed (the run in turn divided
by the seeds: what one seed alone takes, start-up included); ``--out`` writes the times
as CSV. Run: ``python benchmarks/parallel_seeds.py``.
"""

from __future__ import annotations

import argparse
import csv
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from datetime import date
from pathlib import Path

import yaml

from advcomm.cli import InputError, run
from advcomm.params import parse_params
from advcomm.profiles import applied

ROOT = Path(__file__).resolve().parents[1]


def write_params(folder: Path, base: dict, workers: int, address: str | None) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "params.yaml"
    path.write_text(yaml.safe_dump({**base, "parallel": {"workers": workers, "address": address}}))
    return path


def timed_stage(folder: Path, params: Path, scenario: str) -> float:
    """Seconds from launching ``train_coop`` to its exit."""
    env = {**os.environ, "MLFLOW_TRACKING_URI": f"sqlite:///{folder / 'mlflow.db'}"}
    env.pop("DVC_STAGE", None)
    started = time.perf_counter()
    done = subprocess.run(
        [
            sys.executable,
            str(ROOT / "stages" / "train_coop.py"),
            "--params",
            str(params),
            "--scenario",
            scenario,
            "--out",
            str(folder / "coop" / "seed_{seed}"),
            "--checkpoints",
            str(folder / "checkpoints" / "seed_{seed}"),
        ],
        cwd=folder,
        env=env,
        capture_output=True,
        text=True,
    )
    seconds = time.perf_counter() - started
    if done.returncode != 0:
        raise SystemExit(f"train_coop failed in {folder}:\n{done.stderr[-3000:]}")
    return seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--profile", type=Path, default=ROOT / "profiles" / "demo.yaml")
    parser.add_argument("--scenario", default="discovery")
    parser.add_argument("--seeds", type=int, default=2)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--iterations", type=int, default=30)
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--address", default=None, help="a Ray cluster; default: local Ray")
    parser.add_argument("--out", type=Path, help="CSV of the measured times")
    args = parser.parse_args()
    if not args.profile.is_file():
        raise InputError(f"profile not found: {args.profile}")
    for name in ("seeds", "workers", "iterations", "repeats"):
        if getattr(args, name) < 1:
            raise InputError(f"invalid --{name}={getattr(args, name)} (must be >= 1)")
    base = applied(ROOT / "params.yaml", args.profile)
    base["seeds"] = list(range(args.seeds))
    base["schedule"]["cooperative_iterations"] = args.iterations
    try:
        parse_params(base)
    except ValueError as err:
        raise InputError(f"{args.profile}: {err}") from None
    if args.scenario not in base["scenarios"]:
        raise InputError(f"{args.profile}: no section scenarios.{args.scenario}")

    times: dict[int, list[float]] = {1: [], args.workers: []}
    with tempfile.TemporaryDirectory(prefix="advcomm-parallel-") as scratch:
        for repeat in range(args.repeats):
            for workers in times:
                folder = Path(scratch) / f"{repeat}-{workers}"
                params = write_params(folder, base, workers, args.address)
                times[workers].append(timed_stage(folder, params, args.scenario))
                print(f"round {repeat + 1}, {workers} worker(s): {times[workers][-1]:.1f} s")
    one, many = (statistics.median(times[w]) for w in times)
    print(
        f"train_coop, {args.scenario}, {args.seeds} seeds x {args.iterations} iterations "
        f"({args.profile.name}): 1 worker {one:.1f} s, {args.workers} workers {many:.1f} s, "
        f"speed-up {one / many:.2f}x; the {args.seeds} seeds side by side took "
        f"{many / (one / args.seeds):.2f}x one seed's share of the run in turn"
    )
    if args.out:
        with args.out.open("w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(["date", "machine", "cpus", "seeds", "iterations", "workers", "s"])
            for workers, measured in times.items():
                for seconds in measured:
                    writer.writerow(
                        [
                            date.today(),
                            platform.machine(),
                            os.cpu_count(),
                            args.seeds,
                            args.iterations,
                            workers,
                            round(seconds, 1),
                        ]
                    )


if __name__ == "__main__":
    run(main)
