"""Params -> a BenchMARL IPPO experiment with the role policy and the per-role critic,
resumable from checkpoints."""

from __future__ import annotations

import pickle
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import torch
from benchmarl.algorithms import IppoConfig
from benchmarl.experiment import Experiment, ExperimentConfig
from benchmarl.models.common import ModelConfig

from advcomm.devices import resolve_device
from advcomm.models.role_critic import RoleCriticConfig
from advcomm.models.role_policy import ADVERSARY, Mode, RolePolicy, RolePolicyConfig
from advcomm.params import ModelParams, TrainingParams
from advcomm.training.ablation_in_batch import AblationInBatch
from advcomm.training.adversary_ppo import AdversaryIppoConfig
from advcomm.training.curves import CurveCallback, truncate_curve
from advcomm.training.filter_flags import FilterFlagsInBatch
from advcomm.training.message_samples import MessageSamplesInBatch
from advcomm.training.task import AdvcommTask, scenario_roles
from advcomm.training.warmup import CriticWarmup
from advcomm.validation import InputFileError


@dataclass(frozen=True)
class TrainingSetup:
    """Everything one training stage needs, already validated."""

    scenario: str
    scenario_kwargs: Mapping[str, Any]
    num_envs: int
    max_steps: int
    agent_type: str
    iterations: int
    mode: Mode
    model: ModelParams
    training: TrainingParams
    run_dir: Path
    seed: int = 0
    device: str = "auto"
    agent_params: Mapping[str, Any] = field(default_factory=dict)
    adversary_template: str = "cooperative"
    # The online filter inside the training rollouts (omniscient adversaries):
    # {"detector": path, "window": W, "threshold_std", "rule", "per_role"}.
    message_filter: Mapping[str, Any] | None = None
    # Acting on the median over random subsets of the heard messages (the ablation
    # ensemble's team): {"k": messages kept per receiver, "seed": the draws' generator,
    # "samples": subsets per step, 1 unless given}.
    message_ablation: Mapping[str, int] | None = None
    # The team's inbox made by a defence's delivery (comms.delivery.TEAM_DELIVERIES).
    team_delivery: str | None = None

    @property
    def frames_per_iteration(self) -> int:
        return self.num_envs * self.max_steps

    @cached_property
    def roles(self) -> tuple[str, ...]:
        return scenario_roles(self.scenario, dict(self.scenario_kwargs))

    @property
    def stochastic_messages(self) -> bool:
        """Whether the adversary trained here draws its messages (``training.adversary_
        messages``); cooperative training has no adversary to draw them."""
        return (
            self.training.adversary_messages == "stochastic"
            and self.mode == "adversarial"
            and ADVERSARY in self.roles
        )


def ippo_config(
    roles: Sequence[str] = (),
    mode: Mode = "cooperative",
    standardise: bool = False,
    stochastic_messages: bool = False,
) -> AdversaryIppoConfig:
    """BenchMARL's IPPO defaults, with a Normal (not TanhNormal) policy and, in adversarial
    mode, the adversary's advantage (``standardise``: standardised over the batch) on the
    team's likelihood terms, and its drawn messages in its likelihood ratio
    (``stochastic_messages``; :mod:`advcomm.training.adversary_ppo`).

    TanhNormal's log-probability overflows once a policy saturates: a frozen cooperative
    policy fed faulty readings produced log-probs of 4e6 and a NaN PPO loss at the first
    update. A Normal policy with VMAS clamping the actions to their bounds stays finite.
    """
    defaults = vars(IppoConfig.get_from_yaml())
    return AdversaryIppoConfig(
        **{**defaults, "use_tanh_normal": False},
        roles=tuple(roles),
        mode=mode,
        standardise_adversary_advantage=standardise,
        stochastic_messages=stochastic_messages,
    )


def experiment_config(setup: TrainingSetup, restore_file: Path | None) -> ExperimentConfig:
    cfg = ExperimentConfig.get_from_yaml()
    device = resolve_device(setup.device)
    cfg.sampling_device = cfg.train_device = cfg.buffer_device = device
    t = setup.training
    cfg.gamma, cfg.lr, cfg.adam_eps, cfg.clip_grad_val = t.gamma, t.lr, t.adam_eps, t.clip_grad_val
    cfg.polyak_tau = t.polyak_tau
    cfg.exploration_eps_init, cfg.exploration_eps_end = (
        t.exploration_eps_init,
        t.exploration_eps_end,
    )
    cfg.exploration_anneal_frames = t.exploration_anneal_frames
    frames = setup.frames_per_iteration
    cfg.on_policy_collected_frames_per_batch = frames
    cfg.on_policy_n_envs_per_worker = setup.num_envs
    cfg.on_policy_n_minibatch_iters = t.n_minibatch_iters
    cfg.on_policy_minibatch_size = min(t.minibatch_size, frames)
    cfg.max_n_iters, cfg.max_n_frames = setup.iterations, None
    cfg.evaluation, cfg.render, cfg.loggers, cfg.create_json = False, False, [], False
    cfg.checkpoint_interval = t.checkpoint_every * frames
    cfg.checkpoint_at_end = True
    cfg.keep_checkpoints_num = 2
    setup.run_dir.mkdir(parents=True, exist_ok=True)
    cfg.save_folder = str(setup.run_dir)
    cfg.restore_file = str(restore_file) if restore_file else None
    return cfg


