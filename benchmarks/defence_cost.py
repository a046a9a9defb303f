"""What a defence costs per step: each defence's seeded evaluation episodes against a
plain step (defence ``none``) on the same attack, in one run.

After a round that warms every arm up, the arms are interleaved for ``--repeats`` rounds,
each starting one arm later (so machine load and order hit every arm alike);
it prints each defence's median wall time per environment step (the log's whole time over
its steps, the env and policy set-up included) and its ratio to
``none``. The inputs are a run's seed folder layout, as the ``defences`` stage reads it:
``<data>/coop``, ``<data>/adv``, ``<data>/detector``, ``<data>/ensemble``. Sizes are
``params.yaml`` with ``--profile`` merged on (the CPU profile by default). Run, after
``make reproduce-cpu`` (or in its copy): ``python benchmarks/defence_cost.py --scenario vip
--data cpu-run/data/vip``.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import torch

from advcomm.defences import DefenceInputs, defence, defended_log
from advcomm.params import Params, parse_params
from advcomm.profiles import applied

ROOT = Path(__file__).resolve().parents[1]


def params_for(profile: Path, seed: int) -> Params:
    return parse_params(applied(ROOT / "params.yaml", profile)).for_seed(seed)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", choices=("discovery", "vip"), required=True)
    parser.add_argument("--data", type=Path, required=True, help="a run's data/<scenario>")
    parser.add_argument("--profile", type=Path, default=ROOT / "profiles" / "cpu.yaml")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--attack", default="malicious", help="an adversary type of the run")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    torch.set_num_threads(1)
    params = params_for(args.profile, args.seed)
    seed = f"seed_{args.seed}"
    policy = args.data / "adv" / args.attack / seed / "policy.pt"
    inputs = DefenceInputs(
        detector=args.data / "detector" / seed / "detector.pt",
        ensemble=args.data / "ensemble" / seed / "policy.pt",
    )
    arms = {name: defence(name) for name in params.defences.run}
    for arm in arms.values():
        arm.check(params, args.scenario, inputs)
    steps = params.scenarios[args.scenario].max_steps
    times: dict[str, list[float]] = {name: [] for name in arms}
    names = list(arms)
    for round_ in range(args.repeats + 1):  # round 0 warms every arm up, untimed
        for name in names[round_ % len(names) :] + names[: round_ % len(names)]:
            start = time.perf_counter()
            defended_log(arms[name], params, args.scenario, args.attack, policy, inputs)
            if round_:
                times[name].append((time.perf_counter() - start) / steps)
    medians = {name: statistics.median(values) for name, values in times.items()}
    episodes = params.collect.episodes
    print(f"{args.scenario}, attack {args.attack}, {episodes} episodes side by side, {steps} steps")
    print("| defence | median ms per step | ratio to none |")
    print("|---|---|---|")
    for name, seconds in medians.items():
        print(f"| {name} | {1000 * seconds:.1f} | {seconds / medians['none']:.2f} |")


if __name__ == "__main__":
    main()
