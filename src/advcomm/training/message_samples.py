"""Stochastic adversary messages: each collected step's drawn messages travel with the batch.

PPO runs the policy again on every minibatch. The adversary's message there must be the
one it drew while acting (the team's actions were taken on it), and the likelihood ratio
needs the log-probability it was drawn with. The policy writes both while it acts; this
callback moves them to the keys the policy and :class:`~advcomm.training.adversary_ppo.
MessagePPOLoss` read in a minibatch, before the value estimator and PPO see the batch.
"""

from __future__ import annotations

from benchmarl.experiment.callback import Callback
from tensordict import TensorDictBase

from advcomm import keys


class MessageSamplesInBatch(Callback):
    """Copies the sent messages to ``keys.MESSAGE_SAMPLE`` and their log-probabilities to
    ``keys.MESSAGE_LOG_PROB_COLLECTED``."""

    def on_batch_collected(self, batch: TensorDictBase) -> None:
        batch.set(keys.MESSAGE_SAMPLE, batch.get(keys.MESSAGE))
        batch.set(keys.MESSAGE_LOG_PROB_COLLECTED, batch.get(keys.MESSAGE_LOG_PROB))

    def __getstate__(self) -> dict:
        # BenchMARL pickles callbacks into its config.pkl; the experiment is live.
        return {**self.__dict__, "experiment": None}
