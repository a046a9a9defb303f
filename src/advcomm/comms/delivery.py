"""What each agent receives from the messages it hears: the policy's inbox.

The policy sums the messages of the senders a receiver hears (``intact``). The other
deliveries are replays that ask what the team's messages are worth: ``silenced`` drops
every message, as the online filter drops a silenced sender's, so each agent acts on its
own observation alone; ``shuffled`` keeps who hears how many messages but deals the
messages out among the agents at random each step, so each is some agent's message, only
by chance the sender's. A delivery maps (heard [..., n, n] float, messages [..., n, d]) to the
inbox [..., n, d].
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


# Each delivery by name, made for a seed (only the shuffle draws anything).
DELIVERIES: dict[str, Callable[[int], Delivery]] = {
    "intact": lambda _seed: intact,
    "silenced": lambda _seed: silenced,
    "shuffled": shuffled,
}
