"""LIDAR readings of every agent per step: batched (ours) against VMAS's per-agent casting.

Measured on one scenario env (``--scenario``, ``--num-envs``, one adversary), on the same
states: after each random step, (a) what ``vmas.simulator.sensors.Lidar.measure`` does,
``World.cast_rays`` once per agent over its evenly spaced angles, and (b) our
``CommsScenario.lidar_readings`` for every agent, its cache cleared first so that it
computes. Both are timed per step (all agents), interleaved, after ``--warmup`` steps; the
medians, their ratio and the env step (``env.step``, which includes (b)) are printed.
Absolute times depend on the machine; the ratio is measured within one run.
Run: ``python benchmarks/lidar_speed.py [--scenario vip]``.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import torch
import vmas

from advcomm.scenarios import SCENARIOS


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", choices=sorted(SCENARIOS), default="discovery")
    parser.add_argument("--num-envs", type=int, default=60)
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--warmup", type=int, default=10)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--threads", type=int, default=1, help="torch threads; 0 = torch default")
    return parser.parse_args(argv)


def vmas_casting(world) -> list[torch.Tensor]:
    """Every agent's readings the way VMAS's ``Lidar.measure`` computes them."""
    readings = []
    for agent in world.agents:
        spec = agent.lidar
        offsets = torch.linspace(0.0, 2 * math.pi, spec.n_rays + 1)[: spec.n_rays]
        readings.append(
            world.cast_rays(
                agent,
                offsets.repeat(world.batch_dim, 1) + agent.state.rot,
                max_range=spec.max_range,
                entity_filter=lambda entity, sees=spec.sees: entity.name.startswith(sees),
            )
        )
    return readings


def batched(scenario, world) -> list[torch.Tensor]:
    scenario._lidar_cache.clear()  # time the computation, not the cache
    return [scenario.lidar_readings(agent) for agent in world.agents]


def timed(fn) -> float:
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def main(argv: list[str] | None = None) -> None:
    args = parse_args(argv)
    if args.threads:
        torch.set_num_threads(args.threads)
    scenario = SCENARIOS[args.scenario]()
    env = vmas.make_env(scenario=scenario, num_envs=args.num_envs, seed=args.seed, n_adversaries=1)
    world = env.world
    times: dict[str, list[float]] = {"vmas per agent": [], "batched": [], "env step": []}
    for step in range(args.warmup + args.steps):
        actions = env.get_random_actions()
        step_time = timed(lambda actions=actions: env.step(actions))
        vmas_time = timed(lambda: vmas_casting(world))
        ours_time = timed(lambda: batched(scenario, world))
        if step >= args.warmup:
            times["env step"].append(step_time)
            times["vmas per agent"].append(vmas_time)
            times["batched"].append(ours_time)
    medians = {name: statistics.median(values) for name, values in times.items()}
    print(
        f"{args.scenario}: num_envs={args.num_envs}, agents={len(world.agents)}, "
        f"threads={torch.get_num_threads()}; median of {args.steps} steps"
    )
    for name, value in medians.items():
        print(f"{name:<16} {value * 1e3:8.3f} ms")
    print(f"ratio (vmas per agent / batched): {medians['vmas per agent'] / medians['batched']:.1f}")


if __name__ == "__main__":
    main()
