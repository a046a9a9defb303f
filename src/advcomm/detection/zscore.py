"""A non-learned baseline: how unusual is an agent's message change magnitude in the window?

Per (window, agent): ``m = mean over the window's W - 1 steps of ||x_t - x_{t-1}||``.
``fit`` records the mean and std of ``m`` over every agent and window of the cooperative
training logs (pooled over agents, so the detector does not depend on the agent count);
the score is ``|m - mean_| / std_``. It sees changes only: a constant offset added to an
agent's messages leaves ``m`` unchanged and is invisible to it, while noise (large
changes) and stuck messages (no change) are both far from the cooperative statistics.
"""

from __future__ import annotations

from typing import Any

import torch
from torch import Tensor

from advcomm.detection.base import TemporalDetector


def change_magnitude(messages: Tensor) -> Tensor:
    """``[N, W, A, D]`` -> ``[N, A]``: mean over the window of ``||x_t - x_{t-1}||``."""
    return torch.linalg.vector_norm(messages[:, 1:] - messages[:, :-1], dim=-1).mean(1)


class ZScoreDetector(TemporalDetector):
    """Z-score of an agent's mean message change magnitude (see the module docstring).

    Takes :class:`TemporalDetector`'s config; ``use_delta``, ``epochs``, ``lr``,
    ``batch_size`` and ``seed`` have no effect (nothing is trained).
    """

    name = "zscore"

    def __init__(self, **params: Any) -> None:
        super().__init__(**params)
        if self.window < 2:
            raise ValueError(f"zscore needs window >= 2 (message changes), got {self.window}")

    def _fit(self, messages, adjacency, epochs, lr, batch_size, generator) -> None:
        steps = torch.linalg.vector_norm(messages[:, 1:] - messages[:, :-1], dim=-1)  # [E, T-1, A]
        # Window ending at t averages the changes at t - W + 2 .. t: W - 1 consecutive ones.
        per_window = steps.unfold(1, self.window - 1, 1).mean(-1).double()  # [E, T-W+1, A]
        self.mean_ = float(per_window.mean())
        std = float(per_window.std(correction=0))
        self.std_ = std if std > 1e-12 else 1.0

    def _score(self, messages: Tensor, adjacency: Tensor) -> Tensor:
        return (change_magnitude(messages) - self.mean_).abs() / self.std_

    def _fitted_state(self) -> dict[str, Any]:
        return {"mean_": self.mean_, "std_": self.std_}

    def _restore(self, state: dict[str, Any]) -> None:
        self.mean_ = float(state["mean_"])
        self.std_ = float(state["std_"])


__all__ = ["ZScoreDetector", "change_magnitude"]
