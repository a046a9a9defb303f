"""Stage score: every agent's anomaly score under the trained detector (thesis H3).

Writes, per seed, the Table 6.3 / 6.10 row of one agent type (mean ± std score per agent)
and what the thesis lacks: agent-level ROC-AUC and the true/false positive rates of the
thesis's threshold rule and of the robust rule, for W>1 and for the spatial-only W=1
detector. In a team of several roles the rates are read once more against the role
the adversary impersonates (``own_role``: the scenario's ``adversary_template``).
"""

from __future__ import annotations

import json
from pathlib import Path

from advcomm.cli import logged_types, run, stage_args, stage_parser
from advcomm.detection import TemporalDetector
from advcomm.evaluation.detection import detection_rates, own_role_rates, score_cells
from advcomm.evaluation.roles import several_roles
from advcomm.messages import MessageLog, read_log
from advcomm.scenarios import scenario_card
from advcomm.seed_jobs import SeedJob, run_per_seed
from advcomm.validation import InputFileError

RULES = ("mean_std", "median_mad")


def detectors_in(folder: Path) -> dict[str, TemporalDetector]:
    detectors = {"temporal": TemporalDetector.load(folder / "detector.pt")}
    if (folder / "detector_w1.pt").is_file():  # the W=1 ablation, if trained
        detectors["spatial_w1"] = TemporalDetector.load(folder / "detector_w1.pt")
    return detectors


def impersonated(log: MessageLog, path: Path) -> str | None:
    """The role the log's adversaries impersonate where its team has several roles (its
    scenario's ``adversary_template``), None where it has one."""
    if not several_roles(log.roles):
        return None
    if "scenario" not in log.metadata:
        raise InputFileError(f"{path}: a team of several roles, but no scenario in its metadata")
    return scenario_card(log.metadata["scenario"]).adversary_template


def check(job: SeedJob) -> None:
    impersonated(read_log(job.args.log), job.args.log)
    detectors_in(job.args.detectors)


def score(job: SeedJob) -> None:
    args = job.args
    log = read_log(args.log)
    threshold = job.params.detection.filter.threshold_std
    template = impersonated(log, args.log)
    result = {"agent_type": args.agent_type, "roles": list(log.roles), "detectors": {}}
    for name, detector in detectors_in(args.detectors).items():
        scores = detector.score_agents(log)
        result["detectors"][name] = {
            "window": detector.window,
            "scores": score_cells(scores, log.roles),
            "rates": {rule: detection_rates(scores, log.roles, threshold, rule) for rule in RULES},
        }
        if template is not None:
            result["detectors"][name]["own_role"] = own_role_rates(
                scores, log.roles, template, threshold, RULES
            )
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=2) + "\n")


def reuse_keys(scenario: str = "") -> tuple[str, ...]:
    """The params a seed's result depends on: dvc.yaml's for this stage, less seeds."""
    return ("detection.filter",)


def main() -> None:
    parser = stage_parser(__doc__, scenario=False, agent_type=True)
    parser.add_argument("--log", type=Path, required=True, help="a seed's message log")
    parser.add_argument("--detectors", type=Path, required=True, help="a seed's detector folder")
    parser.add_argument("--out", type=Path, required=True, help="a seed's scores JSON")
    args, params = stage_args(parser, logged_types)
    run_per_seed("score", args, params, score, params_keys=reuse_keys(), check=check)


if __name__ == "__main__":
    run(main)
