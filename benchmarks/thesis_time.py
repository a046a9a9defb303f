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
from the unmodified ``params.yaml``. Prints a Markdown table and writes it as CSV.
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

from mlflow.tracking import MlflowClient

from advcomm.cli import load_params
from advcomm.params import Params
from advcomm.tracking import EXPERIMENT

ROOT = Path(__file__).resolve().parents[1]
DAG_EDGE = re.compile(r'^"([^"]+)" -> "([^"]+)";', re.MULTILINE)
TRAINING_COUNTS = {
    "train_coop": "cooperative_iterations",
    "train_adversary": "adversary_iterations",
    "train_omniscient": "omniscient_iterations",
}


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


def stage_order(copy: Path) -> list[str]:
    """Every stage of the DAG, dependencies first, otherwise in ``dvc.yaml`` order.

    (``dvc repro --dry`` stops at the first stage whose inputs do not exist yet.)
    """

    def dvc(*args: str) -> str:
        return subprocess.run(
            ["dvc", *args], cwd=copy, capture_output=True, text=True, check=True
        ).stdout

    stages = dvc("stage", "list", "--name-only").split()
    needs: dict[str, set[str]] = {s: set() for s in stages}
    for upstream, downstream in DAG_EDGE.findall(dvc("dag", "--dot")):
        needs[downstream].add(upstream)
    order: list[str] = []
    while len(order) < len(stages):
        ready = next(s for s in stages if s not in order and needs[s] <= set(order))
        order.append(ready)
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
        timed.thesis_units = getattr(thesis.schedule, TRAINING_COUNTS[base])
    elif base == "train_detector" and run_ids:
        timed.unit = "epoch"
        timed.measured_units = copy.detection.epochs
        timed.thesis_units = thesis.detection.epochs
        timed.per_unit_s = fit_seconds_per_epoch(client, run_ids[0], copy.detection.epochs)
    return timed


def new_runs(client: MlflowClient, seen: set[str]) -> list[str]:
    experiment = client.get_experiment_by_name(EXPERIMENT)
    if experiment is None:
        return []
    ids = [r.info.run_id for r in client.search_runs([experiment.experiment_id])]
    fresh = [i for i in ids if i not in seen]
    seen.update(fresh)
    return fresh


def write_csv(path: Path, rows: list[StageTime]) -> None:
    with path.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=[*StageTime.__dataclass_fields__, "projected_s"])
        writer.writeheader()
        writer.writerows({**asdict(r), "projected_s": round(r.projected_s, 1)} for r in rows)


def summary(rows: list[StageTime]) -> str:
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
    lines.append(f"\nthesis profile: {projected:.1f} h projected ({measured:.2f} h measured)")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dest", type=Path, help="where the copy runs (default: a temp dir)")
    parser.add_argument("--profile", default="profiles/timing.yaml")
    parser.add_argument("--out", type=Path, default=Path("thesis_time.csv"))
    args = parser.parse_args(argv)
    thesis = load_params(ROOT / "params.yaml")
    copy = args.dest or Path(tempfile.mkdtemp(prefix="advcomm-timing-"))
    subprocess.run([str(ROOT / "tools" / "scratch_copy.sh"), str(copy), args.profile], check=True)
    os.environ["MLFLOW_TRACKING_URI"] = f"sqlite:///{copy / 'mlflow.db'}"
    client = MlflowClient(os.environ["MLFLOW_TRACKING_URI"])
    logs = copy / "timing-logs"
    logs.mkdir(exist_ok=True)
    copy_params = load_params(copy / "params.yaml")
    for count in TRAINING_COUNTS.values():  # a per-iteration time needs two iterations
        if getattr(copy_params.schedule, count) < 2:
            raise SystemExit(f"{args.profile}: schedule.{count} must be >= 2 to time iterations")
    seen: set[str] = set()
    rows: list[StageTime] = []
    for stage in stage_order(copy):
        seconds = run_stage(copy, stage, logs)
        timed = describe(
            StageTime(stage, seconds), new_runs(client, seen), client, thesis, copy_params
        )
        rows.append(timed)
        write_csv(args.out, rows)  # an interrupted run keeps what it measured
        print(f"{stage}: {seconds:.1f} s -> {timed.projected_s:.1f} s", flush=True)
    print(summary(rows))
    print(f"per-stage CSV: {args.out}; run in {copy}")


if __name__ == "__main__":
    main()
