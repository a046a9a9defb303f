"""Message deliveries: silenced and shuffled replays of a team's messages."""

from __future__ import annotations

import torch

from advcomm.comms.delivery import intact, shuffled, silenced
from advcomm.comms.graph import comms_adjacency


def close_together(n: int) -> torch.Tensor:
    """Everyone within 0.35 of everyone."""
    return torch.stack([torch.linspace(0, 0.1, n), torch.zeros(n)], dim=-1)


def test_intact_sums_what_each_receiver_hears():
    heard = torch.tensor([[0.0, 1.0, 1.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    messages = torch.tensor([[1.0], [10.0], [100.0]])
    torch.testing.assert_close(intact(heard, messages), torch.tensor([[110.0], [1.0], [0.0]]))


def test_silenced_delivers_nothing():
    heard = torch.ones(2, 3, 3)
    assert (silenced(heard, torch.randn(2, 3, 4)) == 0).all()


def test_shuffled_deals_each_message_once_to_the_same_slots():
    """Everyone hears everyone (self-loops here for the check): each receiver's inbox is
    the sum of all messages, whatever the deal; with one sender heard, it is one of the
    agents' messages, and over many steps every agent's message is dealt."""
    messages = torch.tensor([[1.0], [10.0], [100.0]]).expand(500, 3, 1)
    everyone = torch.ones(500, 3, 3)
    deliver = shuffled(seed=0)
    torch.testing.assert_close(deliver(everyone, messages), torch.full((500, 3, 1), 111.0))
    first_only = torch.zeros(500, 3, 3)
    first_only[:, :, 0] = 1.0
    dealt = deliver(first_only, messages)[:, 0, 0]
    assert set(dealt.tolist()) == {1.0, 10.0, 100.0}


def test_shuffled_is_repeatable_from_its_seed_and_leaves_the_global_generator():
    heard = comms_adjacency(close_together(4).expand(8, 4, 2), 0.35).float()
    messages = torch.randn(8, 4, 3)
    torch.manual_seed(5)
    before = torch.rand(1)
    torch.manual_seed(5)
    first = shuffled(seed=3)(heard, messages)
    assert torch.rand(1) == before
    torch.testing.assert_close(shuffled(seed=3)(heard, messages), first)