def make_task(setup: TrainingSetup) -> AdvcommTask:
    config = {
        "max_steps": setup.max_steps,
        "scenario_kwargs": dict(setup.scenario_kwargs),
        "agent_type": setup.agent_type,
        "agent_params": dict(setup.agent_params),
    }
    if setup.message_filter is not None:
        config["message_history"] = {
            "window": setup.message_filter["window"],
            "message_dim": setup.model.message_dim,
        }
    return AdvcommTask(name=setup.scenario, config=config)


def actor_config(setup: TrainingSetup) -> RolePolicyConfig:
    m = setup.model
    return RolePolicyConfig(
        roles=setup.roles,
        message_dim=m.message_dim,
        num_cells=list(m.num_cells),
        activation=m.activation,
        comms_range=setup.scenario_kwargs["comms_range"],
        mode=setup.mode,
        adversary_template=setup.adversary_template,
        message_filter=None
        if setup.message_filter is None
        else {k: v for k, v in setup.message_filter.items() if k != "window"},
        adversary_messages="stochastic" if setup.stochastic_messages else "deterministic",
        message_ablation=None if setup.message_ablation is None else dict(setup.message_ablation),
        team_delivery=setup.team_delivery,
    )


def critic_config(setup: TrainingSetup) -> RoleCriticConfig:
    """The policy's roles, sizes and mode, so each role's value is fitted to its own reward;
    the adversary's reads every agent's observation when ``training.adversary_critic`` is
    ``joint``."""
    m = setup.model
    joint = (ADVERSARY,) if setup.training.adversary_critic == "joint" else ()
    return RoleCriticConfig(
        roles=setup.roles,
        num_cells=list(m.num_cells),
        activation=m.activation,
        mode=setup.mode,
        joint_roles=joint,
    )


def build_experiment(
    setup: TrainingSetup,
    callbacks: list,
    restore_file: Path | None = None,
    actor: ModelConfig | None = None,
) -> Experiment:
    """IPPO on the setup's task; ``actor`` replaces the role policy (benchmarks do).

    With the online filter, the collected flags are put into the batch
    (:class:`FilterFlagsInBatch`, after the other callbacks, which see the batch as
    collected), so that PPO's minibatches reuse them; so are stochastic adversaries'
    drawn messages (:class:`MessageSamplesInBatch`), and the ablation ensemble's subsets
    (:class:`AblationInBatch`).
    """
    if setup.message_filter is not None:
        callbacks = [*callbacks, FilterFlagsInBatch()]
    if setup.message_ablation is not None:
        callbacks = [*callbacks, AblationInBatch()]
    if setup.stochastic_messages:
        callbacks = [*callbacks, MessageSamplesInBatch()]
    return Experiment(
        task=make_task(setup),
        algorithm_config=ippo_config(
            setup.roles,
            setup.mode,
            setup.training.adversary_advantage == "standardised",
            setup.stochastic_messages,
        ),
        model_config=actor or actor_config(setup),
        critic_model_config=critic_config(setup),
        seed=setup.seed,
        config=experiment_config(setup, restore_file),
        callbacks=callbacks,
    )


def policy_model(experiment: Experiment) -> RolePolicy:
    return next(m for m in experiment.policy.modules() if isinstance(m, RolePolicy))


def latest_checkpoint(run_dir: Path) -> Path | None:
    """The newest *readable* BenchMARL checkpoint under ``run_dir``.

    A kill during ``torch.save`` leaves a truncated newest file; BenchMARL keeps the one
    before it, so resuming falls back to that instead of failing. Probing and BenchMARL's
    own restore load with ``weights_only=True`` (BenchMARL's checkpoint is tensors and
    plain data), so a checkpoint that would run code when unpickled is refused.
    """
    number = re.compile(r"checkpoint_(\d+)\.pt$")
    found = sorted(
        run_dir.glob("**/checkpoints/checkpoint_*.pt"),
        key=lambda p: int(number.search(p.name).group(1)),
        reverse=True,
    )
    for path in found:
        try:
            torch.load(path, map_location="cpu", weights_only=True)
        except pickle.UnpicklingError as err:
            if "Weights only load failed" in str(err):  # objects, not data: never unpickle
                raise InputFileError(
                    f"{path}: checkpoint holds objects other than tensors and plain data; "
                    "refusing to load it (delete it to train afresh)"
                ) from None
            continue  # truncated: try the previous one
        except Exception:  # truncated or not a checkpoint: try the previous one
            continue
        return path
    return None


def train(
    setup: TrainingSetup,
    curve_path: Path,
    init_roles: Mapping[str, Mapping[str, torch.Tensor]] | None = None,
    on_row: Callable[[dict], None] | None = None,
) -> RolePolicy:
    """Train (or resume from the last checkpoint) and return the trained policy model.

    ``init_roles`` seeds a fresh run (the cooperative weights for adversary training);
    such a run's critic is fresh, so it is warmed up before the first actor update. A
    resumed run takes every weight, the critic's included, from its checkpoint instead.
    """
    checkpoint = latest_checkpoint(setup.run_dir)
    callbacks: list = [CurveCallback(curve_path, setup.roles, on_row)]
    if checkpoint is None and init_roles is not None:
        callbacks.append(CriticWarmup())
    experiment = build_experiment(setup, callbacks, restore_file=checkpoint)
    model = policy_model(experiment)
    if checkpoint is not None:
        truncate_curve(curve_path, experiment.n_iters_performed)
    else:
        curve_path.unlink(missing_ok=True)
        if init_roles is not None:
            model.load_role_state_dicts(init_roles)
    experiment.run()
    return model
