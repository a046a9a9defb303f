"""The role-aware message-passing policy (thesis 5.1): a BenchMARL ``Model``.

Each agent's role encoder turns its observation into a message; messages travel over the
communication graph (i hears j iff ||p_i - p_j|| < comms_range) and are summed at the
receiver; each role's head maps (observation, received sum) to action parameters. Agents
of one role share that role's sub-network. The messages are written to the TensorDict
under ``advcomm.keys.MESSAGE`` so that every later stage reads them from the batch.

With ``message_filter`` the online filter drops the silenced senders' messages before
they are summed (``deliver`` turns the heard messages into each agent's inbox: their sum,
unless a replay or a defence swaps it, :mod:`advcomm.comms.delivery`). While acting, it scores the
window ending at the step and writes who it silenced to ``advcomm.keys.FILTERED``; a
recorded step that carries those flags under :data:`~advcomm.comms.filter.SILENCED` (a
training batch, see :class:`~advcomm.training.filter_flags.FilterFlagsInBatch`) is
replayed with them, so PPO's minibatch passes never run the detector.

With ``adversary_messages="stochastic"`` the adversary's message is an action of its own:
while training rollouts are collected (exploration ``RANDOM``) it is drawn from a Normal
around the encoder's output with a learnt per-dimension std, and its log-probability is
written under ``keys.MESSAGE_LOG_PROB``; a recorded step that carries the drawn message
under ``keys.MESSAGE_SAMPLE`` (see :class:`~advcomm.training.message_samples.
MessageSamplesInBatch`) is replayed with it, so the team hears in PPO what it heard while
acting and the adversary's message is fitted by its own likelihood ratio. Deterministic
rollouts (message logs, evaluation) send the mean.

With ``message_ablation`` each receiver of the team acts on the median of its outputs over
``samples`` random subsets of the senders it hears (one, training the ablation ensemble;
the deployed count, training an attacker against it; :mod:`advcomm.comms.ablation`),
recorded under ``keys.ABLATION_KEPT`` and replayed from ``keys.ABLATION_REPLAY`` in PPO's
minibatches. With ``team_delivery`` the team's inbox is made by a defence's delivery
(``comms.delivery.TEAM_DELIVERIES``) instead of the sum.

Only dense, fixed-shape tensor operations are used (no boolean indexing): BenchMARL and
TorchRL call models with varying leading dims and, for critics, under ``vmap``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import torch
from benchmarl.models.common import Model, ModelConfig
from tensordict import TensorDictBase
from torch import Tensor, nn
from torchrl.envs.utils import ExplorationType, exploration_type
from torchrl.modules import MLP

from advcomm import keys
from advcomm.comms.ablation import MessageAblation, median_over_subsets
from advcomm.comms.delivery import TEAM_DELIVERIES, Delivery, for_the_team, intact
from advcomm.comms.filter import SILENCED, MessageFilter
from advcomm.comms.graph import comms_adjacency

Mode = Literal["cooperative", "adversarial", "detection"]
AdversaryMessages = Literal["deterministic", "stochastic"]
ADVERSARY = "adversary"
ACTIVATIONS: dict[str, type[nn.Module]] = {"tanh": nn.Tanh, "relu": nn.ReLU, "elu": nn.ELU}


def trains(role: str, mode: Mode) -> bool:
    """Whether ``mode`` trains ``role``: cooperative trains every non-adversary role,
    adversarial only the adversary, detection nothing (the critic follows the same rule)."""
    return (mode == "cooperative" and role != ADVERSARY) or (
        mode == "adversarial" and role == ADVERSARY
    )


def check_roles_and_activation(roles: Sequence[str], n_agents: int, activation: str) -> None:
    """What every role model checks first: one role per agent, a known activation."""
    if len(roles) != n_agents:
        raise ValueError(f"roles has {len(roles)} entries but the group has {n_agents} agents")
    if activation not in ACTIVATIONS:
        raise ValueError(f"unknown activation {activation!r}; known: {sorted(ACTIVATIONS)}")


class RoleNetwork(nn.Module):
    """One role's encoder (observation -> message) and head (obs + inbox -> action);
    ``stochastic`` adds the log-std of a message drawn around the encoder's output."""

    def __init__(
        self,
        obs_dim: int,
        message_dim: int,
        out_dim: int,
        num_cells: Sequence[int],
        activation: type[nn.Module],
        device,
        stochastic: bool = False,
    ):
        super().__init__()
        self.encoder = MLP(
            in_features=obs_dim,
            out_features=message_dim,
            num_cells=list(num_cells),
            activation_class=activation,
            device=device,
        )
        self.head = MLP(
            in_features=obs_dim + message_dim,
            out_features=out_dim,
            num_cells=list(num_cells),
            activation_class=activation,
            device=device,
        )
        if stochastic:
            self.message_log_std = nn.Parameter(torch.zeros(message_dim, device=device))


