"""What 128 evaluation episodes cost against 32: side by side as environments, or in turn.

A message log's episodes run side by side, one environment each (``message_log``). This
times, in one run and interleaved for ``--repeats`` rounds (so machine load hits every
arm alike), the deterministic rollouts of one saved policy for:

(a) ``--base`` episodes side by side (32: the CPU profile's earlier count);
(b) ``--episodes`` side by side (128: today's);
(c) ``--episodes`` in turn, as ``--episodes / --base`` logs of ``--base`` each.

and prints the medians with the ratios b/a and c/a. Sizes are ``params.yaml`` with
``--profile`` merged on (the CPU profile by default). Run, with a policy that stage
``train_coop`` wrote: ``python benchmarks/evaluation_width.py --scenario vip --policy
data/vip/coop/seed_0/policy.pt``.
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable
from pathlib import Path

import torch
import yaml

from advcomm.params import Params, parse_params
from advcomm.profiles import merge
from advcomm.rollouts.record import message_log

ROOT = Path(__file__).resolve().parents[1]


def params_for(profile: Path, episodes: int) -> Params:
    raw = merge(
        yaml.safe_load((ROOT / "params.yaml").read_text()), yaml.safe_load(profile.read_text())
    )
    raw["collect"]["episodes"] = episodes
    return parse_params(raw).for_seed(raw["seeds"][0])


def timed(work: Callable[[], object]) -> float:
    start = time.perf_counter()
    work()
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", choices=("discovery", "vip"), required=True)
    parser.add_argument("--policy", type=Path, required=True, help="a cooperative policy.pt")
    parser.add_argument("--profile", type=Path, default=ROOT / "profiles" / "cpu.yaml")
    parser.add_argument("--base", type=int, default=32)
    parser.add_argument("--episodes", type=int, default=128)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    if args.episodes % args.base:
        parser.error(f"--episodes {args.episodes} is not a multiple of --base {args.base}")
    torch.set_num_threads(1)
    base, wide = params_for(args.profile, args.base), params_for(args.profile, args.episodes)

    def log(params: Params) -> Callable[[], object]:
        return lambda: message_log(params, args.scenario, "cooperative", args.policy)

    def in_turn() -> None:
        for _ in range(args.episodes // args.base):
            log(base)()

    arms = {"base side by side": log(base), "side by side": log(wide), "in turn": in_turn}
    times: dict[str, list[float]] = {name: [] for name in arms}
    for _ in range(args.repeats):
        for name, work in arms.items():
            times[name].append(timed(work))
    medians = {name: statistics.median(values) for name, values in times.items()}
    print(f"| arm | episodes | median s | ratio to {args.base} side by side |")
    print("|---|---|---|---|")
    for name, seconds in medians.items():
        episodes = args.base if name == "base side by side" else args.episodes
        ratio = seconds / medians["base side by side"]
        print(f"| {name} | {episodes} | {seconds:.1f} | {ratio:.2f} |")


if __name__ == "__main__":
    main()
