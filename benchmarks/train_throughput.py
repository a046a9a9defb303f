"""Training throughput (frames/s) of our IPPO loop against plain BenchMARL IPPO with a GNN.

Measured, on the same ``AdvcommTask`` (same scenario, ``num_envs``, ``max_steps``, the
``cooperative`` agent transform) and the same IPPO and ``ExperimentConfig``:

(a) ours: ``build_experiment(TrainingSetup(agent_type="cooperative", mode="cooperative"))``,
    i.e. the role-aware message-passing ``RolePolicy`` actor and an MLP critic;
(b) baseline: plain BenchMARL at the same sizes, a ``SequenceModelConfig`` of an MLP
    encoder (``--num-cells``, out ``--message-dim``), BenchMARL's ``GnnConfig``
    (``topology="full"``, no self loops, ``GraphConv`` with ``aggr="add"``) and an MLP
    head, with the same MLP critic. ``topology="from_pos"`` (the graph our comms range
    would give) needs ``pyg-lib`` or ``torch_cluster`` for ``radius_graph``; neither is
    installed, so the baseline uses the fully connected graph.

Each experiment runs ``--iterations`` iterations through ``experiment.run()`` (collection,
``--minibatch-iters`` PPO minibatch passes, the final checkpoint), timed with
``time.perf_counter`` from the call to its return; construction (env, models, collector)
is excluded. frames = iterations * num_envs * max_steps. The two are interleaved (ours,
baseline, ours, baseline, ...) for ``--repeats`` rounds and the median of each is taken.

Absolute frames/s depend on the machine and its load; what this script reports and what the
goal refers to is the ratio measured within one run, where both sides saw the same machine.

Threads: ``--threads 1`` (the default) calls ``torch.set_num_threads(1)``, as the stages
do. With torch's default thread count (``--threads 0``) any other load on a small machine
oversubscribes its cores and single runs slow down at random, so ratios are only
comparable at one thread. The measured ratio, with its date and machine, is in the README.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import tempfile
import time
from pathlib import Path

import torch
import torch_geometric
from benchmarl.experiment import Experiment
from benchmarl.models import GnnConfig, MlpConfig, SequenceModelConfig
from torch import nn

from advcomm.models.role_policy import ACTIVATIONS
from advcomm.params import ModelParams, TrainingParams
from advcomm.scenarios import SCENARIOS
from advcomm.training.experiment import (
    TrainingSetup,
    build_experiment,
    resolve_device,
)


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", choices=("discovery", "vip"), default="discovery")
    parser.add_argument("--num-envs", type=int, default=60)
    parser.add_argument("--max-steps", type=int, default=100)
    parser.add_argument("--iterations", type=int, default=3)
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--minibatch-iters", type=int, default=4)
    parser.add_argument("--num-cells", default="256,256", help="comma-separated hidden sizes")
    parser.add_argument("--message-dim", type=int, default=32)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--device", default="auto", help="auto | cpu | cuda")
    parser.add_argument("--threads", type=int, default=1, help="torch threads; 0 = torch default")
    return parser.parse_args(argv)


def make_setup(args: argparse.Namespace, run_dir: Path) -> TrainingSetup:
    num_cells = [int(n) for n in args.num_cells.split(",") if n.strip()]
    return TrainingSetup(
        scenario=args.scenario,
        scenario_kwargs=SCENARIOS[args.scenario].Config().model_dump(),
        num_envs=args.num_envs,
        max_steps=args.max_steps,
        agent_type="cooperative",
        iterations=args.iterations,
        mode="cooperative",
        model=ModelParams(message_dim=args.message_dim, num_cells=num_cells),
        training=TrainingParams(n_minibatch_iters=args.minibatch_iters),
        run_dir=run_dir,
        seed=args.seed,
        device=args.device,
    )


def build_ours(setup: TrainingSetup) -> Experiment:
    return build_experiment(setup, callbacks=[])


def build_benchmarl_gnn(setup: TrainingSetup) -> Experiment:
    """Plain BenchMARL at the same sizes: MLP encoder -> GNN -> MLP head, one network
    for all agents, on the same task, critic and configs as ours."""
    m = setup.model
    mlp = MlpConfig(
        num_cells=list(m.num_cells),
        activation_class=ACTIVATIONS[m.activation],
        layer_class=nn.Linear,
    )
    gnn = GnnConfig(
        topology="full",
        self_loops=False,
        gnn_class=torch_geometric.nn.conv.GraphConv,
        gnn_kwargs={"aggr": "add"},
        position_key=None,
    )
    actor = SequenceModelConfig(
        model_configs=[mlp, gnn, mlp], intermediate_sizes=[m.message_dim, m.message_dim]
    )
    return build_experiment(setup, callbacks=[], actor=actor)


BUILDERS = {"ours": build_ours, "benchmarl gnn": build_benchmarl_gnn}


def time_run(builder, setup: TrainingSetup) -> float:
    """Seconds of ``experiment.run()`` alone (construction excluded)."""
    experiment = builder(setup)
    start = time.perf_counter()
    experiment.run()
    return time.perf_counter() - start


def main(argv: list[str] | None = None) -> None:
    args = parse_args(argv)
    if args.threads > 0:
        torch.set_num_threads(args.threads)
    frames = args.iterations * args.num_envs * args.max_steps
    seconds: dict[str, list[float]] = {name: [] for name in BUILDERS}
    with tempfile.TemporaryDirectory(prefix="advcomm-bench-") as tmp:
        base = make_setup(args, Path(tmp))
        for repeat in range(args.repeats):
            for name, builder in BUILDERS.items():
                run_dir = Path(tmp) / f"{name.replace(' ', '_')}_{repeat}"
                seconds[name].append(time_run(builder, dataclasses.replace(base, run_dir=run_dir)))
    print(
        f"scenario={args.scenario} num_envs={args.num_envs} max_steps={args.max_steps} "
        f"iterations={args.iterations} minibatch_iters={args.minibatch_iters} "
        f"num_cells={args.num_cells} message_dim={args.message_dim} "
        f"device={resolve_device(base.device)} threads={torch.get_num_threads()} "
        f"repeats={args.repeats}"
    )
    print(f"frames per run: {frames}")
    print(f"{'actor':<14} {'median s':>9} {'frames/s':>10}   runs (s)")
    rates = {}
    for name, times in seconds.items():
        median = statistics.median(times)
        rates[name] = frames / median
        runs = " ".join(f"{t:.2f}" for t in times)
        print(f"{name:<14} {median:>9.2f} {rates[name]:>10.0f}   {runs}")
    print(
        f"ratio (ours / benchmarl gnn): {rates['ours'] / rates['benchmarl gnn']:.2f} (goal >= 1.2)"
    )


if __name__ == "__main__":
    main()
