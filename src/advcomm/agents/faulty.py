"""The faulty agent (thesis 5.2): task reward kept, sensors return invalid readings.

Which features: ``obs[..., corrupt_from:]``, by default (``corrupt_from=4``) the LIDAR
readings and their zero padding, i.e. everything after own position and velocity. The
agent's GPS/IMU part of ``obs`` (``[:4]``) and the ``pos`` / ``vel`` keys stay true: those
are physical state, and the communication graph is built from real positions.

How: at every observation (after reset and after each step), independently per
environment and per faulty agent, with probability ``fault_prob`` the whole corrupted
slice is *replaced* by i.i.d. Gaussian noise ``N(0, noise_std²)`` — an invalid reading at
random steps (thesis H1), carrying no information about the environment. The draws come
from a ``torch.Generator`` seeded with ``seed``, so the same seed gives the same faults;
``clone()`` restarts the stream from ``seed``.
"""

from __future__ import annotations

from collections.abc import Sequence

import torch
from tensordict import TensorDictBase
from tensordict.utils import NestedKey
from torch import Tensor

from advcomm.agents.base import AgentType
from advcomm.keys import OBS, REWARD, TASK_REWARD


class Faulty(AgentType):
    """Corrupts the adversaries' sensor readings; their reward stays the task reward."""

    def __init__(
        self,
        adversaries: Sequence[int],
        cooperative: Sequence[int] | None = None,
        *,
        fault_prob: float = 0.5,
        noise_std: float = 1.0,
        corrupt_from: int = 4,
        seed: int = 0,
        obs_key: NestedKey = OBS,
        reward_key: NestedKey = REWARD,
        task_reward_key: NestedKey = TASK_REWARD,
    ) -> None:
        super().__init__(
            adversaries, cooperative, reward_key=reward_key, task_reward_key=task_reward_key
        )
        if not 0.0 <= fault_prob <= 1.0:
            raise ValueError(f"fault_prob must lie in [0, 1], got {fault_prob!r}")
        if not noise_std >= 0.0:
            raise ValueError(f"noise_std must be non-negative, got {noise_std!r}")
        if corrupt_from < 0:
            raise ValueError(f"corrupt_from must be non-negative, got {corrupt_from!r}")
        self.fault_prob = float(fault_prob)
        self.noise_std = float(noise_std)
        self.corrupt_from = int(corrupt_from)
        self.seed = int(seed)
        self.obs_key = obs_key
        self.in_keys = [*self.in_keys, obs_key]
        self.out_keys = [*self.out_keys, obs_key]
        self._generator: torch.Generator | None = None

    def _generator_on(self, device: torch.device) -> torch.Generator:
        if self._generator is None or self._generator.device != device:
            self._generator = torch.Generator(device=device).manual_seed(self.seed)
        return self._generator

    def corrupt(self, obs: Tensor) -> Tensor:
        """``obs`` ``[..., n_agents, n_features]`` with the faulty agents' readings replaced."""
        adversaries, _ = self.indices(obs.shape[-2], obs.device)
        if adversaries.numel() == 0 or self.corrupt_from >= obs.shape[-1]:
            return obs
        generator = self._generator_on(obs.device)
        own = obs.index_select(-2, adversaries)
        readings = own[..., self.corrupt_from :]
        faulty = (
            torch.rand((*readings.shape[:-1], 1), generator=generator, device=obs.device)
            < self.fault_prob
        )
        noise = (
            torch.randn(readings.shape, generator=generator, device=obs.device, dtype=obs.dtype)
            * self.noise_std
        )
        own = torch.cat([own[..., : self.corrupt_from], torch.where(faulty, noise, readings)], -1)
        return obs.index_copy(-2, adversaries, own)

    def _call(self, next_tensordict: TensorDictBase) -> TensorDictBase:
        next_tensordict = super()._call(next_tensordict)
        return next_tensordict.set(self.obs_key, self.corrupt(next_tensordict.get(self.obs_key)))

    def _reset(
        self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase
    ) -> TensorDictBase:
        tensordict_reset = super()._reset(tensordict, tensordict_reset)
        obs = tensordict_reset.get(self.obs_key)
        return tensordict_reset.set(self.obs_key, self.corrupt(obs))

    def clone(self) -> Faulty:
        copy = super().clone()
        copy._generator = None
        return copy
