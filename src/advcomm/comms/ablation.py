"""Message ablation (Sun et al., "Certifiably Robust Policy Learning against Adversarial
Multi-Agent Communication", ICLR 2023): each receiver keeps a random ``k`` of the senders
it hears and acts on their messages alone.

Trained so (one subset per step), a team learns to act on any ``k`` of its messages; at
deployment each agent acts on the coordinate-wise median of its actions over ``samples``
subsets, so while most subsets hold no adversary, no adversary moves the action far. The
draws come from a generator of the ablation's own, so seeded episodes stay the episodes
of every other defence.
"""

from __future__ import annotations

import torch
from torch import Tensor


class MessageAblation:
    """Draws, for every receiver, ``samples`` random subsets of at most ``k`` heard senders."""

    def __init__(self, k: int, samples: int, seed: int) -> None:
        if k < 1 or samples < 1:
            raise ValueError(f"ablation needs k >= 1 and samples >= 1, got {k}, {samples}")
        self.k = k
        self.samples = samples
        self.generator = torch.Generator().manual_seed(seed)

    def subsets(self, heard: Tensor) -> Tensor:
        """bool [samples, ..., n, n]: each row keeps ``k`` of the row's heard senders (all of
        them where it hears ``k`` or fewer)."""
        draws = torch.rand((self.samples, *heard.shape), generator=self.generator)
        draws = draws.to(heard.device).masked_fill(~heard, 2.0)  # unheard senders rank last
        ranks = draws.argsort(dim=-1).argsort(dim=-1)
        return heard & (ranks < self.k)


def median_over_subsets(outputs: Tensor) -> Tensor:
    """The coordinate-wise median over the first dim (the subsets), the mean of the two
    middle values where their count is even."""
    return outputs.quantile(0.5, dim=0)