class RolePolicy(Model):
    """Per-role sub-networks over one agent group; see the module docstring."""

    def __init__(
        self,
        roles: Sequence[str],
        message_dim: int,
        num_cells: Sequence[int],
        activation: str,
        comms_range: float,
        mode: Mode,
        adversary_template: str,
        message_filter: Mapping[str, Any] | None = None,
        adversary_messages: AdversaryMessages = "deterministic",
        message_ablation: Mapping[str, int] | None = None,
        team_delivery: str | None = None,
        **kwargs,
    ):
        super().__init__(**kwargs)
        check_roles_and_activation(roles, self.n_agents, activation)
        group = self.agent_group
        self.obs_key = (group, "observation", "obs")
        self.pos_key = (group, "observation", "pos")
        self.in_keys = [self.obs_key, self.pos_key]
        # The critic reuses this class only if configured so; it must never overwrite
        # the messages the actor sent.
        self.writes_messages = not self.is_critic
        if self.writes_messages:
            self.out_keys = [self.out_key, keys.MESSAGE]
        self.roles = tuple(roles)
        self.comms_range = comms_range
        self.message_dim = message_dim
        self.adversary_template = adversary_template
        obs_dim = self.input_spec[self.obs_key].shape[-1]
        out_dim = self.output_leaf_spec.shape[-1]
        if adversary_messages not in ("deterministic", "stochastic"):
            raise ValueError(f"unknown adversary_messages {adversary_messages!r}")
        self.stochastic_messages = adversary_messages == "stochastic" and ADVERSARY in roles
        self.role_nets = nn.ModuleDict(
            {
                role: RoleNetwork(
                    obs_dim,
                    message_dim,
                    out_dim,
                    num_cells,
                    ACTIVATIONS[activation],
                    self.device,
                    stochastic=self.stochastic_messages and role == ADVERSARY,
                )
                for role in dict.fromkeys(self.roles)
            }
        )
        # Agents grouped by role; ``_order`` undoes the grouping.
        self._members = {
            role: torch.tensor([i for i, r in enumerate(self.roles) if r == role])
            for role in self.role_nets
        }
        grouped = torch.cat(list(self._members.values()))
        self.register_buffer("_order", torch.argsort(grouped), persistent=False)
        adversaries = torch.tensor([role == ADVERSARY for role in self.roles]).unsqueeze(-1)
        self.register_buffer("_adversaries", adversaries, persistent=False)
        if self.stochastic_messages:
            self.out_keys = [*self.out_keys, keys.MESSAGE_LOG_PROB]
        self.set_mode(mode)
        # How heard messages become each agent's inbox; replays swap it (comms.delivery).
        self.deliver: Delivery = intact
        if team_delivery is not None:
            self.deliver = for_the_team(TEAM_DELIVERIES[team_delivery], self.adversary_rows)
        # Acting on random subsets of the heard messages (comms.ablation): configured, the
        # subsets of each step recorded for PPO to replay (training the ablation ensemble
        # on one, an attacker against it on the deployed count); set by a defence after
        # loading, the median over several (deployment).
        self.ablation: MessageAblation | None = None
        # Senders the network drops for every receiver, bool [n] (the oracle defence), as
        # the online filter drops the ones it silences.
        self.blocked_senders: Tensor | None = None
        self.records_ablation = message_ablation is not None
        if message_ablation is not None:
            self.ablation = MessageAblation(**{"samples": 1, **message_ablation})
            if self.writes_messages:
                self.out_keys = [*self.out_keys, keys.ABLATION_KEPT]
        self.message_filter = None if message_filter is None else self._filter(message_filter)
        if self.message_filter is not None:
            self.in_keys += [keys.HISTORY_MESSAGES, keys.HISTORY_POS, keys.HISTORY_LEN]
            if self.writes_messages:
                self.out_keys = [*self.out_keys, keys.FILTERED]

    @property
    def adversary_rows(self) -> Tensor:
        """bool [n, 1]: which receivers are adversaries (a defence spares their inbox)."""
        return self._adversaries

    def _filter(self, spec: Mapping[str, Any]) -> MessageFilter:
        """The online filter: a frozen detector plus the threshold rule.

        Per-role normalisation groups each adversary with the role it impersonates: the
        defenders do not know who the adversary is.
        """
        from advcomm.detection import TemporalDetector

        detector = TemporalDetector.load(Path(spec["detector"]))  # scores without gradients
        groups = None
        if spec.get("per_role", False):
            groups = [self.adversary_template if r == ADVERSARY else r for r in self.roles]
        return MessageFilter(
            detector,
            self.comms_range,
            threshold_std=spec.get("threshold_std", 1.0),
            rule=spec.get("rule", "mean_std"),
            groups=groups,
        )

    # ---- training modes -------------------------------------------------------------
    def set_mode(self, mode: Mode) -> None:
        """Freeze every role that ``mode`` does not train (see :func:`trains`)."""
        for role, net in self.role_nets.items():
            net.requires_grad_(trains(role, mode))
        self.mode = mode

    # ---- weights by role ------------------------------------------------------------
    def role_state_dicts(self) -> dict[str, dict[str, Tensor]]:
        return {
            role: {k: v.clone() for k, v in net.state_dict().items()}
            for role, net in self.role_nets.items()
        }

    @torch.no_grad()
    def load_role_state_dicts(self, states: Mapping[str, Mapping[str, Tensor]]) -> None:
        """Load saved roles in place; a role absent from ``states`` (the adversary, the
        first time) starts as a copy of ``adversary_template``'s weights."""
        for role, net in self.role_nets.items():
            source = states.get(role)
            if source is None and role == ADVERSARY:
                source = states.get(self.adversary_template)
            if source is None:
                raise ValueError(
                    f"saved policy has no weights for role {role!r} (it has {sorted(states)})"
                )
            for name, tensor in net.state_dict().items():
                if name == "message_log_std" and name not in source:
                    continue  # a message std the template never had: it starts fresh
                tensor.copy_(source[name])

    # ---- forward --------------------------------------------------------------------
    def _per_role(self, inputs: Tensor, part: str) -> Tensor:
        """Apply each role's ``part`` (encoder or head) to its agents, in agent order."""
        outputs = [
            getattr(self.role_nets[role], part)(inputs.index_select(-2, members.to(inputs.device)))
            for role, members in self._members.items()
        ]
        return torch.cat(outputs, dim=-2).index_select(-2, self._order)

    def _forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        obs = tensordict.get(self.obs_key)
        pos = tensordict.get(self.pos_key)
        messages = self._per_role(obs, "encoder")
        if self.stochastic_messages:
            messages = self._draw_adversary_messages(tensordict, messages)
        senders = None
        if self.message_filter is not None:
            # A recorded step (a PPO minibatch) carries the flags it was acted under: the
            # filter is part of the environment there, and the detector is not run again.
            silenced = tensordict.get(SILENCED, None)
            if silenced is None:
                silenced = self.message_filter(
                    messages,
                    pos,
                    tensordict.get(keys.HISTORY_MESSAGES),
                    tensordict.get(keys.HISTORY_POS),
                    tensordict.get(keys.HISTORY_LEN),
                )
            senders = ~silenced
            if self.writes_messages:
                tensordict.set(keys.FILTERED, silenced)
        if self.blocked_senders is not None:
            allowed = ~self.blocked_senders
            senders = allowed if senders is None else senders & allowed
        heard = comms_adjacency(pos, self.comms_range, senders)
        tensordict.set(self.out_key, self._outputs(tensordict, obs, heard, messages))
        if self.writes_messages:
            tensordict.set(keys.MESSAGE, messages)
        return tensordict

    def _outputs(
        self, tensordict: TensorDictBase, obs: Tensor, heard: Tensor, messages: Tensor
    ) -> Tensor:
        """Every agent's action parameters from the inbox ``deliver`` makes of what it hears;
        with ``ablation``, the team's from random subsets of it (an adversary keeps the
        whole inbox: the ablation ensemble is the team's defence, not the adversary's)."""
        if self.ablation is None:
            return self._head(obs, heard, messages, self.deliver)
        outputs = self._ablated_head(tensordict, obs, heard, messages)
        if bool(self._adversaries.any()):
            whole = self._head(obs, heard, messages, self.deliver)
            outputs = torch.where(self._adversaries, whole, outputs)
        return outputs

    def _head(self, obs: Tensor, heard: Tensor, messages: Tensor, deliver: Delivery) -> Tensor:
        """Each role's head on (observation, inbox) for the heard senders (bool [..., n, n])."""
        inbox = deliver(heard.to(messages.dtype), messages)
        return self._per_role(torch.cat([obs, inbox], dim=-1), "head")

    def _ablated_head(
        self, tensordict: TensorDictBase, obs: Tensor, heard: Tensor, messages: Tensor
    ) -> Tensor:
        """The median of the head's outputs over random subsets of the heard senders: a
        recorded step replays the subsets it was acted on (kept [..., n, samples, n]);
        otherwise they are drawn."""
        kept = tensordict.get(keys.ABLATION_REPLAY, None)
        if kept is None:
            subsets = self.ablation.subsets(heard)
            if self.records_ablation and self.writes_messages:
                tensordict.set(keys.ABLATION_KEPT, subsets.movedim(0, -2))
        else:
            subsets = kept.movedim(-2, 0)
        outputs = [self._head(obs, subset, messages, self.deliver) for subset in subsets]
        return median_over_subsets(torch.stack(outputs))

    def _draw_adversary_messages(self, tensordict: TensorDictBase, means: Tensor) -> Tensor:
        """The messages sent: the team's ``means``, the adversary's drawn (training
        rollouts), replayed (a recorded step) or its mean (deterministic rollouts). Writes
        each agent's message log-probability (0 for the team) under the current weights."""
        std = self.role_nets[ADVERSARY].message_log_std.exp()
        sent = tensordict.get(keys.MESSAGE_SAMPLE, None)
        if sent is None:
            sent = means
            if exploration_type() == ExplorationType.RANDOM:
                sent = means + std * torch.randn_like(means)
            sent = sent.detach()
        messages = torch.where(self._adversaries, sent, means)
        log_prob = torch.distributions.Normal(means, std).log_prob(sent).sum(-1)
        tensordict.set(keys.MESSAGE_LOG_PROB, log_prob * self._adversaries.squeeze(-1))
        return messages


