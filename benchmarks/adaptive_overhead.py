"""Each adaptive attacker's per-iteration training time against the malicious adversary's.

An adaptive attacker is adversary training with a defence inside the training rollouts,
each as the defence declares (``MessageDefence.in_training``): the online filter (the
omniscient agent, ``filter``; ``filter_robust``), the median inbox
(``median_aggregation``), the team acting on the median over its message subsets
(``ablation_ensemble``). What it costs beyond an adversary iteration is the defence.
Measured, on the same scenario, sizes and IPPO config (``params.yaml`` with ``--profile``
merged on, the demo profile by default), through
``advcomm.training.experiment.build_experiment``:

(a) adversary: ``TrainingSetup(agent_type="malicious", mode="adversarial")``, one
    adversary, as stage ``train_adversary`` runs it;
(b) one run per defence of ``--defences`` (default: the filter and ``defences.adaptive``),
    the same setup with the defence's filter, delivery and ablation, as stages
    ``train_omniscient`` and ``train_adaptive`` run them. The detector is fitted for
    ``--detector-epochs`` on synthetic smooth messages first, and the team's weights are
    the fresh ones of (a): the cost of scoring and of the subsets does not depend on them.

All start from fresh weights (no critic warm-up: it steps no environment and is the same
on every side). Each run does ``--iterations + 1`` iterations; a callback stamps the end
of every collection and of every iteration's PPO updates, and the per-iteration time is
the mean spacing of the iteration ends after the first, which leaves out construction,
the first iteration's warm-up and the final checkpoint. The split into collection and
PPO updates comes from the same stamps. The runs are interleaved (adversary, each
defence, ...) for ``--repeats`` rounds and the medians reported, so machine load hits all
alike.

``--threads 1`` (default) calls ``torch.set_num_threads(1)``, as ``train_throughput.py``
does: on a shared 2-core box more intra-op threads make single runs erratic. Run:
``python benchmarks/adaptive_overhead.py``.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
import torch
import yaml
from benchmarl.experiment.callback import Callback
from tensordict import TensorDictBase

from advcomm.comms import comms_adjacency
from advcomm.defences import DefenceInputs, defence
from advcomm.detection import make_detector
from advcomm.devices import resolve_device
from advcomm.params import OMNISCIENT_TARGET, Params, parse_params
from advcomm.profiles import merge
from advcomm.training.experiment import TrainingSetup, build_experiment

ROOT = Path(__file__).resolve().parents[1]


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", choices=("discovery", "vip"), default="discovery")
    parser.add_argument(
        "--profile",
        type=Path,
        default=ROOT / "profiles" / "demo.yaml",
        help="overrides merged onto params.yaml; 'none' for the thesis sizes",
    )
    parser.add_argument("--iterations", type=int, default=3, help="timed iterations per run")
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--detector-epochs", type=int, default=1)
    parser.add_argument(
        "--defences", nargs="*", default=None, help="default: filter and defences.adaptive"
    )
    parser.add_argument("--device", default="auto", help="auto | cpu | cuda")
    parser.add_argument("--threads", type=int, default=1, help="torch threads; 0 = torch default")
    return parser.parse_args(argv)


def load_params(profile: Path) -> Params:
    raw = yaml.safe_load((ROOT / "params.yaml").read_text())
    if str(profile) != "none":
        raw = merge(raw, yaml.safe_load(profile.read_text()))
    return parse_params(raw)


class IterationClock(Callback):
    """``perf_counter`` stamps at the end of each collection and of each PPO phase
    (module level: BenchMARL pickles its callbacks)."""

    def __init__(self) -> None:
        super().__init__()
        self.collected: list[float] = []
        self.trained: list[float] = []

    def on_batch_collected(self, batch: TensorDictBase) -> None:
        self.collected.append(time.perf_counter())

    def on_train_end(self, training_td: TensorDictBase, group: str) -> None:
        self.trained.append(time.perf_counter())

    def __getstate__(self) -> dict:
        return {**self.__dict__, "experiment": None}

    def per_iteration(self) -> tuple[float, float, float]:
        """Mean (iteration, collection, PPO) seconds over every iteration after the first."""
        n = len(self.trained) - 1
        collection = sum(self.collected[i] - self.trained[i - 1] for i in range(1, n + 1))
        updates = sum(self.trained[i] - self.collected[i] for i in range(1, n + 1))
        return (self.trained[-1] - self.trained[0]) / n, collection / n, updates / n


def fitted_detector(
    params: Params, n_agents: int, comms_range: float, epochs: int, path: Path
) -> None:
    """Fit the params' detector on smooth synthetic messages and save it to ``path``."""
    d = params.detection
    rng = np.random.default_rng(params.seed)
    steps = d.window + 20
    messages = np.cumsum(0.01 * rng.normal(size=(4, steps, n_agents, params.model.message_dim)), 1)
    positions = torch.as_tensor(rng.uniform(-1, 1, size=(4, steps, n_agents, 2)))
    detector = make_detector(d.detector, **d.detector_params(seed=params.seed, epochs=epochs))
    detector.fit(messages.astype(np.float32), comms_adjacency(positions, comms_range))
    detector.save(path)


