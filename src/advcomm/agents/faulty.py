"""The faulty agent (thesis 5.2): task reward kept, sensors return invalid readings.

Which features: the agent's own ``n_readings`` LIDAR rays, ``obs[..., corrupt_from:
corrupt_from + n_readings]`` (by default ``corrupt_from=4``: everything after own position
and velocity; ``n_readings=None``: up to the end of ``obs``). Zero padding past the rays
and the GPS/IMU part of ``obs`` (``[:4]``) stay as they are, and so do the ``pos`` / ``vel``
keys: those are physical state, and the communication graph is built from real positions.

How: at every observation (after reset and after each step), independently per
environment and per faulty agent, with probability ``fault_prob`` every ray is *replaced*
by a distance drawn uniformly from ``[0, sensor_range]``: a reading the sensor could give
(thesis 5.2, "an incorrect observation"), but of no real scene, at random steps (H1). It
is plausible ray by ray, so only its incoherence in space and time gives it away.
The draws come from a ``torch.Generator`` seeded with ``seed``, so the same seed gives the
same faults; ``clone()`` restarts the stream from ``seed``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import torch
from tensordict import TensorDictBase
from tensordict.utils import NestedKey
from torch import Tensor

from advcomm.agents.base import AgentType
from advcomm.keys import OBS, REWARD, TASK_REWARD
from advcomm.scenarios.base import ADVERSARY, CommsScenario


class Faulty(AgentType):
    """Corrupts the adversaries' sensor readings; their reward stays the task reward."""

    def __init__(
        self,
        adversaries: Sequence[int],
        cooperative: Sequence[int] | None = None,
        *,
        fault_prob: float = 0.5,
        sensor_range: float = 1.0,
        n_readings: int | None = None,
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
        if not sensor_range > 0.0:
            raise ValueError(f"sensor_range must be positive, got {sensor_range!r}")
        if n_readings is not None and n_readings < 1:
            raise ValueError(f"n_readings must be positive, got {n_readings!r}")
        if corrupt_from < 0:
            raise ValueError(f"corrupt_from must be non-negative, got {corrupt_from!r}")
        self.fault_prob = float(fault_prob)
        self.sensor_range = float(sensor_range)
        self.n_readings = n_readings
        self.corrupt_from = int(corrupt_from)
        self.seed = int(seed)
        self.obs_key = obs_key
        self.in_keys = [*self.in_keys, obs_key]
        self.out_keys = [*self.out_keys, obs_key]
        self._generator: torch.Generator | None = None

    @classmethod
    def params_from_scenario(cls, scenario: CommsScenario) -> dict[str, Any]:
        """The faulty agent's sensor: its LIDAR's range and ray count (adversaries share
        one body, so the first adversary's LIDAR is every adversary's)."""
        adversary = next(a for a in scenario.world.agents if a.role == ADVERSARY)
        return {"sensor_range": adversary.lidar.max_range, "n_readings": adversary.lidar.n_rays}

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
        end = obs.shape[-1] if self.n_readings is None else self.corrupt_from + self.n_readings
        readings = own[..., self.corrupt_from : end]
        faulty = (
            torch.rand((*readings.shape[:-1], 1), generator=generator, device=obs.device)
            < self.fault_prob
        )
        wrong = (
            torch.rand(readings.shape, generator=generator, device=obs.device, dtype=obs.dtype)
            * self.sensor_range
        )
        own = torch.cat(
            [own[..., : self.corrupt_from], torch.where(faulty, wrong, readings), own[..., end:]],
            -1,
        )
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
