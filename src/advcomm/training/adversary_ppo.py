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
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import torch
from benchmarl.algorithms import Ippo, IppoConfig
from tensordict import TensorDictBase

from advcomm.models.role_policy import ADVERSARY, Mode


class AdversaryIppo(Ippo):
    """IPPO whose team likelihood terms carry the adversary's advantage (see module)."""

    def __init__(
        self,
        roles: Sequence[str],
        mode: Mode,
        standardise_adversary_advantage: bool = False,
        **kwargs,
    ):
        super().__init__(**kwargs)
        self.adversary_mask = torch.tensor([role == ADVERSARY for role in roles])
        self.messages_on_adversary_advantage = mode == "adversarial" and bool(
            self.adversary_mask.any()
        )
        self.standardise = standardise_adversary_advantage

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

    @staticmethod
    def associated_class() -> type[Ippo]:
        return AdversaryIppo
