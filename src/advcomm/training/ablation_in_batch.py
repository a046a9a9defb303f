"""Ablation-ensemble training: each collected step's kept senders travel with the batch.

The policy draws the subset of messages each agent acts on while it collects a step.
BenchMARL's PPO loss runs the policy again on every minibatch; drawing again there would
score each action under other messages than it was taken on. With the subsets in the
batch, PPO replays every step on the messages it was acted on.
"""

from __future__ import annotations

from benchmarl.experiment.callback import Callback
from tensordict import TensorDictBase

from advcomm import keys


class AblationInBatch(Callback):
    """Before PPO sees the batch: copies the collected subsets (``keys.ABLATION_KEPT``) to
    ``keys.ABLATION_REPLAY``, which the policy replays instead of drawing. A different key,
    because TorchRL carries a step's root keys into the next step's input while acting."""

    def on_batch_collected(self, batch: TensorDictBase) -> None:
        batch.set(keys.ABLATION_REPLAY, batch.get(keys.ABLATION_KEPT))

    def __getstate__(self) -> dict:
        # BenchMARL pickles callbacks into its config.pkl; the experiment is live.
        return {**self.__dict__, "experiment": None}
