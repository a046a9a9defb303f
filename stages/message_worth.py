"""Stage message_worth: does the trained team need its messages? Once per seed, that
seed's cooperative policy replays the collect_cooperative episodes with every message
silenced (as the filter silences a sender) and with the messages shuffled among the
agents, and the same episodes are played with every agent standing still (the floor the
team's advantage is measured from); the table pairs each replayed episode with its
intact one. Beside it, ``events.csv`` counts what each replay's episodes are made of
(captures, hits, stops per role), and what the scenario's scripted teams make of the same
seeded starts (``advcomm.scripted.references``).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pandas as pd

from advcomm.cli import run, stage_args, stage_parser
from advcomm.comms.delivery import DELIVERIES, Delivery
from advcomm.evaluation import events
from advcomm.evaluation.events import event_rows
from advcomm.evaluation.returns import episode_returns
from advcomm.messages import MessageLog, read_log
from advcomm.models.role_policy import RolePolicy, stand_still
from advcomm.params import Params
from advcomm.rollouts.record import check_same_episodes, message_log
from advcomm.scenarios import scenario_class
from advcomm.scripted.play import play
from advcomm.scripted.references import reference_teams
from advcomm.seed_jobs import SeedJob, run_per_seed
from advcomm.training.policy_file import check_policy_scenario

AGENT_TYPE = "cooperative"
ZERO = "zero"  # the delivery column's name for the team standing still
COLUMNS = ["delivery", "seed", "episode", "cooperative", "cooperative_total"]


def check(job: SeedJob) -> None:
    check_policy_scenario(job.args.policy, job.params, job.args.scenario)
    check_same_episodes(job.args.intact, job.params, "re-run collect_cooperative")


def rows(delivery: str, log: MessageLog) -> pd.DataFrame:
    """One row per episode: the team's return per agent and in total."""
    returns = episode_returns(log)
    return pd.DataFrame(
        {
            "delivery": delivery,
            "seed": returns["seed"],
            "episode": range(log.n_episodes),
            "cooperative": returns["cooperative"]["episodes"],
            "cooperative_total": returns["cooperative_total"]["episodes"],
        },
        columns=COLUMNS,
    )


def with_delivery(deliver: Delivery) -> Callable[[RolePolicy], None]:
    """The ``adjust`` of :func:`message_log` that makes the loaded policy deliver so."""

    def swap(model: RolePolicy) -> None:
        model.deliver = deliver

    return swap


def scripted_events(params: Params, scenario: str) -> list[pd.DataFrame]:
    """The event rows of each scripted team of ``scenario`` on the seed's starts, as many
    episodes as every evaluation plays, at the profile's episode length."""
    config = params.scenario_config(scenario).model_dump()
    section = params.scenarios[scenario]
    rows = []
    for label, team in reference_teams(scenario).items():
        played = play(
            scenario_class(scenario)(),
            team(),
            params.collect.episodes,
            section.max_steps,
            params.seed,
            **config,
        )
        counts = {name: value.numpy() for name, value in played.counters.items()}
        rows.append(event_rows(label, params.seed, played.roles, counts))
    return rows


def replay(job: SeedJob) -> None:
    args, params = job.args, job.params
    tables = [rows("intact", read_log(args.intact))]  # check() has matched its episodes
    adjustments = {
        delivery: with_delivery(DELIVERIES[delivery](params.seed))
        for delivery in ("silenced", "shuffled")
    }
    counted = []
    for delivery, adjust in {**adjustments, ZERO: stand_still}.items():
        log = message_log(params, args.scenario, AGENT_TYPE, args.policy, adjust=adjust)
        tables.append(rows(delivery, log))
        counted.append(event_rows(delivery, params.seed, log.roles, log.events))
    counted += scripted_events(params, args.scenario)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    pd.concat(tables, ignore_index=True).to_csv(args.out, index=False)
    pd.concat(counted, ignore_index=True).to_csv(args.out.with_name(events.FILE), index=False)


def reuse_keys(scenario: str) -> tuple[str, ...]:
    """The params a seed's result depends on: dvc.yaml's for this stage, less seeds."""
    return ("collect", f"scenarios.{scenario}")


def main() -> None:
    parser = stage_parser(__doc__)
    parser.add_argument("--policy", type=Path, required=True, help="a seed's team policy.pt")
    parser.add_argument("--intact", type=Path, required=True, help="its collect_cooperative log")
    parser.add_argument("--out", type=Path, required=True, help="a seed's paired returns CSV")
    args, params = stage_args(parser)
    keys = reuse_keys(args.scenario)
    run_per_seed("message_worth", args, params, replay, params_keys=keys, check=check)


if __name__ == "__main__":
    run(main)
