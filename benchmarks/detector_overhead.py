"""Detector scoring time over one vectorised Discovery step (goal < 1.0; default detector 0.25).

The online filter scores every environment's current window once per step, so scoring
``--num-envs`` windows must cost less than the environment step it rides on; the default
detector (DOMINANT with ``use_delta``, the ``dominant+delta`` row) is asked for at most a
quarter of it (the online filter's speed goal), the others for less than the whole. Measured:

(a) one ``vmas.make_env(scenario=advcomm.scenarios.discovery.Scenario(),
    num_envs=60, n_adversaries=1)`` step, ``env.step(actions)`` with actions from
    ``env.get_random_actions()`` drawn before the clock starts;
(b) per detector (every entry of ``DETECTORS``, default config, ``use_delta`` off and on),
    ``detector.score_windows(messages, adjacency)`` on ``--num-envs`` windows of
    ``--window`` steps x the env's agents x ``--message-dim``: graph building (DOMINANT
    builds none), feature standardisation and the forward pass, in eval mode under
    ``torch.no_grad`` (what ``score_windows`` does). Adjacency comes from random
    positions and the Discovery comms range. Each detector is fitted for one epoch on
    random data first: the cost of a forward pass does not depend on the weights.

Timings are interleaved (env step, then each detector once, per round) for ``--repeats``
rounds after ``--warmup`` rounds, and the medians reported, so machine load hits both
sides alike. ``--threads 1`` (default) calls ``torch.set_num_threads(1)``, as the tests
and ``train_throughput.py`` do: on a shared 2-core box more intra-op threads make these
small ops erratic. Run: ``python benchmarks/detector_overhead.py``.
"""

from __future__ import annotations

import argparse
import statistics
import time

import torch
import vmas

from advcomm.comms import comms_adjacency
from advcomm.detection import DETECTORS, make_detector
from advcomm.scenarios.discovery import Scenario

GOAL = 1.0
DEFAULT_GOAL = ("dominant+delta", 0.25)  # the default detector's row and its goal


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--num-envs", type=int, default=60)
    parser.add_argument("--n-adversaries", type=int, default=1)
    parser.add_argument("--window", type=int, default=10)
    parser.add_argument("--message-dim", type=int, default=32)
    parser.add_argument("--repeats", type=int, default=200)
    parser.add_argument("--warmup", type=int, default=10)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--device", default="cpu", help="cpu | cuda | auto (detectors only)")
    parser.add_argument("--threads", type=int, default=1, help="torch threads; 0 = torch default")
    return parser.parse_args(argv)


def random_windows(n: int, window: int, n_agents: int, message_dim: int, seed: int):
    generator = torch.Generator().manual_seed(seed)
    messages = torch.randn(n, window, n_agents, message_dim, generator=generator)
    pos = torch.rand(n, window, n_agents, 2, generator=generator) * 2 - 1
    return messages, comms_adjacency(pos, Scenario.Config().comms_range)


def main(argv: list[str] | None = None) -> None:
    args = parse_args(argv)
    if args.threads:
        torch.set_num_threads(args.threads)
    torch.manual_seed(args.seed)
    env = vmas.make_env(
        scenario=Scenario(),
        num_envs=args.num_envs,
        n_adversaries=args.n_adversaries,
        seed=args.seed,
    )
    n_agents = len(env.agents)

    train = random_windows(4, args.window + 20, n_agents, args.message_dim, args.seed)
    windows = random_windows(args.num_envs, args.window, n_agents, args.message_dim, args.seed + 1)
    detectors = {}
    for name in DETECTORS:
        for use_delta in (False, True):
            label = f"{name}{'+delta' if use_delta else ''}"
            detector = make_detector(
                name, window=args.window, use_delta=use_delta, epochs=1, device=args.device
            )
            detectors[label] = detector.fit(*train)

    step_times: list[float] = []
    score_times: dict[str, list[float]] = {label: [] for label in detectors}
    for round_index in range(args.warmup + args.repeats):
        keep = round_index >= args.warmup
        actions = env.get_random_actions()
        start = time.perf_counter()
        env.step(actions)
        elapsed = time.perf_counter() - start
        if keep:
            step_times.append(elapsed)
        for label, detector in detectors.items():
            start = time.perf_counter()
            scores = detector.score_windows(*windows)
            elapsed = time.perf_counter() - start
            if keep:
                score_times[label].append(elapsed)
        if round_index == 0 and scores.shape != (args.num_envs, n_agents):
            raise RuntimeError(f"unexpected score shape {tuple(scores.shape)}")

    step = statistics.median(step_times)
    print(
        f"Discovery step: num_envs={args.num_envs}, agents={n_agents} "
        f"(n_adversaries={args.n_adversaries}); scoring {args.num_envs} windows of "
        f"W={args.window}, A={n_agents}, D={args.message_dim}; threads="
        f"{torch.get_num_threads()}, detector device={args.device}; "
        f"median of {args.repeats} interleaved rounds"
    )
    print(f"{'detector':<18} {'score ms':>9} {'step ms':>9} {'ratio':>7}  goal")
    for label, times in score_times.items():
        score = statistics.median(times)
        ratio = score / step
        if label == DEFAULT_GOAL[0]:
            goal, verdict = f"<= {DEFAULT_GOAL[1]}", "ok" if ratio <= DEFAULT_GOAL[1] else "MISSED"
        else:
            goal, verdict = f"< {GOAL}", "ok" if ratio < GOAL else "MISSED"
        print(f"{label:<18} {score * 1e3:9.3f} {step * 1e3:9.3f} {ratio:7.3f}  {goal} {verdict}")


if __name__ == "__main__":
    main()
