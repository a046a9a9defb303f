"""The online message filter (thesis 6.1.4): silence senders whose anomaly score stands out.

At every step and in every environment, the detector scores each agent on its last W
steps of messages and communication edges; an agent whose score lies more than
``threshold_std`` standard deviations from the mean of all agents' scores has its outgoing
messages dropped for that step. Beyond the thesis: a robust rule (median and MAD) and
per-role normalisation for heterogeneous teams (the thesis's VIP finding).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal, Protocol

import torch
from torch import Tensor, nn

from advcomm import keys
from advcomm.comms.graph import comms_adjacency

Rule = Literal["mean_std", "median_mad"]
MAD_TO_STD = 1.4826  # MAD of a normal distribution times this is its std

# Who was silenced at a recorded step, bool [..., A]: a copy of ``keys.FILTERED`` that
# only training batches hold. The policy acts on these flags instead of scoring again; it
# is not ``keys.FILTERED`` itself because TorchRL carries the last step's root keys into
# the next step's input, so while acting that key holds the previous step's flags.
SILENCED = (keys.GROUP, "silenced")


class WindowScorer(Protocol):
    window: int

    def score_windows(self, messages: Tensor, adjacency: Tensor) -> Tensor:
        """[N, W, A, D] messages, [N, W, A, A] edges -> [N, A] scores (higher = odder)."""


def outliers(
    scores: Tensor,
    threshold_std: float = 1.0,
    rule: Rule = "mean_std",
    groups: Sequence[str] | None = None,
) -> Tensor:
    """Which agents' scores [..., A] lie beyond the threshold: bool [..., A].

    ``groups`` (a role per agent) normalises each role against itself, so a VIP that
    always scores differently from regular agents is not flagged for being a VIP.
    """
    if groups is None:
        return _outliers(scores, threshold_std, rule)
    flagged = torch.zeros_like(scores, dtype=torch.bool)
    for role in dict.fromkeys(groups):
        members = torch.tensor([i for i, g in enumerate(groups) if g == role], device=scores.device)
        if members.numel() > 1:  # a role of one agent has nothing to be compared with
            part = _outliers(scores.index_select(-1, members), threshold_std, rule)
            flagged = flagged.index_copy(-1, members, part)
    return flagged


def _outliers(scores: Tensor, threshold_std: float, rule: Rule) -> Tensor:
    if rule == "mean_std":
        centre = scores.mean(dim=-1, keepdim=True)
        spread = scores.std(dim=-1, unbiased=False, keepdim=True)
    elif rule == "median_mad":
        centre = scores.median(dim=-1, keepdim=True).values
        spread = MAD_TO_STD * (scores - centre).abs().median(dim=-1, keepdim=True).values
    else:
        raise ValueError(f"unknown filter rule {rule!r}; known: mean_std, median_mad")
    return (scores - centre).abs() > threshold_std * spread


class MessageFilter(nn.Module):
    """Scores the window ending now and returns who is silenced, bool [..., A].

    Agents are never silenced before a full window exists (the first W-1 steps of an
    episode): the detector was trained on full windows only, and it is not run at all
    while no environment has one.
    """

    def __init__(
        self,
        detector: WindowScorer,
        comms_range: float,
        threshold_std: float = 1.0,
        rule: Rule = "mean_std",
        groups: Sequence[str] | None = None,
    ) -> None:
        super().__init__()
        self.detector = detector
        self.comms_range = comms_range
        self.threshold_std = threshold_std
        self.rule = rule
        self.groups = None if groups is None else tuple(groups)

    @torch.no_grad()
    def forward(
        self,
        messages: Tensor,
        pos: Tensor,
        past_messages: Tensor,
        past_pos: Tensor,
        history_len: Tensor,
    ) -> Tensor:
        """messages [..., A, D], pos [..., A, 2], past_* [..., A, W-1, ·], len [..., A, 1]."""
        lead, (n_agents, dim) = messages.shape[:-2], messages.shape[-2:]
        width = past_messages.shape[-2] + 1
        full = history_len.reshape(-1, n_agents) >= width - 1
        if not full.any():  # the first W-1 steps of every episode: nobody can be silenced
            return full.reshape(*lead, n_agents)
        window_messages = torch.cat([past_messages, messages.unsqueeze(-2)], dim=-2)
        window_pos = torch.cat([past_pos, pos.unsqueeze(-2)], dim=-2)
        # [..., A, W, ·] -> [N, W, A, ·]
        flat_messages = window_messages.reshape(-1, n_agents, width, dim)
        flat_pos = window_pos.reshape(-1, n_agents, width, 2).transpose(1, 2)
        adjacency = comms_adjacency(flat_pos, self.comms_range)
        scores = self.detector.score_windows(flat_messages.transpose(1, 2), adjacency)
        # score_windows answers on the CPU; the flags live where the policy runs
        flagged = outliers(scores.to(full.device), self.threshold_std, self.rule, self.groups)
        return (flagged & full).reshape(*lead, n_agents)
