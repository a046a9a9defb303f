"""The critic per role: IPPO's value network as a BenchMARL ``Model``, one MLP per role.

BenchMARL's MLP critic with ``share_param_critic`` is one network for the whole group, so
in adversary training the adversary's value was fitted mostly to the team's rewards while
it trains on a rewritten one. Here each role has its own value MLP (the actor's role ->
sub-network mapping, the adversary being its own role), applied per agent to the agent's
own observation, so a role's value is fitted only to its own agents' training reward.
A role in ``joint_roles`` reads, beside its own observation, every agent's: the value of a
reward summed over the team (the disruptive and malicious rewrites) depends on where the
team is, which one agent's observation does not hold. This is a training-time input
only, as in centralised-critic PPO: the actor still acts on its own observation and inbox.
Roles freeze with the actor's mode (:func:`~advcomm.models.role_policy.trains`): during
adversary training the team's critic, like its actor, never changes.

Agents are split into runs of consecutive agents with one role; the scenarios' layouts
(each role's agents together, adversaries last) cost one MLP call per role on views of
the input, with no gather. Only fixed-shape operations: TorchRL calls critics under
``vmap``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from itertools import groupby

import torch
from benchmarl.models.common import Model, ModelConfig
from tensordict import TensorDictBase
from torch import nn
from torchrl.modules import MLP

from advcomm.models.role_policy import ACTIVATIONS, Mode, check_roles_and_activation, trains


def role_runs(roles: Sequence[str]) -> list[tuple[str, int, int]]:
    """Maximal runs of consecutive agents sharing a role: ``(role, first agent, length)``."""
    runs, start = [], 0
    for role, members in groupby(roles):
        length = len(list(members))
        runs.append((role, start, length))
        start += length
    return runs


class RoleCritic(Model):
    """Per-role value MLPs over one agent group; see the module docstring."""

    def __init__(
        self,
        roles: Sequence[str],
        num_cells: Sequence[int],
        activation: str,
        mode: Mode,
        joint_roles: Sequence[str] = (),
        **kwargs,
    ):
        super().__init__(**kwargs)
        check_roles_and_activation(roles, self.n_agents, activation)
        if self.centralised or not self.input_has_agent_dim:
            raise ValueError("RoleCritic values each agent from its own input, not a global one")
        self.roles = tuple(roles)
        self.joint_roles = frozenset(joint_roles) & set(self.roles)
        in_dim = sum(spec.shape[-1] for spec in self.input_spec.values(True, True))
        out_dim = self.output_leaf_spec.shape[-1]
        self.role_nets = nn.ModuleDict(
            {
                role: MLP(
                    in_features=in_dim * (1 + self.n_agents if role in self.joint_roles else 1),
                    out_features=out_dim,
                    num_cells=list(num_cells),
                    activation_class=ACTIVATIONS[activation],
                    device=self.device,
                )
                for role in dict.fromkeys(self.roles)
            }
        )
        self._runs = role_runs(self.roles)
        self.set_mode(mode)

    def set_mode(self, mode: Mode) -> None:
        """Freeze every role that ``mode`` does not train, as the actor does."""
        for role, net in self.role_nets.items():
            net.requires_grad_(trains(role, mode))
        self.mode = mode

    def _forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        inputs = torch.cat([tensordict.get(key) for key in self.in_keys], dim=-1)
        everyone = inputs.flatten(-2, -1).unsqueeze(-2) if self.joint_roles else None
        values = []
        for role, start, length in self._runs:
            own = inputs.narrow(-2, start, length)
            if role in self.joint_roles:
                own = torch.cat([own, everyone.expand(*own.shape[:-1], -1)], dim=-1)
            values.append(self.role_nets[role](own))
        tensordict.set(self.out_key, values[0] if len(values) == 1 else torch.cat(values, -2))
        return tensordict


@dataclass
class RoleCriticConfig(ModelConfig):
    """BenchMARL config of :class:`RoleCritic` (the policy's ``num_cells`` and activation;
    ``joint_roles`` read every agent's observation)."""

    roles: Sequence[str] = field(default_factory=tuple)
    num_cells: Sequence[int] = (256, 256)
    activation: str = "tanh"
    mode: Mode = "cooperative"
    joint_roles: Sequence[str] = ()

    @staticmethod
    def associated_class():
        return RoleCritic
