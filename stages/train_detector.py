"""Stage train_detector: learn cooperative communication from the team's message log.

Trained on the cooperative-only log (no adversary ever seen, thesis 6.1.3), once per seed.
A second, spatial-only detector with a one-step window is trained for the W=1 vs W>1
ablation (when the detector kind has a one-step form: the z-score of message changes has
none).
"""

from __future__ import annotations

import time
from pathlib import Path

import mlflow

from advcomm.cli import InputError, run, stage_args, stage_parser
from advcomm.detection import make_detector
from advcomm.messages import MessageLogError, read_log
from advcomm.params import Params
from advcomm.seed_jobs import SeedJob, run_per_seed
from advcomm.tracking import stage_run, tracking_uri


def detectors_of(params: Params) -> dict:
    """File name -> untrained detector: the configured one and, where it has one, its
    W=1 form."""
    d = params.detection
    try:
        detectors = {
            "detector.pt": make_detector(d.detector, **d.detector_params(seed=params.seed))
        }
    except ValueError as err:
        raise InputError(str(err)) from None
    try:  # the W=1 ablation, for detectors that have a spatial-only form
        detectors["detector_w1.pt"] = make_detector(
            d.detector, **d.detector_params(seed=params.seed, window=1)
        )
    except ValueError:
        print(f"note: {d.detector} has no W=1 form; the spatial ablation is skipped")
    return detectors


def check(job: SeedJob) -> None:
    detectors_of(job.params)
    try:
        log = read_log(job.args.log)
    except MessageLogError as err:
        raise InputError(str(err)) from None
    window = job.params.detection.window
    if window > log.n_steps:
        raise InputError(f"detection.window={window} exceeds the log's {log.n_steps} steps")


def fit(job: SeedJob) -> None:
    d = job.params.detection
    log = read_log(job.args.log)
    tags = {"scenario": job.args.scenario, "agent_type": "cooperative", "detector": d.detector}
    with stage_run(tracking_uri(), "train_detector", d.model_dump(), tags):
        job.out.mkdir(parents=True, exist_ok=True)
        for name, detector in detectors_of(job.params).items():
            started = time.perf_counter()
            detector.fit(
                log.messages,
                log.adjacency,
                epochs=d.epochs,
                lr=d.lr,
                batch_size=d.batch_size,
                seed=job.seed,
            )
            mlflow.log_metric(f"{Path(name).stem}_fit_seconds", time.perf_counter() - started)
            detector.save(job.out / name)


def reuse_keys(scenario: str) -> tuple[str, ...]:
    """The params a seed's result depends on: dvc.yaml's for this stage, less seeds."""
    return ("detection",)


def main() -> None:
    parser = stage_parser(__doc__)
    parser.add_argument("--log", type=Path, required=True, help="a seed's cooperative log")
    parser.add_argument("--out", type=Path, required=True, help="a seed's detector folder")
    args, params = stage_args(parser)
    keys = reuse_keys(args.scenario)
    run_per_seed("train_detector", args, params, fit, params_keys=keys, check=check)


if __name__ == "__main__":
    run(main)
