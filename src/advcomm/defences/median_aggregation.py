"""Defence ``median_aggregation``: the policy sums the messages an agent hears; this
replaces the sum by their count times their coordinate-wise median, so one loud sender
cannot move it far. No training: the cheap robust baseline. The adversaries keep the
sum."""

from __future__ import annotations

from torch import Tensor

from advcomm.defences.base import DefenceInputs, MessageDefence, for_the_team
from advcomm.models.role_policy import RolePolicy
from advcomm.params import Params


def count_times_median(heard: Tensor, messages: Tensor) -> Tensor:
    """heard [..., n, n] (receiver, sender), messages [..., n, d] -> [..., n, d]: per
    receiver, the number of heard senders times the median of their messages (the mean of
    the two middle ones for an even count), zero for a receiver that hears nobody."""
    received = messages.unsqueeze(-3).expand(*heard.shape, messages.shape[-1])
    masked = received.masked_fill(~heard.bool().unsqueeze(-1), float("nan"))
    median = masked.nanquantile(0.5, dim=-2).nan_to_num(0.0)
    return heard.sum(dim=-1, keepdim=True).to(messages) * median


class MedianAggregation(MessageDefence):
    name = "median_aggregation"

    def install(self, model: RolePolicy, params: Params, inputs: DefenceInputs) -> None:
        model.deliver = for_the_team(count_times_median, model)
