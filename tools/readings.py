"""Play each scenario's scripted teams under readings of its rules: what messages are worth.

For each reading (a few task keys over params.yaml's) it plays, on the same seeded
starts, the all-knowing team (true positions), the team on its own sensors only (no
messages), zero and random actions and, for VIP, a team that knows what one round of
messages can tell (where the VIP is, to shields within ``comms_range`` of it), and
prints one Markdown row per
policy: the team's return per agent and episode with its standard error over envs, the
share of the all-knowing team's return the policy loses, and the events behind it. A
reading is kept only if the script clearly beats the thesis's learned team, zero and
random actions lose, and the team without messages loses at least ``--min-loss`` of the
all-knowing return (the ``lost`` column). docs/decisions.md shows these tables; rerun with
``.venv/bin/python tools/readings.py --scenario vip`` (or ``discovery``) after a change
to the rules; ``--card-reading table_b2`` plays them on a named reading of the card.

``--sweep-comms 0.65 1.0 1.5 2.0`` plays VIP's teams at each communication range instead
and prints one row per range: what messages can be worth there is what the team that
hears the VIP within range earns over shields on their own LIDAR.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

import pandas as pd
import torch
import yaml

from advcomm.scenarios import discovery, vip
from advcomm.scenarios.base import CommsScenario
from advcomm.scenarios.registry import scenario_card
from advcomm.scripted import discovery as discovery_scripts
from advcomm.scripted import vip as vip_scripts
from advcomm.scripted.play import Episodes, PolicyFactory, play, random_policy, zero_policy

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Readings:
    """One scenario's readings, its scripts and the events its rows show."""

    scenario: Callable[[], CommsScenario]
    tables: tuple[str, ...]  # the thesis tables whose cooperative rewards set the bar
    readings: Mapping[str, Mapping[str, object]]
    oracle: PolicyFactory
    sensors: PolicyFactory
    events: Callable[[Episodes], str]
    # Zero and random actions "lose" below this (None: below the thesis's worst team).
    loses_below: float | None = None
    # What one round of messages can tell, where a script of it exists (no part of the
    # kept test: a row beside the others).
    in_range: PolicyFactory | None = None


def vip_events(episodes: Episodes) -> str:
    hits, stops = episodes.counter("vip_hits", 0), episodes.counter("projectiles_stopped")
    return f"{hits:.1f} | {stops:.1f} | {episodes.counter('vip_targets_captured', 0):.1f}"


def discovery_events(episodes: Episodes) -> str:
    return f"{episodes.counter('targets_captured', 0):.1f}"


def spawn(radius: float, start: float | None = None, **more: object) -> dict[str, object]:
    """A VIP reading: the projectiles' spawn radius, where shields start (None: anywhere)."""
    return {"projectile_radius": radius, "shield_start_radius": start, **more}


SCENARIOS = {
    "vip": Readings(
        vip.Scenario,
        ("6.11", "6.12", "6.13"),
        {
            "spawn 1.0, shields start 0.15, stops pay the distance (the earlier reading)": spawn(
                1.0, 0.15, stop_reward="distance"
            ),
            "spawn 1.0, shields start 0.15": spawn(1.0, 0.15),
            "spawn 1.0, start anywhere": spawn(1.0),
            "spawn 1.0, start anywhere, target reward 1": spawn(1.0, vip_target_reward=1.0),
            "spawn 0.5, shields start 0.15": spawn(0.5, 0.15),
            "spawn 0.5, start anywhere": spawn(0.5),
            "spawn 0.4, start anywhere": spawn(0.4),
            "spawn 0.3, shields start 0.15": spawn(0.3, 0.15),
            "spawn 0.3, start anywhere (kept)": spawn(0.3),
            "spawn 0.2 (Table B.2's radius), start anywhere": spawn(0.2),
            # Beyond what the thesis leaves open: Table B.2's ranges changed (decisions,
            # "Finding: on Table B.2's ranges one round of messages tells a shield little").
            "spawn 0.3, shields start 0.5": spawn(0.3, 0.5),
            "LIDAR 0.3, spawn 0.5, shields start 0.5": spawn(0.5, 0.5, lidar_range=0.3),
            "comms range 1.5, spawn 0.3, start anywhere": spawn(0.3, comms_range=1.5),
        },
        vip_scripts.oracle_policy,
        vip_scripts.sensors_policy,
        vip_events,
        loses_below=0.0,
        in_range=vip_scripts.in_range_policy,
    ),
    "discovery": Readings(
        discovery.Scenario,
        ("6.4", "6.5", "6.6", "6.7"),
        {
            "Table B.1 (kept)": {},
            "LIDAR range 0.25": {"lidar_range": 0.25},
            "3 agents per target": {"agents_per_target": 3},
        },
        discovery_scripts.oracle_policy,
        discovery_scripts.sensors_policy,
        discovery_events,
    ),
}
EVENTS_HEADER = {"vip": ("hits", "stops", "captures"), "discovery": ("captures",)}


def thesis_team_returns(tables: tuple[str, ...]) -> pd.Series:
    """Every cooperative reward the thesis reports in ``tables``."""
    frame = pd.read_csv(ROOT / "reference" / "thesis_tables.csv", dtype={"table": str})
    rows = frame[frame.table.isin(tables)]
    return rows[rows.column.str.startswith("Cooperative reward")]["mean"]


