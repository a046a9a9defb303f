"""Stage score: every agent's anomaly score under the trained detector (thesis H3).

Writes the Table 6.3 / 6.10 row of one agent type (mean ± std score per agent) and what
the thesis lacks: agent-level ROC-AUC and the true/false positive rates of the thesis's
threshold rule and of the robust rule, for W>1 and for the spatial-only W=1 detector.
"""

from __future__ import annotations

import json
from pathlib import Path

from advcomm.cli import logged_types, run, stage_args, stage_parser
from advcomm.detection import TemporalDetector
from advcomm.evaluation.detection import detection_rates, score_cells
from advcomm.messages import read_log

RULES = ("mean_std", "median_mad")


def main() -> None:
    parser = stage_parser(__doc__, scenario=False, agent_type=True)
    parser.add_argument("--log", type=Path, required=True)
    parser.add_argument("--detectors", type=Path, required=True, help="train_detector folder")
    parser.add_argument("--out", type=Path, required=True, help="scores JSON")
    args, params = stage_args(parser, logged_types)
    log = read_log(args.log)
    detectors = {"temporal": TemporalDetector.load(args.detectors / "detector.pt")}
    if (args.detectors / "detector_w1.pt").is_file():  # the W=1 ablation, if trained
        detectors["spatial_w1"] = TemporalDetector.load(args.detectors / "detector_w1.pt")

    threshold = params.detection.filter.threshold_std
    result = {"agent_type": args.agent_type, "roles": list(log.roles), "detectors": {}}
    for name, detector in detectors.items():
        scores = detector.score_agents(log)
        result["detectors"][name] = {
            "window": detector.window,
            "scores": score_cells(scores, log.roles),
            "rates": {rule: detection_rates(scores, log.roles, threshold, rule) for rule in RULES},
        }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    run(main)
