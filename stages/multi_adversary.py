"""Stage multi_adversary: k malicious agents join the team, filter off and on (thesis H6).

One run per k in ``scenarios.<scenario>.multi_adversaries`` (any k works), once per seed
with that seed's malicious policy and detector.

All adversaries share the trained malicious policy and act independently. Beyond the
thesis: the detection rates of the thesis rule and of the robust rule at this k, which
show where mean ± std breaks once adversaries are the majority.
"""

from __future__ import annotations

import json
from pathlib import Path

from advcomm.cli import run, stage_args, stage_parser
from advcomm.detection import TemporalDetector
from advcomm.evaluation.detection import detection_rates
from advcomm.evaluation.returns import episode_returns
from advcomm.evaluation.roles import is_adversary
from advcomm.messages import MessageLog, write_log
from advcomm.params import Params
from advcomm.rollouts.record import message_log
from advcomm.seed_jobs import SeedJob, run_per_seed
from advcomm.training.policy_file import load_policy

RULES = ("mean_std", "median_mad")


def check(job: SeedJob) -> None:
    load_policy(job.args.malicious_policy)
    TemporalDetector.load(job.args.detector)


def runs(job: SeedJob) -> None:
    """Every k of the scenario, filter off and on: ``<out>/<k>.json``, and the logs
    ``<k>.npz`` and ``<k>_filtered.npz`` (the defences stage's ``none`` and ``filter``)."""
    args, params = job.args, job.params
    detector = TemporalDetector.load(args.detector)
    args.out.mkdir(parents=True, exist_ok=True)
    for k in params.scenarios[args.scenario].multi_adversaries:
        summary, unfiltered, filtered = multi_adversary_run(
            params, args.scenario, k, args.malicious_policy, args.detector, detector
        )
        write_log(args.out / f"{k}.npz", unfiltered)
        write_log(args.out / f"{k}_filtered.npz", filtered)
        (args.out / f"{k}.json").write_text(json.dumps(summary, indent=2) + "\n")


def reuse_keys(scenario: str) -> tuple[str, ...]:
    """The params a seed's result depends on: dvc.yaml's for this stage, less seeds."""
    return ("collect", "detection.filter", f"scenarios.{scenario}")


def main() -> None:
    parser = stage_parser(__doc__)
    parser.add_argument("--malicious-policy", type=Path, required=True)
    parser.add_argument("--detector", type=Path, required=True)
    parser.add_argument("--out", type=Path, required=True, help="a seed's folder")
    args, params = stage_args(parser)
    keys = reuse_keys(args.scenario)
    run_per_seed("multi_adversary", args, params, runs, params_keys=keys, check=check)


def multi_adversary_run(
    params: Params,
    scenario: str,
    k: int,
    policy: Path,
    detector_path: Path,
    detector: TemporalDetector,
) -> tuple[dict, MessageLog, MessageLog]:
    """Returns and detection rates with k adversaries, and the filter-off and -on logs."""
    common = dict(
        params=params, scenario=scenario, agent_type="malicious", policy=policy, n_adversaries=k
    )
    unfiltered = message_log(**common)
    filtered = message_log(**common, detector=detector_path, window=detector.window)
    scores = detector.score_agents(unfiltered)
    threshold = params.detection.filter.threshold_std
    summary = {
        "adversaries": k,
        "team_size": int((~is_adversary(unfiltered.roles)).sum()),
        "with_filtering": episode_returns(filtered),
        "without_filtering": episode_returns(unfiltered),
        "rates": {
            rule: detection_rates(scores, unfiltered.roles, threshold, rule) for rule in RULES
        },
    }
    return summary, unfiltered, filtered


if __name__ == "__main__":
    run(main)
