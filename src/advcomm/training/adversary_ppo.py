"""IPPO in which the adversary's messages are trained on the adversary's advantage.

An adversary acts on the team through two channels: its own actions, and the messages the
team hears. Its messages change the team's action distribution
``pi_team(a_i | o_i, inbox(m_adv(theta)))``, so the policy gradient of the adversary's
return has, besides its own action's term, one term per team agent:
``grad_theta log pi_team(a_i | ...) * A_adv``. The team's weights are frozen, so that term
reaches only the adversary's message encoder, through the differentiable inbox.

BenchMARL's IPPO weighs every agent's likelihood term by that agent's own advantage. In
adversarial training that made the team's terms train the adversary's messages on the
*team's* advantage: a disruptive adversary's encoder was pushed to help the team, and its
return fell while it trained. Here, in adversarial mode, every team agent's advantage is
replaced by the adversaries' (their mean, when several train at once) after GAE; the
team's value targets are untouched and its critic stays frozen. Cooperative training is
plain IPPO.

With ``standardise_adversary_advantage`` the adversaries' advantage is standardised over
the collected batch first (zero mean, unit std). IPPO uses raw advantages; a reward
summed over the team (−Σ team) has several times the team's scale and noise, and
centring it removes the part of the batch's mean return that the adversary's fresh
critic has not yet learnt.

With stochastic adversary messages (``adversary_messages="stochastic"``, see
:mod:`advcomm.models.role_policy`) the adversary's likelihood ratio also covers the
message it drew: its log-weight gains ``log p(m | theta) - log p_collected(m)``. The team
then replays the messages it heard, so its terms no longer depend on the adversary's
weights and the message is fitted by the adversary's own term alone.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import torch
from benchmarl.algorithms import Ippo, IppoConfig
from tensordict import TensorDictBase
from torchrl.objectives import ClipPPOLoss, LossModule

from advcomm import keys
from advcomm.models.role_policy import ADVERSARY, Mode


class MessagePPOLoss(ClipPPOLoss):
    """Clipped PPO whose per-agent log-weight adds the change in the log-probability of
    the message each agent sent (non-zero for stochastic adversaries only)."""

    def _log_weight(self, tensordict: TensorDictBase, adv_shape: torch.Size):
        log_weight, dist, kl_approx = super()._log_weight(tensordict, adv_shape)
        # the actor has just written the current message log-probs into ``tensordict``
        change = tensordict.get(keys.MESSAGE_LOG_PROB) - tensordict.get(
            keys.MESSAGE_LOG_PROB_COLLECTED
        )
        change = change.unsqueeze(-1)
        return log_weight + change, dist, kl_approx - change


class AdversaryIppo(Ippo):
    """IPPO whose team likelihood terms carry the adversary's advantage (see module)."""

    def __init__(
        self,
        roles: Sequence[str],
        mode: Mode,
        standardise_adversary_advantage: bool = False,
        stochastic_messages: bool = False,
        **kwargs,
    ):
        super().__init__(**kwargs)
        self.stochastic_messages = stochastic_messages
        self.adversary_mask = torch.tensor([role == ADVERSARY for role in roles])
        self.messages_on_adversary_advantage = mode == "adversarial" and bool(
            self.adversary_mask.any()
        )
        self.standardise = standardise_adversary_advantage

    def _get_loss(self, group: str, policy_for_loss, continuous: bool) -> tuple[LossModule, bool]:
        """IPPO's loss; with stochastic messages the same loss, keys and estimator in
        :class:`MessagePPOLoss` (it adds no state, only the message term)."""
        loss, target = super()._get_loss(group, policy_for_loss, continuous)
        if self.stochastic_messages:
            loss.__class__ = MessagePPOLoss
        return loss, target

    def process_batch(self, group: str, batch: TensorDictBase) -> TensorDictBase:
        batch = super().process_batch(group, batch)
        if self.messages_on_adversary_advantage:
            key = (group, "advantage")
            advantage = batch.get(key)  # [..., n_agents, 1]
            mask = self.adversary_mask.to(advantage.device).unsqueeze(-1)
            if self.standardise:
                own = advantage[..., mask.squeeze(-1), :]
                scaled = (advantage - own.mean()) / own.std().clamp_min(1e-8)
                advantage = torch.where(mask, scaled, advantage)
            adversaries = (advantage * mask).sum(-2, keepdim=True) / mask.sum()
            batch.set(key, torch.where(mask, advantage, adversaries.expand_as(advantage)))
        return batch


@dataclass
class AdversaryIppoConfig(IppoConfig):
    """BenchMARL's IPPO config plus the roles and mode that decide whose advantage the
    team's likelihood terms carry, and whether the adversaries' is standardised."""

    roles: Sequence[str] = field(default_factory=tuple)
    mode: Mode = "cooperative"
    standardise_adversary_advantage: bool = False
    stochastic_messages: bool = False

    @staticmethod
    def associated_class() -> type[Ippo]:
        return AdversaryIppo
