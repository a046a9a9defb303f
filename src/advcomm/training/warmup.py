"""A value warm-up for runs whose actor starts trained and whose critic starts fresh.

Adversary and omniscient training start the adversary's actor from saved weights but its
critic from scratch: critics are not saved between stages, and the team's critic, fitted
to the team's reward, would be a wrong start for a reward of another sign and scale.
IPPO does not normalise advantages, so the first update, baselined by a fresh critic's
values of about 0, would push the trained actor by raw returns. Before that update this
callback fits the critic alone on the first batch: ``n_minibatch_iters`` passes over its
minibatches, as one PPO iteration makes, with the GAE targets recomputed from the current
critic before each pass so that they bootstrap from a critic that is learning.

Only the critic's optimiser steps, and frozen roles get no gradient: no actor weight and
no team weight changes. The environment is not stepped again.
"""

from __future__ import annotations

import torch
from benchmarl.experiment.callback import Callback
from tensordict import TensorDictBase


class CriticWarmup(Callback):
    """Fits the critic alone on the first collected batch of a fresh run."""

    def on_batch_collected(self, batch: TensorDictBase) -> None:
        experiment = self.experiment
        if experiment.n_iters_performed > 0:  # resumed: the checkpoint has the critic
            return
        config = experiment.config
        minibatch_size = config.train_minibatch_size(experiment.on_policy)
        for group in experiment.train_group_map:
            loss = experiment.losses[group]
            optimizer = experiment.optimizers[group]["loss_critic"]
            for _ in range(config.n_optimizer_steps(experiment.on_policy)):
                data = experiment.algorithm.process_batch(group, batch.detach().clone())
                data = data.reshape(-1)
                for index in torch.randperm(data.numel(), device=data.device).split(minibatch_size):
                    loss.loss_critic(data[index])[0].mean().backward()
                    experiment._grad_clip(optimizer)  # the main loop's clipping
                    optimizer.step()
                    optimizer.zero_grad()

    def __getstate__(self) -> dict:
        # BenchMARL pickles callbacks into its config.pkl; the experiment is live.
        return {**self.__dict__, "experiment": None}
