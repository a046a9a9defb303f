"""Wall time of the thesis profile on this machine, measured stage by stage.

A full thesis run takes many hours on a CPU, so this measures it in parts: the real DAG
runs in a throw-away copy (``tools/scratch_copy.sh``) on ``params.yaml`` with
``profiles/timing.yaml`` applied, which cuts only the training iteration counts and the
detector epochs. Every size that sets the cost of one unit (environments, steps,
episodes, networks, PPO minibatches, windows) stays the thesis's, so:

- the message-log, statistics, scoring, rollout, table and report stages run at thesis
  size and their measured wall time is their thesis time;
- a training stage's thesis time is its measured wall time plus the iterations it skipped
  times its own per-iteration time (the spacing of its per-iteration MLflow metrics, which
  leaves out start-up and the first iteration's warm-up);
- ``train_detector``'s is its wall time plus the skipped epochs times the per-epoch fit
  time it logged (``*_fit_seconds`` / epochs).

Stages run one at a time in ``dvc repro`` order (``dvc repro --single-item``), each timed
from its launch to its exit, so DVC's own overhead is included. The target counts are read
from the unmodified ``params.yaml``. The timing profile runs one seed, so the projection
is the time of one seed; the summary also states it for every seed of ``params.yaml`` run
one after another (``parallel.workers`` seeds at a time divide the training stages' share).
Prints a Markdown table and writes it as CSV.
"""

from __future__ import annotations

import argparse
import csv
import os
import re
import subprocess
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import yaml
from mlflow.tracking import MlflowClient

from advcomm.cli import InputError, load_params, run
from advcomm.params import Params, parse_params
from advcomm.profiles import applied
from advcomm.tracking import EXPERIMENT

ROOT = Path(__file__).resolve().parents[1]
DAG_EDGE = re.compile(r'^"([^"]+)" -> "([^"]+)";', re.MULTILINE)
TRAINING_COUNTS = {
    "train_coop": "cooperative_iterations",
    "train_adversary": "adversary_iterations",
    "train_omniscient": "omniscient_iterations",
    "train_adaptive": "adaptive_iterations",
}


def training_count(params: Params, stage: str) -> int:
    """A training stage's iteration count: its scenario's own (``scenarios.<s>.schedule``)
    where it has one, else ``schedule``'s. The scenario is the stage's item up to any
    ``-``, as DVC names ``foreach`` and ``matrix`` items."""
    base, _, item = stage.partition("@")
    scenario = item.split("-")[0]
    schedule = params.schedule_of(scenario) if scenario in params.scenarios else params.schedule
    return getattr(schedule, TRAINING_COUNTS[base])


@dataclass
class StageTime:
    stage: str
    measured_s: float
    unit: str = ""
    measured_units: int = 0
    thesis_units: int = 0
    per_unit_s: float = 0.0

    @property
    def projected_s(self) -> float:
        return self.measured_s + (self.thesis_units - self.measured_units) * self.per_unit_s


def dag(copy: Path) -> tuple[list[str], dict[str, set[str]]]:
    """The DAG's stages in ``dvc.yaml`` order, and the stages each one needs."""

    def dvc(*args: str) -> str:
        return subprocess.run(
            ["dvc", *args], cwd=copy, capture_output=True, text=True, check=True
        ).stdout

    stages = dvc("stage", "list", "--name-only").split()
    needs: dict[str, set[str]] = {s: set() for s in stages}
    for upstream, downstream in DAG_EDGE.findall(dvc("dag", "--dot")):
        needs[downstream].add(upstream)
    return stages, needs


def run_order(stages: list[str], needs: dict[str, set[str]], only: set[str]) -> list[str]:
    """Dependencies first, otherwise in ``dvc.yaml`` order; with ``only`` (stage names
    before ``@``), just those stages and what they need. (``dvc repro --dry`` cannot give
    the order: it stops at the first stage whose inputs do not exist yet.)"""
    wanted = {s for s in stages if not only or s.split("@")[0] in only}
    frontier = list(wanted)
    while frontier:
        for upstream in needs[frontier.pop()] - wanted:
            wanted.add(upstream)
            frontier.append(upstream)
    order: list[str] = []
    while len(order) < len(wanted):
        order.append(next(s for s in stages if s in wanted - set(order) and needs[s] <= set(order)))
    return order


def run_stage(copy: Path, stage: str, logs: Path) -> float:
    """Seconds from launching ``dvc repro --single-item stage`` to its exit."""
    log = logs / f"{stage.replace('@', '_')}.log"
    started = time.perf_counter()
    with log.open("w") as out:
        done = subprocess.run(
            ["dvc", "repro", "--single-item", stage], cwd=copy, stdout=out, stderr=out
        )
    seconds = time.perf_counter() - started
    if done.returncode != 0:
        raise SystemExit(f"stage {stage} failed (exit {done.returncode}); see {log}")
    return seconds


def iteration_seconds(client: MlflowClient, run_id: str) -> tuple[int, float]:
    """(iterations, seconds per iteration) from the timestamps of the per-iteration metric."""
    history = sorted(client.get_metric_history(run_id, "cooperative_return"), key=lambda m: m.step)
    if len(history) < 2:
        raise SystemExit(f"run {run_id} logged {len(history)} iterations; need at least 2")
    # the first metric lands after iteration 1 (start-up, warm-up): count from there
    spacing_ms = history[-1].timestamp - history[0].timestamp
    intervals = len(history) - 1
    return len(history), spacing_ms / 1000 / intervals


