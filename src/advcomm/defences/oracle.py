"""Defence ``oracle``: silences exactly the true non-cooperative senders from the first
step. No detector can do better, so it is the ceiling of a detector-based filter, and
what it recovers is what the attack costs through messages."""

from __future__ import annotations

import torch
from torch import Tensor

from advcomm.comms.delivery import Delivery
from advcomm.defences.base import DefenceInputs, MessageDefence
from advcomm.models.role_policy import ADVERSARY, RolePolicy
from advcomm.params import Params


def without_senders(silenced: Tensor) -> Delivery:
    """The heard messages summed, less those of the ``silenced`` senders (bool [n])."""
    keep = (~silenced).unsqueeze(-2)  # [1, n]: a column per sender

    def deliver(heard: Tensor, messages: Tensor) -> Tensor:
        return (heard * keep.to(heard)) @ messages

    return deliver


class Oracle(MessageDefence):
    name = "oracle"

    def install(self, model: RolePolicy, params: Params, inputs: DefenceInputs) -> None:
        adversaries = [role == ADVERSARY for role in model.roles]
        model.deliver = without_senders(torch.tensor(adversaries, device=model.device))
