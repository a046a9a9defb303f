"""What each agent receives from the messages it hears: the policy's inbox.

The policy sums the messages of the senders a receiver hears (``intact``). The other
deliveries are replays that ask what the team's messages are worth: ``silenced`` drops
every message, as the online filter drops a silenced sender's, so each agent acts on its
own observation alone; ``shuffled`` keeps who hears how many messages but deals the
messages out among the agents at random each step, so each is some agent's message, only
by chance the sender's. A delivery maps (heard [..., n, n] float, messages [..., n, d]) to the
inbox [..., n, d].

A defence may change the team's delivery (``TEAM_DELIVERIES``, through
:func:`for_the_team`): ``median`` replaces the sum by the count times the coordinate-wise
median, so one loud sender cannot move it far. It lives here, not with the defence, so
that a policy built for an attacker's training rollouts can be built with it.
"""

from __future__ import annotations

from collections.abc import Callable

import torch
from torch import Tensor

Delivery = Callable[[Tensor, Tensor], Tensor]


def intact(heard: Tensor, messages: Tensor) -> Tensor:
    """The sum of the heard senders' messages."""
    return heard @ messages


def silenced(heard: Tensor, messages: Tensor) -> Tensor:
    """No message reaches anyone."""
    return torch.zeros_like(heard @ messages)


def shuffled(seed: int) -> Delivery:
    """Heard senders' slots filled with the messages of a random permutation of agents,
    drawn per step and environment from a generator of its own (``seed``), so the
    episodes' seeded starts stay those of the intact replay."""
    generator = torch.Generator().manual_seed(seed)

    def deliver(heard: Tensor, messages: Tensor) -> Tensor:
        draws = torch.rand(messages.shape[:-1], generator=generator).to(messages.device)
        order = draws.argsort(dim=-1)
        dealt = messages.gather(-2, order.unsqueeze(-1).expand_as(messages))
        return heard @ dealt

    return deliver


def count_times_median(heard: Tensor, messages: Tensor) -> Tensor:
    """heard [..., n, n] (receiver, sender), messages [..., n, d] -> [..., n, d]: per
    receiver, the number of heard senders times the median of their messages (the mean of
    the two middle ones for an even count), zero for a receiver that hears nobody."""
    received = messages.unsqueeze(-3).expand(*heard.shape, messages.shape[-1])
    masked = received.masked_fill(~heard.bool().unsqueeze(-1), float("nan"))
    median = masked.nanquantile(0.5, dim=-2).nan_to_num(0.0)
    return heard.sum(dim=-1, keepdim=True).to(messages) * median


def for_the_team(deliver: Delivery, adversaries: Tensor) -> Delivery:
    """``deliver`` for the team's receivers; the ``adversaries`` (bool [n, 1], a row per
    receiver) keep the plain sum of what they hear, since a defence is the team's."""

    def team_deliver(heard: Tensor, messages: Tensor) -> Tensor:
        rows = adversaries.to(messages.device)
        return torch.where(rows, intact(heard, messages), deliver(heard, messages))

    return team_deliver


# A defence's delivery of the team's inbox, by the name a policy's config gives it.
TEAM_DELIVERIES: dict[str, Delivery] = {"median": count_times_median}

# Each delivery by name, made for a seed (only the shuffle draws anything).
DELIVERIES: dict[str, Callable[[int], Delivery]] = {
    "intact": lambda _seed: intact,
    "silenced": lambda _seed: silenced,
    "shuffled": shuffled,
}