def fit_seconds_per_epoch(client: MlflowClient, run_id: str, epochs: int) -> float:
    """Per-epoch fit time of all detectors the run trained (main and W=1 ablation)."""
    metrics = client.get_run(run_id).data.metrics
    return sum(v for k, v in metrics.items() if k.endswith("_fit_seconds")) / epochs


def describe(
    timed: StageTime, run_ids: list[str], client: MlflowClient, thesis: Params, copy: Params
) -> StageTime:
    """Attach the unit, the measured and thesis counts and the per-unit time of a stage."""
    base = timed.stage.split("@")[0]
    if base in TRAINING_COUNTS and run_ids:
        timed.unit = "iteration"
        timed.measured_units, timed.per_unit_s = iteration_seconds(client, run_ids[0])
        timed.thesis_units = training_count(thesis, timed.stage)
    elif base == "train_detector" and run_ids:
        timed.unit = "epoch"
        timed.measured_units = copy.detection.epochs
        timed.thesis_units = thesis.detection.epochs
        timed.per_unit_s = fit_seconds_per_epoch(client, run_ids[0], copy.detection.epochs)
    return timed


def new_runs(client: MlflowClient, seen: set[str]) -> list[str]:
    """The seed runs (``seed`` tag) a stage logged since the last call."""
    experiment = client.get_experiment_by_name(EXPERIMENT)
    if experiment is None:
        return []
    runs = client.search_runs([experiment.experiment_id])
    ids = [r.info.run_id for r in runs if "seed" in r.data.tags]
    fresh = [i for i in ids if i not in seen]
    seen.update(fresh)
    return fresh


def write_csv(path: Path, rows: list[StageTime]) -> None:
    with path.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=[*StageTime.__dataclass_fields__, "projected_s"])
        writer.writeheader()
        writer.writerows({**asdict(r), "projected_s": round(r.projected_s, 1)} for r in rows)


def summary(rows: list[StageTime], seeds: int) -> str:
    """Markdown: stages grouped by kind and scenario, then the totals."""
    groups: dict[str, list[StageTime]] = {}
    for r in rows:
        base, _, item = r.stage.partition("@")
        scenario = item.split("-")[0] if item else "all"
        groups.setdefault(f"{base} ({scenario})", []).append(r)
    lines = [
        "| stages | n | measured (min) | per unit (s) | thesis (min) |",
        "|---|---|---|---|---|",
    ]
    for name, members in groups.items():
        units = {f"{m.per_unit_s:.1f}/{m.unit}" for m in members if m.unit}
        lines.append(
            f"| {name} | {len(members)} | {sum(m.measured_s for m in members) / 60:.1f} | "
            f"{', '.join(sorted(units)) or '-'} | "
            f"{sum(m.projected_s for m in members) / 60:.1f} |"
        )
    measured = sum(r.measured_s for r in rows) / 3600
    projected = sum(r.projected_s for r in rows) / 3600
    lines.append(f"| **all** | {len(rows)} | {measured * 60:.1f} | | {projected * 60:.1f} |")
    lines.append(
        f"\nthesis profile: {projected:.1f} h projected for one seed ({measured:.2f} h "
        f"measured); its {seeds} seeds one after another: {projected * seeds:.1f} h"
    )
    return "\n".join(lines)


def check_profile(profile: Path, only: set[str]) -> Params:
    """The timing params, validated before anything runs."""
    if not (ROOT / profile).is_file():
        raise InputError(f"profile not found: {profile}")
    try:
        timing = parse_params(applied(ROOT / "params.yaml", ROOT / profile))
    except ValueError as err:
        raise InputError(f"{profile}: {err}") from None
    for count in TRAINING_COUNTS.values():  # a per-iteration time needs two iterations
        if getattr(timing.schedule, count) < 2:
            raise InputError(f"{profile}: schedule.{count} must be >= 2 to time iterations")
    known = {s.split("@")[0] for s in yaml.safe_load((ROOT / "dvc.yaml").read_text())["stages"]}
    if only - known:
        raise InputError(f"--only: unknown stage {sorted(only - known)[0]!r}")
    return timing


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dest", type=Path, help="where the copy runs (default: a temp dir)")
    parser.add_argument("--profile", type=Path, default=Path("profiles/timing.yaml"))
    parser.add_argument("--out", type=Path, default=Path("thesis_time.csv"))
    parser.add_argument(
        "--only", nargs="*", default=[], help="stage names (e.g. train_coop) and what they need"
    )
    args = parser.parse_args()
    thesis = load_params(ROOT / "params.yaml")
    timing = check_profile(args.profile, set(args.only))
    copy = args.dest or Path(tempfile.mkdtemp(prefix="advcomm-timing-"))
    subprocess.run(
        [str(ROOT / "tools" / "scratch_copy.sh"), str(copy), str(args.profile)], check=True
    )
    os.environ["MLFLOW_TRACKING_URI"] = f"sqlite:///{copy / 'mlflow.db'}"
    client = MlflowClient(os.environ["MLFLOW_TRACKING_URI"])
    logs = copy / "timing-logs"
    logs.mkdir(exist_ok=True)
    seen: set[str] = set()
    rows: list[StageTime] = []
    for stage in run_order(*dag(copy), set(args.only)):
        seconds = run_stage(copy, stage, logs)
        timed = describe(StageTime(stage, seconds), new_runs(client, seen), client, thesis, timing)
        rows.append(timed)
        write_csv(args.out, rows)  # an interrupted run keeps what it measured
        print(f"{stage}: {seconds:.1f} s -> {timed.projected_s:.1f} s", flush=True)
    print(summary(rows, len(thesis.seeds)))
    print(f"per-stage CSV: {args.out}; run in {copy}")


if __name__ == "__main__":
    run(main)
