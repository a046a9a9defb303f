"""Seeds side by side against seeds in turn: the speed-up of N workers over 1, one run.

The stage ``train_coop`` trains ``--seeds`` seeds on ``params.yaml`` with ``--profile``
merged on (the demo profile by default) and ``--iterations`` cooperative iterations,
twice in fresh folders: with ``parallel.workers: 1`` (the seeds one after another, in the
stage's process) and with ``parallel.workers: --workers`` (forked children of the
stage's process, or Ray tasks on the cluster at ``--address``; ``local``: a fresh local
Ray). Each is timed from the stage's launch to its exit, so the fan-out's start-up counts
against the parallel run. The two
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


def stage_params(args: argparse.Namespace) -> dict:
    """The raw params the timed stage runs on: ``--profile`` merged onto params.yaml, with
    ``--seeds`` seeds and ``--iterations`` cooperative iterations, checked first."""
    if not args.profile.is_file():
        raise InputError(f"profile not found: {args.profile}")
    for name in ("seeds", "iterations", "repeats"):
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
    return base


def timed_rounds(
    arm: str, arms: dict, base: dict, args: argparse.Namespace
) -> dict[object, list[float]]:
    """``train_coop`` timed in a fresh folder per arm (``arms``: its name -> the
    ``parallel`` workers and address it runs with), the arms interleaved for ``--repeats``
    rounds; ``arm`` names what the arms differ in."""
    times: dict[object, list[float]] = {name: [] for name in arms}
    with tempfile.TemporaryDirectory(prefix="advcomm-timing-") as scratch:
        for repeat in range(args.repeats):
            for index, (name, (workers, address)) in enumerate(arms.items()):
                folder = Path(scratch) / f"{repeat}-{index}"
                params = write_params(folder, base, workers, address)
                times[name].append(timed_stage(folder, params, args.scenario))
                print(f"round {repeat + 1}, {arm} {name}: {times[name][-1]:.1f} s")
    return times


def write_times(path: Path, arm: str, times: dict, args: argparse.Namespace) -> None:
    """The measured times as CSV, a row per run; ``arm`` names what ``times`` is keyed by."""
    with path.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["date", "machine", "cpus", "seeds", "iterations", arm, "s"])
        for key, measured in times.items():
            for seconds in measured:
                row = [date.today(), platform.machine(), os.cpu_count(), args.seeds]
                writer.writerow([*row, args.iterations, key, round(seconds, 1)])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--profile", type=Path, default=ROOT / "profiles" / "demo.yaml")
    parser.add_argument("--scenario", default="discovery")
    parser.add_argument("--seeds", type=int, default=2)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--iterations", type=int, default=30)
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--address", default=None, help="a Ray cluster; default: forked processes")
    parser.add_argument("--out", type=Path, help="CSV of the measured times")
    args = parser.parse_args()
    if args.workers < 1:
        raise InputError(f"invalid --workers={args.workers} (must be >= 1)")
    base = stage_params(args)

    arms = {workers: (workers, args.address) for workers in (1, args.workers)}
    times = timed_rounds("workers", arms, base, args)
    one, many = (statistics.median(times[w]) for w in times)
    print(
        f"train_coop, {args.scenario}, {args.seeds} seeds x {args.iterations} iterations "
        f"({args.profile.name}): 1 worker {one:.1f} s, {args.workers} workers {many:.1f} s, "
        f"speed-up {one / many:.2f}x; the {args.seeds} seeds side by side took "
        f"{many / (one / args.seeds):.2f}x one seed's share of the run in turn"
    )
    if args.out:
        write_times(args.out, "workers", times, args)


if __name__ == "__main__":
    run(main)