@dataclass
class RolePolicyConfig(ModelConfig):
    """BenchMARL config of :class:`RolePolicy` (Table B: ``num_cells`` [256, 256], Tanh)."""

    roles: Sequence[str] = field(default_factory=tuple)
    message_dim: int = 32
    num_cells: Sequence[int] = (256, 256)
    activation: str = "tanh"
    comms_range: float = 0.35
    mode: Mode = "cooperative"
    adversary_template: str = "cooperative"
    # {"detector": path, "threshold_std": 1.0, "rule": "mean_std", "per_role": False}
    message_filter: dict[str, Any] | None = None
    adversary_messages: AdversaryMessages = "deterministic"
    # {"k": messages kept per receiver, "seed": the draws' generator, "samples": subsets
    # per step (1 unless given)}: act on the median over subsets, recorded for PPO
    message_ablation: dict[str, int] | None = None
    # a name of comms.delivery.TEAM_DELIVERIES: the team's inbox (a defence's), not the sum
    team_delivery: str | None = None

    @staticmethod
    def associated_class():
        return RolePolicy


class StandStill(nn.Module):
    """A head whose action parameters are all 0: a deterministic rollout's mean action."""

    def __init__(self, out_dim: int):
        super().__init__()
        self.out_dim = out_dim

    def forward(self, inputs: Tensor) -> Tensor:
        return inputs.new_zeros(*inputs.shape[:-1], self.out_dim)


def stand_still(model: RolePolicy) -> None:
    """Make every role's head act 0, so a deterministic rollout of ``model`` is the team
    standing still on the same seeded episodes: the floor its advantage is measured from."""
    for network in model.role_nets.values():
        network.head = StandStill(network.head[-1].out_features)
