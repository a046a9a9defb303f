"""What `make reproduce` will cost on this machine, printed before it trains.

The thesis profile trains for days on a CPU, so `make reproduce` says so first: the wall
time projected from a committed `make time-thesis` measurement (its per-stage CSV under
benchmarks/results/), each training stage re-projected to params.yaml's own iteration
and epoch counts with the benchmark's rule (``StageTime.projected_s``), and the machine
the measurement comes from beside this one, since no other is measured; then the faster
target, `make reproduce-cpu`, with the wall time its committed run measured.

Usage: python tools/projected_time.py
"""

from __future__ import annotations

import csv
import os
import platform
import sys
from dataclasses import dataclass
from pathlib import Path

from committed_run import ROOT, committed_run, shown
from readme_results import ResultsError

from advcomm.cli import InputError, load_params
from advcomm.devices import resolve_device
from advcomm.engine import worker_count
from advcomm.params import Params

sys.path.insert(0, str(ROOT / "benchmarks"))
from thesis_time import TRAINING_COUNTS, StageTime, training_count


@dataclass(frozen=True)
class Measurement:
    """A committed `make time-thesis` CSV and the machine it was measured on (its README
    entry, "The thesis profile: `make reproduce`")."""

    csv: Path
    device: str
    machine: str


# one per device measured; `make time-thesis` on another machine adds its CSV here
MEASUREMENTS = (
    Measurement(
        ROOT / "benchmarks" / "results" / "thesis_time_cpu2.csv",
        "cpu",
        "2 CPU cores (Intel Xeon, 23 GiB), no GPU, 2026-12-13, before two later speed-ups "
        "(one torch thread, omniscient training without re-scoring)",
    ),
)


def stage_times(path: Path, params: Params) -> list[StageTime]:
    """The measured stages, training and detector stages re-projected to ``params``."""
    with path.open(newline="") as f:
        rows = list(csv.DictReader(f))
    times = []
    for row in rows:
        try:
            timed = StageTime(
                row["stage"],
                float(row["measured_s"]),
                row["unit"],
                int(row["measured_units"]),
                int(row["thesis_units"]),
                float(row["per_unit_s"]),
            )
        except KeyError as err:
            raise ValueError(f"{shown(path)}: no column {err}") from None
        base = timed.stage.split("@")[0]
        if base in TRAINING_COUNTS:
            timed.thesis_units = training_count(params, timed.stage)
        elif base == "train_detector":
            timed.thesis_units = params.detection.epochs
        times.append(timed)
    return times


def this_machine(device: str) -> str:
    """Cores, CPU model and GPU, as the measurement's machine is described."""
    cpu = platform.processor() or platform.machine()
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.is_file():
        models = [
            line for line in cpuinfo.read_text().splitlines() if line.startswith("model name")
        ]
        cpu = models[0].split(":", 1)[1].strip() if models else cpu
    gpu = "no GPU"
    if device == "cuda":
        import torch  # resolve_device has imported it already

        gpu = f"GPU {torch.cuda.get_device_name(0)}"
    return f"{len(os.sched_getaffinity(0))} CPU cores ({cpu}), {gpu}"


def projection(params: Params) -> list[str]:
    """The lines `make reproduce` prints before `dvc repro`."""
    device = resolve_device(params.device)
    measurement = next((m for m in MEASUREMENTS if m.device == device), MEASUREMENTS[0])
    times = stage_times(measurement.csv, params)
    one_seed = sum(t.projected_s for t in times) / 3600
    seeds = len(params.seeds)
    workers = min(worker_count(params.parallel), seeds)
    lines = [
        f"make reproduce: the thesis profile (params.yaml), seeds: {seeds}, "
        f"device {params.device} -> {device}",
        f"  projected wall time here: {one_seed:.1f} h for one seed; {one_seed * seeds:.1f} h "
        f"for its {seeds} seeds one after another"
        + (
            f" (parallel.workers runs up to {workers} at once, which shortens it)"
            if workers > 1
            else ""
        ),
        f"  based on: {shown(measurement.csv)} ({len(times)} stages timed one at a time, "
        f"training projected to params.yaml's counts), measured on {measurement.machine}",
        f"  this machine: {this_machine(device)}",
    ]
    if measurement.device != device:
        lines.append(
            f"  no measurement on {device} is committed, so this is the {measurement.device}'s "
            "time; `make time-thesis` measures this machine"
        )
    return [*lines, f"faster: {committed_run().faster_target()}"]


def main() -> None:
    """A missing or broken committed file is one line on stderr and exit code 2 (the
    tools' contract for bad input), before `make reproduce` starts `dvc repro`."""
    try:
        lines = projection(load_params(ROOT / "params.yaml"))
    except (ResultsError, InputError, OSError, ValueError) as err:
        print(f"projected_time: {err}", file=sys.stderr)
        sys.exit(2)
    print("\n".join(lines), flush=True)


if __name__ == "__main__":
    main()
