"""Stage train_adaptive: the malicious adversary trained further against one defence.

Each defence of ``defences.adaptive`` declares how it enters the training rollouts
(``MessageDefence.in_training``): median aggregation makes the team's inbox, the ablation
ensemble's team acts on the median over its subsets, the robust filter flags and
silences. The team stays frozen, so the adversary learns what breaks the defence as it is
deployed. The filter's adaptive attacker is the omniscient agent (``train_omniscient``).
Once per seed, from that seed's malicious policy (and the files the defence reads).
"""

from __future__ import annotations

from pathlib import Path

from advcomm.adaptive import ADAPTIVE_AGENT_TYPE
from advcomm.cli import InputError, run, stage_args, stage_parser
from advcomm.defences import DefenceInputs, defence
from advcomm.registries import DEFENCES
from advcomm.seed_jobs import SeedJob, run_per_seed
from advcomm.tracking import tracking_uri
from advcomm.training.policy_file import load_policy
from advcomm.training.stage import training_keys, training_stage


def inputs_of(job: SeedJob) -> DefenceInputs:
    return DefenceInputs(detector=job.args.detector, ensemble=job.args.ensemble)


def check(job: SeedJob) -> None:
    _, meta = load_policy(job.args.malicious_policy)
    if meta["agent_type"] != ADAPTIVE_AGENT_TYPE:
        raise InputError(
            f"{job.args.malicious_policy} is a {meta['agent_type']} policy, not malicious"
        )
    chosen = defence(job.args.defence)
    chosen.check(job.params, job.args.scenario, inputs_of(job))
    chosen.in_training(job.params, inputs_of(job))


def train(job: SeedJob) -> None:
    params = job.params
    training_stage(
        stage="train_adaptive",
        params=params,
        scenario=job.args.scenario,
        agent_type=ADAPTIVE_AGENT_TYPE,
        mode="adversarial",
        iterations=params.schedule_of(job.args.scenario).adaptive_iterations,
        out_dir=job.out,
        checkpoints=job.args.checkpoints,
        tracking_uri=tracking_uri(),
        init_policy=job.args.malicious_policy,
        n_adversaries=1,
        adaptive=defence(job.args.defence).in_training(params, inputs_of(job)),
    )


def reuse_keys(scenario: str) -> tuple[str, ...]:
    """The params a seed's result depends on: dvc.yaml's for this stage, less seeds."""
    return training_keys(
        scenario, "adaptive_iterations", "agents", "detection.filter", "defences.ablation_ensemble"
    )


def main() -> None:
    parser = stage_parser(__doc__)
    parser.add_argument("--defence", required=True, help="one of defences.adaptive")
    parser.add_argument("--malicious-policy", type=Path, required=True)
    parser.add_argument("--detector", type=Path, required=True, help="a seed's detector.pt")
    parser.add_argument("--ensemble", type=Path, required=True, help="a seed's ensemble team")
    parser.add_argument("--out", type=Path, required=True, help="a seed's policy and curve")
    parser.add_argument("--checkpoints", type=Path, required=True, help="a seed's resume state")
    args, params = stage_args(parser)
    if args.defence not in params.defences.adaptive:
        known = ", ".join(params.defences.adaptive) or "none listed"
        raise InputError(
            f"--defence {args.defence!r}: not an adaptive-attack target; "
            f"{args.params} defences.adaptive: {known}"
        )
    chosen = DEFENCES.require(args.defence)
    if not chosen.trainable():
        raise InputError(
            f"defence {args.defence!r} cannot be trained against: {chosen.untrainable}"
        )
    # Only the files this defence reads are its inputs: their bytes key its attacker.
    for name in ("detector", "ensemble"):
        if name not in chosen.reads:
            setattr(args, name, None)
    keys = reuse_keys(args.scenario)
    run_per_seed("train_adaptive", args, params, train, params_keys=keys, check=check)


if __name__ == "__main__":
    run(main)
