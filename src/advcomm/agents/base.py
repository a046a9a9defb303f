"""What every agent type shares: which agents it acts on, and the task reward it records.

An agent type (thesis 5.2) is a TorchRL ``Transform`` on the environment. It changes only
the agents listed as ``adversaries``; ``cooperative`` are the agents whose task rewards
disruptive and malicious agents work against (default: every other agent). Every type,
the cooperative one included, copies the environment's reward to ``("agents",
"task_reward")`` before rewriting ``("agents", "reward")``, so reports read one key
whatever the type (``docs/architecture.md``, "Reported returns").

``task_reward`` is declared in the observation spec (as TorchRL's ``RewardSum`` declares
``episode_reward``), not in the reward spec: a second reward key would make
``env.reward_key`` ambiguous and break BenchMARL's ``RewardSum(reset_keys=["_reset"])``,
which pairs one reset key with each reward key. It is zero after a reset.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import torch
from tensordict import TensorDictBase
from tensordict.utils import NestedKey
from torch import Tensor
from torchrl.data import Composite
from torchrl.envs.transforms import Transform

from advcomm.keys import REWARD, TASK_REWARD
from advcomm.scenarios.base import ADVERSARY, CommsScenario


def agent_indices(roles: Sequence[str]) -> tuple[list[int], list[int]]:
    """Split a scenario's ``roles`` into (cooperative, adversaries) agent indices.

    Adversaries are the agents with role ``'adversary'``; every other role (cooperative,
    VIP, regular) is on the team.
    """
    cooperative = [i for i, role in enumerate(roles) if role != ADVERSARY]
    adversaries = [i for i, role in enumerate(roles) if role == ADVERSARY]
    return cooperative, adversaries


def _checked_indices(name: str, indices: Sequence[int]) -> list[int]:
    values = [int(i) for i in indices]
    if any(i < 0 for i in values):
        raise ValueError(f"{name} must be non-negative agent indices, got {values}")
    if len(set(values)) != len(values):
        raise ValueError(f"{name} has repeated agent indices: {values}")
    return values


def _long(values: list[int], device: torch.device) -> Tensor:
    return torch.tensor(values, dtype=torch.long, device=device)


class AgentType(Transform):
    """Base agent type: records the task reward; adversaries keep it unless overridden.

    Subclasses override :meth:`adversary_reward` (reward rewrites) or extend
    :meth:`_call` / :meth:`_reset` (observation changes), nothing else.
    """

    def __init__(
        self,
        adversaries: Sequence[int],
        cooperative: Sequence[int] | None = None,
        *,
        reward_key: NestedKey = REWARD,
        task_reward_key: NestedKey = TASK_REWARD,
    ) -> None:
        super().__init__(in_keys=[reward_key], out_keys=[reward_key, task_reward_key])
        self.adversaries = _checked_indices("adversaries", adversaries)
        self.cooperative = (
            None if cooperative is None else _checked_indices("cooperative", cooperative)
        )
        if self.cooperative is not None and set(self.adversaries) & set(self.cooperative):
            raise ValueError(
                f"agents cannot be both adversaries and cooperative: adversaries="
                f"{self.adversaries}, cooperative={self.cooperative}"
            )
        self.reward_key = reward_key
        self.task_reward_key = task_reward_key
        self._index_cache: dict[tuple[int, torch.device], tuple[Tensor, Tensor]] = {}

    # ---- what subclasses override -----------------------------------------------------
    @classmethod
    def params_from_scenario(cls, scenario: CommsScenario) -> dict[str, Any]:
        """Constructor params that come from the scenario, not from params.yaml (e.g. a
        faulty sensor's range); none by default."""
        return {}

    def adversary_reward(
        self, task_reward: Tensor, adversaries: Tensor, cooperative: Tensor
    ) -> Tensor:
        """The adversaries' reward ``[..., n_adversaries, 1]`` from every agent's task reward
        ``[..., n_agents, 1]``; ``adversaries`` / ``cooperative`` are index tensors."""
        return task_reward.index_select(-2, adversaries)

    # ---- shared machinery -------------------------------------------------------------
    def indices(self, n_agents: int, device: torch.device) -> tuple[Tensor, Tensor]:
        """(adversaries, cooperative) as long tensors, checked against ``n_agents``."""
        cached = self._index_cache.get((n_agents, device))
        if cached is not None:
            return cached
        cooperative = self.cooperative
        if cooperative is None:
            cooperative = [i for i in range(n_agents) if i not in self.adversaries]
        out_of_range = [i for i in [*self.adversaries, *cooperative] if i >= n_agents]
        if out_of_range:
            raise ValueError(
                f"{type(self).__name__}: agent indices {out_of_range} out of range for "
                f"{n_agents} agents"
            )
        cached = (_long(self.adversaries, device), _long(cooperative, device))
        self._index_cache[(n_agents, device)] = cached
        return cached

    def _call(self, next_tensordict: TensorDictBase) -> TensorDictBase:
        reward = next_tensordict.get(self.reward_key)
        # An earlier agent type in a Compose already recorded the untouched task reward.
        task_reward = next_tensordict.get(self.task_reward_key, None)
        if task_reward is None:
            task_reward = reward.clone()
            next_tensordict.set(self.task_reward_key, task_reward)
        adversaries, cooperative = self.indices(reward.shape[-2], reward.device)
        if adversaries.numel():
            rewritten = self.adversary_reward(task_reward, adversaries, cooperative)
            next_tensordict.set(self.reward_key, reward.index_copy(-2, adversaries, rewritten))
        return next_tensordict

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        """Offline use on one step's ``next`` tensordict (reward at ``reward_key``)."""
        return self._call(tensordict)

    def _reset(
        self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase
    ) -> TensorDictBase:
        if self.task_reward_key not in tensordict_reset.keys(include_nested=True):
            spec = self.parent.full_reward_spec[self.reward_key]
            tensordict_reset.set(self.task_reward_key, spec.zero())
        return tensordict_reset

    def transform_output_spec(self, output_spec: Composite) -> Composite:
        reward_spec = output_spec["full_reward_spec"][self.reward_key]
        self.indices(reward_spec.shape[-2], reward_spec.device)  # fail early on bad indices
        output_spec = output_spec.clone()
        output_spec["full_observation_spec"][self.task_reward_key] = reward_spec.clone()
        return super().transform_output_spec(output_spec)

    def clone(self) -> AgentType:
        copy = super().clone()
        copy._index_cache = {}
        return copy

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}(adversaries={self.adversaries}, "
            f"cooperative={'others' if self.cooperative is None else self.cooperative})"
        )
