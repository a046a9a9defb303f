"""Defence ``oracle``: silences exactly the true non-cooperative senders from the first
step, for every receiver, as the online filter silences a sender. No detector can do
better, so it is the ceiling of a detector-based filter, and what it recovers is what the
attack costs through messages."""

from __future__ import annotations

import torch

from advcomm.defences.base import DefenceInputs, MessageDefence
from advcomm.models.role_policy import ADVERSARY, RolePolicy
from advcomm.params import Params


class Oracle(MessageDefence):
    name = "oracle"
    # it knows who the adversaries are, which no deployed defence does
    untrainable = "it silences exactly the adversaries, whatever they send"

    def install(self, model: RolePolicy, params: Params, inputs: DefenceInputs) -> None:
        adversaries = [role == ADVERSARY for role in model.roles]
        model.blocked_senders = torch.tensor(adversaries, device=model.device)
