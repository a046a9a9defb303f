"""Omniscient training: each collected step's filter flags travel with the batch.

The online filter scores every step once, while the step is collected. BenchMARL's PPO
loss runs the policy again on every minibatch; without the flags there it would re-score
the detector each time (45 passes per iteration at thesis size) on messages that the
updated adversary would now send. With them, the learner replays each step under the
silencing it was acted under: the filter is part of the environment, as at deployment.
"""

from __future__ import annotations

from benchmarl.experiment.callback import Callback
from tensordict import TensorDictBase

from advcomm import keys
from advcomm.comms.filter import SILENCED

HISTORY = (keys.HISTORY_MESSAGES, keys.HISTORY_POS, keys.HISTORY_LEN)


class FilterFlagsInBatch(Callback):
    """Before PPO sees the batch: copies the collected flags (``keys.FILTERED``) to
    ``SILENCED``, which the policy reads instead of running the filter, and drops the
    message windows the flags were scored on. Nothing reads those any more, and they are
    the bulk of the batch (W-1 messages per agent and step, for the step and the next)
    that every minibatch would otherwise copy."""

    def on_batch_collected(self, batch: TensorDictBase) -> None:
        batch.set(SILENCED, batch.get(keys.FILTERED))
        for key in HISTORY:
            batch.del_(key)
            batch.del_(("next", *key))

    def __getstate__(self) -> dict:
        # BenchMARL pickles callbacks into its config.pkl; the experiment is live.
        return {**self.__dict__, "experiment": None}
