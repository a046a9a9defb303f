"""Play the scripted, zero and random VIP teams under each reading of Table B.2.

Prints one Markdown row per (reading, policy): the team's return per episode and the
hits, stops and captures behind it. Each reading overrides a few keys of params.yaml's VIP
task; every other key is as there. docs/decisions.md shows this table; rerun it with
``.venv/bin/python tools/vip_readings.py`` after a change to the VIP rules.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import torch
import yaml

from advcomm.scripted import oracle_policy, play, random_policy, zero_policy

READINGS: dict[str, dict[str, object]] = {
    "spawn 0.2, start anywhere (Table B.2 as first read)": {
        "projectile_radius": 0.2,
        "shield_start_radius": None,
    },
    "spawn 0.2, shields start 0.15 from the VIP": {
        "projectile_radius": 0.2,
        "shield_start_radius": 0.15,
    },
    "spawn 0.5, start anywhere": {"projectile_radius": 0.5, "shield_start_radius": None},
    "spawn 0.5, shields start 0.15 from the VIP": {
        "projectile_radius": 0.5,
        "shield_start_radius": 0.15,
    },
    "spawn 1.0, start anywhere": {"projectile_radius": 1.0, "shield_start_radius": None},
    "spawn 1.0, shields start 0.15 from the VIP": {
        "projectile_radius": 1.0,
        "shield_start_radius": 0.15,
    },
    "radii as sizes (projectile, VIP target 0.2), spawn 1.0, targets within 0.5": {
        "projectile_size": 0.2,
        "vip_target_size": 0.2,
        "projectile_radius": 1.0,
        "vip_target_radius": 0.5,
        "shield_start_radius": None,
    },
}
POLICIES = {"zero": zero_policy, "random": random_policy, "scripted": oracle_policy()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--num-envs", type=int, default=32)
    parser.add_argument("--max-steps", type=int, default=500)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    torch.set_num_threads(1)
    params = yaml.safe_load((Path(__file__).resolve().parents[1] / "params.yaml").read_text())
    base = params["scenarios"]["vip"]["task"]
    print("| reading | policy | team return | hits | stops | captures |")
    print("|---|---|---|---|---|---|")
    for reading, task in READINGS.items():
        for name, policy in POLICIES.items():
            events = play(policy, args.num_envs, args.max_steps, args.seed, **{**base, **task})
            print(
                f"| {reading} | {name} | {events.team_return:+.1f} | {events.hits:.1f} "
                f"| {events.stops:.1f} | {events.captures:.1f} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
