"""Agent types that differ only in the adversaries' reward (thesis 5.2).

Each rewrite reads the *task* rewards (the environment's, before any rewrite) and writes
``[..., n_adversaries, 1]``; cooperative agents always keep their task reward.
"""

from __future__ import annotations

from torch import Tensor

from advcomm.agents.base import AgentType


def _team_reward(task_reward: Tensor, cooperative: Tensor) -> Tensor:
    """Σ of the cooperative agents' task rewards, ``[..., 1, 1]``."""
    return task_reward.index_select(-2, cooperative).sum(-2, keepdim=True)


class Cooperative(AgentType):
    """The baseline: nobody's reward changes (the task reward is still recorded)."""


class SelfInterested(AgentType):
    """Optimises its own task reward, indifferent to the team's."""


class Disruptive(AgentType):
    """Paid the negated team reward: −Σ cooperative task rewards."""

    def adversary_reward(
        self, task_reward: Tensor, adversaries: Tensor, cooperative: Tensor
    ) -> Tensor:
        own = task_reward.index_select(-2, adversaries)
        return (-_team_reward(task_reward, cooperative)).expand_as(own)


class Malicious(AgentType):
    """Gains from its own task reward and from the team's losses: own − Σ cooperative."""

    def adversary_reward(
        self, task_reward: Tensor, adversaries: Tensor, cooperative: Tensor
    ) -> Tensor:
        own = task_reward.index_select(-2, adversaries)
        return own - _team_reward(task_reward, cooperative)


class Omniscient(Malicious):
    """A malicious agent trained further against the online filter: the same reward,
    its own name, so its policy, logs and runs are told apart from the malicious one."""
