"""Episode returns as the thesis reports them (Tables 6.4, 6.6, 6.7, 6.11-6.13).

"Cooperative reward" is the mean over cooperative agents of each episode's task return
(per agent: the reading our numbers sit beside the thesis's under); "cooperative_total"
is the team's total, the sum of those returns, which the thesis's tables may mean instead
(Figure 6.3's caption says "total cooperative reward") and we report beside it, as ours
only. "Adversarial reward" is the mean over non-cooperative agents of their task return
(the environment's reward before the type's rewrite); each mean ± std over episodes. The
rewritten (training) return is kept beside them. Each cell also keeps its per-episode
values, which the report's verdicts bootstrap over.
"""

from __future__ import annotations

import numpy as np

from advcomm.evaluation.roles import is_adversary
from advcomm.messages import MessageLog


def _cell(values: np.ndarray) -> dict:
    return {"mean": float(values.mean()), "std": float(values.std()), "episodes": values.tolist()}


def episode_returns(log: MessageLog) -> dict:
    adversary = is_adversary(log.roles)
    task = log.task_rewards.sum(axis=1, dtype=np.float64)  # [episodes, agents]
    train = log.train_rewards.sum(axis=1, dtype=np.float64)
    summary: dict = {"seed": log.metadata["seed"]}
    summary["cooperative"] = _cell(task[:, ~adversary].mean(axis=1))
    summary["cooperative_total"] = _cell(task[:, ~adversary].sum(axis=1))
    if adversary.any():
        summary["adversarial"] = _cell(task[:, adversary].mean(axis=1))
        summary["adversarial_train"] = _cell(train[:, adversary].mean(axis=1))
    summary["silenced_fraction"] = {
        "cooperative": float(log.filtered[..., ~adversary].mean()),
        "adversarial": float(log.filtered[..., adversary].mean()) if adversary.any() else 0.0,
    }
    return summary
