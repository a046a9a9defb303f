"""Stage train_detector: learn cooperative communication from the team's message log.

Trained on the cooperative-only log (no adversary ever seen, thesis 6.1.3). A second,
spatial-only detector with a one-step window is trained for the W=1 vs W>1 ablation
(when the detector kind has a one-step form: the z-score of message changes has none).
"""

from __future__ import annotations

import time
from pathlib import Path

import mlflow

from advcomm.cli import InputError, run, stage_args, stage_parser
from advcomm.detection import make_detector
from advcomm.messages import MessageLogError, read_log
from advcomm.tracking import stage_run, tracking_uri


def main() -> None:
    parser = stage_parser(__doc__)
    parser.add_argument("--log", type=Path, required=True, help="cooperative message log")
    parser.add_argument("--out", type=Path, required=True, help="detector folder")
    args, params = stage_args(parser)
    d = params.detection
    try:
        log = read_log(args.log)
        detectors = {
            "detector.pt": make_detector(d.detector, **d.detector_params(seed=params.seed))
        }
    except (MessageLogError, ValueError) as err:
        raise InputError(str(err)) from None
    try:  # the W=1 ablation, for detectors that have a spatial-only form
        detectors["detector_w1.pt"] = make_detector(
            d.detector, **d.detector_params(seed=params.seed, window=1)
        )
    except ValueError:
        print(f"note: {d.detector} has no W=1 form; the spatial ablation is skipped")
    if d.window > log.n_steps:
        raise InputError(f"detection.window={d.window} exceeds the log's {log.n_steps} steps")

    uri = tracking_uri()
    tags = {"scenario": args.scenario, "agent_type": "cooperative", "detector": d.detector}
    with stage_run(
        uri, "train_detector", d.model_dump(), tags, run_name=f"train_detector:{args.scenario}"
    ):
        args.out.mkdir(parents=True, exist_ok=True)
        for name, detector in detectors.items():
            started = time.perf_counter()
            detector.fit(
                log.messages,
                log.adjacency,
                epochs=d.epochs,
                lr=d.lr,
                batch_size=d.batch_size,
                seed=params.seed,
            )
            mlflow.log_metric(f"{Path(name).stem}_fit_seconds", time.perf_counter() - started)
            detector.save(args.out / name)


if __name__ == "__main__":
    run(main)
