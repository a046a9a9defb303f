"""Deterministic evaluation rollouts that record every message, position and reward."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torch import Tensor
from torchrl.envs import Compose, ExplorationType, TransformedEnv, set_exploration_type
from tqdm import trange

from advcomm import keys
from advcomm.comms.graph import comms_adjacency
from advcomm.scenarios.base import CommsScenario
from advcomm.training.task import AdvcommTask

# Root key of the landmark positions recorded at each step, {kind: [batch, n, 2]}.
LANDMARKS = "landmarks"


def make_env(
    scenario: str,
    scenario_kwargs: Mapping[str, Any],
    max_steps: int,
    agent_type: str,
    agent_params: Mapping[str, Any],
    num_envs: int,
    seed: int,
    device: str = "cpu",
    message_history: Mapping[str, int] | None = None,
) -> TransformedEnv:
    """The environment training used: the same task class and agent-type transform
    (plus the message history the online filter reads, when given)."""
    config = {
        "max_steps": max_steps,
        "scenario_kwargs": dict(scenario_kwargs),
        "agent_type": agent_type,
        "agent_params": dict(agent_params),
    }
    if message_history is not None:
        config["message_history"] = dict(message_history)
    task = AdvcommTask(name=scenario, config=config)
    base = task.get_env_fun(num_envs, True, seed, device)()
    return TransformedEnv(base, Compose(*task.get_env_transforms(base)))


def _recording_landmarks(
    actor: TensorDictModuleBase, scenario: CommsScenario
) -> Callable[[TensorDictBase], TensorDictBase]:
    """``actor``, first writing the landmark positions the step's action sees into the
    step's tensordict: the environment's output carries agents' positions only."""

    def policy(td: TensorDictBase) -> TensorDictBase:
        for kind, positions in scenario.landmark_positions().items():
            td.set((LANDMARKS, kind), positions)
        return actor(td)

    return policy


def record_rollouts(
    env: TransformedEnv,
    actor: TensorDictModuleBase,
    episodes: int,
    max_steps: int,
    comms_range: float,
) -> dict[str, Any]:
    """Arrays of a message log for ``episodes`` full episodes (deterministic actions).

    Step t holds the message sent at t (from the observation at t), the positions of
    agents and landmarks, who the filter silenced and the delivered communication graph
    at t, and the rewards the step's action earned. ``landmarks`` is {kind: array};
    ``events`` is {counter: [episodes, agents]}, each ``info`` counter of the scenario
    summed over the episode's steps.
    """
    num_envs = env.batch_size[0]
    policy = _recording_landmarks(actor, env.base_env._env.scenario)
    parts, landmark_parts, event_parts = [], [], []
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
        for _ in trange(math.ceil(episodes / num_envs), desc="rollouts", unit="batch"):
            td = env.rollout(max_steps, policy, auto_reset=True, break_when_any_done=False)
            parts.append(
                {
                    "messages": td.get(keys.MESSAGE),
                    "positions": td.get(keys.POS),
                    "task_rewards": td.get(("next", *keys.TASK_REWARD)).squeeze(-1),
                    "train_rewards": td.get(("next", *keys.REWARD)).squeeze(-1),
                    "filtered": td.get(keys.FILTERED, None),
                }
            )
            landmark_parts.append(td.get(LANDMARKS, None))
            event_parts.append(episode_counts(td))
    if parts[0]["filtered"] is None:  # no filter: nobody was ever silenced
        for part in parts:
            part["filtered"] = torch.zeros_like(part["task_rewards"], dtype=torch.bool)
    arrays = {name: torch.cat([p[name] for p in parts])[:episodes] for name in parts[0]}
    # who actually heard whom: silenced senders reach nobody
    arrays["adjacency"] = comms_adjacency(arrays["positions"], comms_range, ~arrays["filtered"])
    landmarks = {}
    if landmark_parts[0] is not None:  # None: a scenario without landmarks
        stacked = torch.cat(landmark_parts)[:episodes]
        landmarks = {kind: value.cpu().numpy() for kind, value in stacked.items()}
    events = {
        name: torch.cat([part[name] for part in event_parts])[:episodes].cpu().numpy()
        for name in event_parts[0]
    }
    return {name: value.cpu().numpy() for name, value in arrays.items()} | {
        "landmarks": landmarks,
        "events": events,
    }


def episode_counts(td: TensorDictBase) -> dict[str, Tensor]:
    """Each ``info`` counter of a rollout [envs, steps, agents, 1], summed over the steps:
    {counter: float32 [envs, agents]}."""
    info = td.get(("next", keys.GROUP, "info"), None)
    if info is None:  # a scenario without counters
        return {}
    return {
        name: info.get(name).float().sum(dim=1).squeeze(-1)
        for name in info.keys(include_nested=False, leaves_only=True)
    }
