"""Stage defences: one defence against every attack, on the same seeded episodes.

Once per seed, the defence plays each attack's evaluation episodes: the team alone (the
price of robustness), each adversary type, the omniscient agent and every count of
``scenarios.<s>.multi_adversaries`` malicious agents, and each attacker trained against
a defence (the omniscient agent against the filter, ``train_adaptive``'s against the
others): the defence it was trained against and every other one meet it. Every defence's
stage replays the same episodes, so the report pairs each episode with its ``none``
partner; where another stage logged an attack's episodes under this defence already
(``none``'s and most of ``filter``'s: ``MessageDefence.recorded``), the stage reads that
log instead of playing them again. One row per episode:
``reports/scenarios/<s>/defences/<defence>/seed_<k>.csv``.
"""

from __future__ import annotations

from pathlib import Path

import mlflow
import pandas as pd
from tqdm import tqdm

from advcomm.cli import InputError, run, stage_args, stage_parser
from advcomm.defences import DefenceInputs, RecordedLogs, defence, defended_log
from advcomm.defences.attacks import Attack, attacks, check_adaptive
from advcomm.evaluation.defence_rows import defence_rows
from advcomm.registries import DEFENCES
from advcomm.rollouts.record import check_same_episodes
from advcomm.seed_jobs import SeedJob, run_per_seed
from advcomm.tracking import tag_active_run
from advcomm.training.policy_file import check_policy_scenario


def inputs_of(args) -> DefenceInputs:
    return DefenceInputs(detector=args.detector, ensemble=args.ensemble)


def seed_attacks(job: SeedJob) -> list[Attack]:
    args = job.args
    return attacks(job.params, args.scenario, args.team_policy, Path(args.adversaries))


def seed_plan(job: SeedJob) -> list[tuple[Attack, Path | None]]:
    """Each attack of the seed, with the log that holds its episodes under the defence
    already (None: the stage plays them)."""
    args = job.args
    logs = RecordedLogs(Path(args.messages), Path(args.rollouts), Path(args.multi))
    chosen = defence(args.defence)
    return [(attack, chosen.recorded(attack, logs, job.params)) for attack in seed_attacks(job)]


def seed_inputs(job: SeedJob) -> list[Path]:
    """What the seed's result is made of: the logs it reads and the policies it plays
    (its own, not the whole adv/ folder)."""
    return list(dict.fromkeys(log or attack.policy for attack, log in seed_plan(job)))


def check(job: SeedJob) -> None:
    args = job.args
    defence(args.defence).check(job.params, args.scenario, inputs_of(args))
    for attack, log in seed_plan(job):
        if attack.target is not None:
            check_adaptive(attack, defence(attack.target).adaptive_settings(job.params))
        if log is None:
            check_policy_scenario(attack.policy, job.params, args.scenario)
        else:
            check_same_episodes(log, job.params, "re-run the stage that wrote it")


def play(job: SeedJob) -> None:
    args, params = job.args, job.params
    chosen = defence(args.defence)
    tag_active_run({"defence": args.defence})
    tables = []
    for attack, recorded in tqdm(
        seed_plan(job),
        desc=f"{args.defence} seed {job.seed}",
        unit="attack",
    ):
        if recorded is not None:
            log = check_same_episodes(recorded, params, "re-run the stage that wrote it")
        else:
            log = defended_log(
                chosen,
                params,
                args.scenario,
                attack.agent_type,
                attack.policy,
                inputs_of(args),
                n_adversaries=attack.adversaries,
            )
        table = defence_rows(attack.name, attack.adversaries, args.defence, log)
        label = f"{attack.name}_x{attack.adversaries}"
        mlflow.log_metric(f"cooperative/{label}", float(table["cooperative"].mean()))
        tables.append(table)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    pd.concat(tables, ignore_index=True).to_csv(args.out, index=False)


def reuse_keys(scenario: str) -> tuple[str, ...]:
    """The params a seed's result depends on: dvc.yaml's for this stage, less seeds."""
    return (
        "collect",
        "agents",
        "detection.filter",
        "defences.run",
        "defences.ablation_ensemble",
        "defences.adaptive",
        f"scenarios.{scenario}",
    )


def main() -> None:
    parser = stage_parser(__doc__)
    parser.add_argument("--defence", required=True)
    parser.add_argument("--team-policy", type=Path, required=True, help="a seed's team policy")
    # a folder of every seed's adversaries: each seed's job reads (and is keyed on) its own
    parser.add_argument("--adversaries", required=True, help="data/<s>/adv")
    parser.add_argument("--detector", type=Path, required=True, help="a seed's detector.pt")
    parser.add_argument("--ensemble", type=Path, required=True, help="a seed's ensemble team")
    # folders of every seed's logs, as --adversaries: a seed's job reads only its own
    parser.add_argument("--messages", required=True, help="data/<s>/messages")
    parser.add_argument("--rollouts", required=True, help="data/<s>/rollouts")
    parser.add_argument("--multi", required=True, help="data/<s>/multi")
    parser.add_argument("--out", type=Path, required=True, help="a seed's returns CSV")
    args, params = stage_args(parser)
    if args.defence not in params.defences.run:
        known = ", ".join(params.defences.run)
        raise InputError(
            f"--defence {args.defence!r}: unknown defence; {args.params} defences.run: {known}"
        )
    # Only the files this defence reads are its inputs: their bytes key its results.
    for name in ("detector", "ensemble"):
        if name not in DEFENCES.require(args.defence).reads:
            setattr(args, name, None)
    keys = reuse_keys(args.scenario)
    tag_active_run({"defence": args.defence})
    run_per_seed("defences", args, params, play, params_keys=keys, check=check, inputs=seed_inputs)


if __name__ == "__main__":
    run(main)
