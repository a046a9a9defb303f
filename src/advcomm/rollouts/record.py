"""A saved policy's deterministic rollouts as a message log (stage collect_messages)."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import torch

from advcomm.messages import MessageLog, read_log
from advcomm.models.role_policy import RolePolicy
from advcomm.params import Params
from advcomm.roles import ADVERSARY
from advcomm.rollouts.actor import ippo_actor, role_policy
from advcomm.rollouts.collect import make_env, record_rollouts
from advcomm.training.policy_file import check_policy_task, load_policy
from advcomm.training.stage import adversary_template
from advcomm.validation import InputFileError


def log_roles(roles: Sequence[str], agent_type: str) -> tuple[str, ...]:
    """Scenario roles with ``adversary`` replaced by the agent type it was trained as."""
    return tuple(agent_type if role == ADVERSARY else role for role in roles)


def check_same_episodes(path: Path, params: Params, remedy: str) -> MessageLog:
    """The log at ``path``, refused unless it holds the episodes ``params`` would replay
    (its seed and episode count): a replay is paired with it episode by episode."""
    log = read_log(path)
    collected = (log.metadata["seed"], log.n_episodes)
    if collected != (params.seed, params.collect.episodes):
        raise InputFileError(
            f"{path} holds other episodes (seed, episodes) = {collected}, params "
            f"ask for {(params.seed, params.collect.episodes)}: {remedy}"
        )
    return log


def message_log(
    params: Params,
    scenario: str,
    agent_type: str,
    policy: Path,
    detector: Path | None = None,
    window: int | None = None,
    n_adversaries: int | None = None,
    adjust: Callable[[RolePolicy], None] | None = None,
    filter_overrides: Mapping[str, Any] | None = None,
) -> MessageLog:
    """Roll the policy out for ``collect.episodes`` seeded episodes and log everything.

    With ``detector`` (and its ``window``), the online filter runs inside the policy;
    the episodes are the same seeded ones as without it; ``filter_overrides`` replace
    settings of ``detection.filter`` (another rule). ``n_adversaries`` adds more
    adversaries than the policy was trained with; they share its adversary sub-network.
    ``adjust`` changes the loaded policy before the rollouts (a scripted attack does, and
    so does a replay with another delivery of the messages). Every episode runs side by
    side, one per environment.
    """
    role_states, meta = load_policy(policy)
    if n_adversaries is None:
        n_adversaries = sum(role == ADVERSARY for role in meta["roles"])
    config = params.scenario_config(scenario, n_adversaries=n_adversaries)
    check_policy_task(policy, meta, scenario, config.model_dump())
    section = params.scenarios[scenario]
    episodes = params.collect.episodes
    torch.manual_seed(params.seed)
    env = make_env(
        scenario,
        config.model_dump(),
        section.max_steps,
        agent_type,
        params.agents.params_of(agent_type),
        num_envs=episodes,  # side by side: a step costs about the same at any width
        seed=params.seed,
        message_history=None
        if detector is None
        else {"window": window, "message_dim": meta["model"]["message_dim"]},
    )
    message_filter = None
    if detector is not None:
        message_filter = {
            "detector": str(detector),
            **params.detection.filter.model_dump(),
            **(filter_overrides or {}),
        }
    model = role_policy(
        env,
        env.base_env._env.scenario.roles,
        meta["model"],
        config.comms_range,
        role_states,
        adversary_template=adversary_template(scenario),
        message_filter=message_filter,
    )
    if adjust is not None:
        adjust(model)
    arrays = record_rollouts(
        env, ippo_actor(env, model), episodes, section.max_steps, config.comms_range
    )
    return MessageLog(
        **arrays,
        roles=log_roles(model.roles, agent_type),
        metadata={
            "scenario": scenario,
            "agent_type": agent_type,
            "policy": str(policy),
            "seed": params.seed,
            "params_hash": params.digest(),
            "comms_range": config.comms_range,
            # everything the scenario ran with: sizes and ranges for drawing its landmarks
            "scenario_config": config.model_dump(),
            "detector": None if detector is None else str(detector),
        },
    )