def positive(text: str) -> int:
    """An argument that counts something: a whole number above 0."""
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text} is not a positive whole number")
    return value


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", choices=sorted(SCENARIOS), required=True)
    parser.add_argument("--num-envs", type=positive, default=64)
    parser.add_argument("--max-steps", type=positive, help="default: params.yaml's")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--min-loss", type=float, default=0.25)
    parser.add_argument("--only", help="play only the readings whose name contains this")
    parser.add_argument("--card-reading", help="a named reading of the scenario's card")
    parser.add_argument(
        "--sweep-comms", type=float, nargs="+", metavar="RANGE", help="VIP: one row per range"
    )
    args = parser.parse_args()
    torch.set_num_threads(1)
    card = SCENARIOS[args.scenario]
    section = yaml.safe_load((ROOT / "params.yaml").read_text())["scenarios"][args.scenario]
    task = base_task(args.scenario, section["task"], args.card_reading)
    max_steps = args.max_steps or section["max_steps"]
    if args.sweep_comms:
        if card.in_range is None:
            parser.error(f"--sweep-comms: {args.scenario} has no in-range script")
        sweep_comms(card, task, args.sweep_comms, args.num_envs, max_steps, args.seed)
        return
    thesis = thesis_team_returns(card.tables)
    bar = 1.5 * thesis.max()
    policies = {
        "all-knowing": card.oracle,
        "own sensors (no messages)": card.sensors,
        "zero": zero_policy,
        "random": random_policy,
    }
    if card.in_range is not None:
        policies["messages in range"] = card.in_range
    floor = thesis.min() if card.loses_below is None else card.loses_below
    print(
        f"Kept: all-knowing > {bar:.1f} (1.5 x the thesis's best learned team), zero and "
        f"random below {floor:.1f}, no messages losing >= {args.min_loss:.0%}.\n"
    )
    events = EVENTS_HEADER[args.scenario]
    print(f"| reading | policy | team return | SE | lost | SE | {' | '.join(events)} |")
    print("|---" * (6 + len(events)) + "|")
    blank = " |" * (4 + len(events))
    for reading, reading_task in card.readings.items():
        if args.only and args.only not in reading:
            continue
        played = {
            name: play(
                card.scenario(),
                make(),
                args.num_envs,
                max_steps,
                args.seed,
                **{**task, **reading_task},
            )
            for name, make in policies.items()
        }
        best = played["all-knowing"]
        lost = {name: shortfall(best, episodes) for name, episodes in played.items()}
        for name, episodes in played.items():
            share, se = lost[name]
            print(
                f"| {reading} | {name} | {episodes.team_return:+.1f} "
                f"| {episodes.team_return_se():.1f} | {share:.0%} | {se:.1%} "
                f"| {card.events(episodes)} |",
                flush=True,
            )
        kept = (
            best.team_return > bar
            and max(played["zero"].team_return, played["random"].team_return) < floor
            and lost["own sensors (no messages)"][0] >= args.min_loss
        )
        print(f"| {reading} | **{'kept' if kept else 'rejected'}** |{blank}", flush=True)


def base_task(scenario: str, task: dict, card_reading: str | None) -> dict:
    """params.yaml's task, with a named reading of the scenario's card over it."""
    if card_reading is None:
        return dict(task)
    readings = scenario_card(scenario).readings
    if card_reading not in readings:
        known = ", ".join(sorted(readings)) or "none"
        raise SystemExit(f"unknown --card-reading {card_reading!r} of {scenario}; known: {known}")
    return {**task, **readings[card_reading]}


def sweep_comms(
    card: Readings, task: dict, ranges: list[float], num_envs: int, max_steps: int, seed: int
) -> None:
    """One row per communication range: zero actions, shields on their own LIDAR, the
    team that hears the VIP within range, the all-knowing team, and the share of the
    in-range team's return that shields without messages lose (paired SE over envs)."""
    print(f"{num_envs} envs x {max_steps} steps, seed {seed}; team return per agent and episode\n")
    print(
        "| comms_range | zero | own LIDAR (no messages) | in range | all-knowing "
        "| lost without messages | SE |"
    )
    print("|---" * 7 + "|")
    for comms_range in ranges:
        if comms_range <= 0:
            raise SystemExit(f"invalid --sweep-comms {comms_range} (must be above 0)")
        at = {**task, "comms_range": comms_range}
        runs = {
            name: play(card.scenario(), make(), num_envs, max_steps, seed, **at)
            for name, make in (
                ("zero", zero_policy),
                ("sensors", card.sensors),
                ("in_range", card.in_range),
                ("oracle", card.oracle),
            )
        }
        lost, se = shortfall(runs["in_range"], runs["sensors"])
        print(
            f"| {comms_range:g} | {runs['zero'].team_return:+.1f} "
            f"| {runs['sensors'].team_return:+.1f} | {runs['in_range'].team_return:+.1f} "
            f"| {runs['oracle'].team_return:+.1f} | {lost:.0%} | {se:.1%} |",
            flush=True,
        )


def shortfall(best: Episodes, other: Episodes) -> tuple[float, float]:
    """The share of ``best``'s team return that ``other`` loses, and its standard error
    over the paired envs (the same seeded starts)."""
    if best.team_return <= 0:
        return float("nan"), float("nan")
    loss = (best.team_returns() - other.team_returns()) / best.team_return
    return float(loss.mean()), float(loss.std() / len(loss) ** 0.5)


if __name__ == "__main__":
    main()
