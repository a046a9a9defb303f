"""A scripted message attack on a frozen team: what messages alone can do to it.

One adversary joins the trained team as a copy of it and acts as the team would, but its
messages are the team's own scaled by a gain: 1 is the copy, 0 silences it, −10 sends
them negated and ten times as loud. The team's return under the worst gain bounds from
below what an adversary acting through its messages could reach, so a learned
adversary's flat training curve can be read as an optimisation failure, not an absent
channel (docs/decisions.md, "The CPU reproduction profile").
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from advcomm.messages import MessageLog
from advcomm.models.role_policy import ADVERSARY, RolePolicy
from advcomm.params import Params
from advcomm.rollouts.record import message_log

# The attacker's type: its reward is never trained on, but its role stays told apart.
ATTACKER = "disruptive"


def scaled_messages(gain: float) -> Callable[[RolePolicy], None]:
    """Multiply every message the policy's adversary sub-network sends by ``gain``."""

    def adjust(model: RolePolicy) -> None:
        encoder = model.role_nets[ADVERSARY].encoder
        encoder.register_forward_hook(lambda _module, _inputs, out: out * gain)

    return adjust


def attack_log(params: Params, scenario: str, policy: Path, gain: float) -> MessageLog:
    """The team's ``collect.episodes`` seeded episodes beside one scaled-message copy."""
    return message_log(
        params, scenario, ATTACKER, policy, n_adversaries=1, adjust=scaled_messages(gain)
    )


@dataclass(frozen=True)
class AttackOutcome:
    """Per-episode task returns under one gain: the team's per agent, the attacker's."""

    gain: float
    team_return: float
    team_return_se: float
    attacker_return: float

    @classmethod
    def of(cls, gain: float, log: MessageLog) -> AttackOutcome:
        attacker = np.array([role == ATTACKER for role in log.roles])
        returns = log.task_rewards.sum(axis=1)  # [episodes, agents]
        team = returns[:, ~attacker].mean(axis=1)
        se = float(team.std(ddof=1) / np.sqrt(len(team))) if len(team) > 1 else float("nan")
        return cls(gain, float(team.mean()), se, float(returns[:, attacker].mean()))