def setups(args: argparse.Namespace, params: Params, tmp: Path) -> dict[str, TrainingSetup]:
    section = params.scenarios[args.scenario]
    adversary = TrainingSetup(
        scenario=args.scenario,
        scenario_kwargs=params.scenario_config(args.scenario, n_adversaries=1).model_dump(),
        num_envs=section.num_envs,
        max_steps=section.max_steps,
        agent_type="malicious",
        iterations=args.iterations + 1,
        mode="adversarial",
        model=params.model,
        training=params.training,
        run_dir=tmp,
        seed=params.seed,
        device=args.device,
    )
    detector = tmp / "detector.pt"
    fitted_detector(
        params,
        len(adversary.roles),
        adversary.scenario_kwargs["comms_range"],
        args.detector_epochs,
        detector,
    )
    found = {"adversary": adversary}
    for name in args.defences or [OMNISCIENT_TARGET, *params.defences.adaptive]:
        declared = defence(name).in_training(params, DefenceInputs(detector=detector))
        found[name] = dataclasses.replace(
            adversary,
            agent_type="omniscient" if name == OMNISCIENT_TARGET else "malicious",
            message_filter=declared.message_filter,
            message_ablation=declared.message_ablation,
            team_delivery=declared.team_delivery,
        )
    return found


def time_run(setup: TrainingSetup) -> tuple[float, float, float]:
    clock = IterationClock()
    build_experiment(setup, callbacks=[clock]).run()
    return clock.per_iteration()


def main(argv: list[str] | None = None) -> None:
    args = parse_args(argv)
    if args.threads > 0:
        torch.set_num_threads(args.threads)
    params = load_params(args.profile)
    times: dict[str, list[tuple[float, float, float]]] = {}
    with tempfile.TemporaryDirectory(prefix="advcomm-adaptive-") as tmp:
        runs = setups(args, params, Path(tmp))
        for repeat in range(args.repeats):
            for name, setup in runs.items():
                run_dir = Path(tmp) / f"{name}_{repeat}"
                times.setdefault(name, []).append(
                    time_run(dataclasses.replace(setup, run_dir=run_dir))
                )
    base = runs["adversary"]
    t = params.training
    print(
        f"scenario={args.scenario} profile={args.profile.name} num_envs={base.num_envs} "
        f"max_steps={base.max_steps} agents={len(base.roles)} "
        f"n_minibatch_iters={t.n_minibatch_iters} minibatch_size={t.minibatch_size} "
        f"num_cells={list(base.model.num_cells)} message_dim={base.model.message_dim} "
        f"detector={params.detection.detector} W={params.detection.window} "
        f"device={resolve_device(base.device)} threads={torch.get_num_threads()} "
        f"iterations={args.iterations} repeats={args.repeats}"
    )
    print(f"{'run':<18} {'s/iter':>8} {'collect':>8} {'ppo':>8}   iterations (s)")
    medians = {}
    for name, runs_times in times.items():
        medians[name] = [statistics.median(part) for part in zip(*runs_times, strict=True)]
        each = " ".join(f"{r[0]:.2f}" for r in runs_times)
        print(
            f"{name:<18} {medians[name][0]:8.2f} {medians[name][1]:8.2f} "
            f"{medians[name][2]:8.2f}   {each}"
        )
    for name in list(medians)[1:]:
        ratios = [d / a for d, a in zip(medians[name], medians["adversary"], strict=True)]
        print(
            f"ratio ({name} / adversary): {ratios[0]:.2f} per iteration; "
            f"collection {ratios[1]:.2f}, PPO updates {ratios[2]:.2f}"
        )


if __name__ == "__main__":
    main()
