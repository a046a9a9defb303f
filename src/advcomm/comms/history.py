"""Each env's recent messages and positions, kept in the observation.

The online filter scores an agent on its last W steps. Keeping that window in the
observation (rather than in the policy) makes every step self-contained: a step's flags
depend on that step's input alone, however the steps are batched or replayed.
"""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from torchrl.data import Composite, Unbounded
from torchrl.envs import Transform

from advcomm import keys


class MessageHistory(Transform):
    """Append the step's sent messages and positions to a rolling window of ``window - 1``."""

    def __init__(self, window: int, message_dim: int) -> None:
        if window < 1:
            raise ValueError(f"invalid window={window} (must be >= 1)")
        super().__init__(
            in_keys=[], out_keys=[keys.HISTORY_MESSAGES, keys.HISTORY_POS, keys.HISTORY_LEN]
        )
        self.window = window
        self.message_dim = message_dim

    @property
    def depth(self) -> int:
        return self.window - 1

    def _step(self, tensordict: TensorDictBase, next_tensordict: TensorDictBase):
        for key, current in (
            (keys.HISTORY_MESSAGES, tensordict.get(keys.MESSAGE)),
            (keys.HISTORY_POS, tensordict.get(keys.POS)),
        ):
            past = tensordict.get(key)
            rolled = torch.cat([past[..., 1:, :], current.unsqueeze(-2)], dim=-2)
            next_tensordict.set(key, rolled if self.depth else past)
        length = tensordict.get(keys.HISTORY_LEN)
        next_tensordict.set(keys.HISTORY_LEN, (length + 1).clamp(max=self.depth))
        return next_tensordict

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase):
        pos = tensordict_reset.get(keys.POS)  # [envs, agents, 2]
        lead = pos.shape[:-1]
        fresh = {
            keys.HISTORY_MESSAGES: pos.new_zeros(*lead, self.depth, self.message_dim),
            keys.HISTORY_POS: pos.new_zeros(*lead, self.depth, 2),
            keys.HISTORY_LEN: torch.zeros(*lead, 1, dtype=torch.long, device=pos.device),
        }
        reset = None if tensordict is None else tensordict.get("_reset", None)
        for key, zeros in fresh.items():
            old = None if tensordict is None else tensordict.get(key, None)
            if old is not None and reset is not None:  # partial reset: keep the others
                mask = reset.reshape(reset.shape[0], *([1] * (zeros.ndim - 1)))
                zeros = torch.where(mask, zeros, old)
            tensordict_reset.set(key, zeros)
        return tensordict_reset

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        group = observation_spec[keys.GROUP]
        pos = observation_spec[keys.POS]
        lead = pos.shape[:-1]  # [envs, agents]
        group["observation"]["message_history"] = Unbounded(
            shape=(*lead, self.depth, self.message_dim), device=pos.device
        )
        group["observation"]["pos_history"] = Unbounded(
            shape=(*lead, self.depth, 2), device=pos.device
        )
        group["observation"]["history_len"] = Unbounded(
            shape=(*lead, 1), dtype=torch.long, device=pos.device
        )
        return observation_spec
