"""Detector scores per agent (Tables 6.3, 6.10) and how well the threshold rule detects.

Beyond the thesis: agent-level ROC-AUC and the true/false positive rates of the
thesis's rule (and of the robust rule), so "the scores diverge" becomes a measured claim.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch
from sklearn.metrics import roc_auc_score

from advcomm.comms.filter import Rule, outliers
from advcomm.evaluation.roles import agent_columns, is_adversary


def score_cells(scores: np.ndarray, roles: Sequence[str]) -> dict[str, tuple[float, float]]:
    """Column -> (mean, std) of that agent's window scores over episodes and steps."""
    cells = {}
    for agent, column in enumerate(agent_columns(roles)):
        values = scores[..., agent]
        values = values[np.isfinite(values)]
        cells[column] = (float(values.mean()), float(values.std()))
    return cells


def detection_rates(
    scores: np.ndarray,
    roles: Sequence[str],
    threshold_std: float,
    rule: Rule,
    groups: Sequence[str] | None = None,
) -> dict[str, float]:
    """AUC of the raw scores, and TPR/FPR of the rule, over all scored (step, agent) pairs.

    AUC uses |score - per-step mean| (the rule is two-sided: the thesis's adversaries
    scored *lower* than the team), so it measures what the rule can act on.
    """
    labels = is_adversary(roles)
    valid = np.isfinite(scores).all(axis=-1)  # steps with a full window
    windows = torch.from_numpy(scores[valid])  # [n, A]
    flagged = outliers(windows, threshold_std, rule, groups).numpy()
    deviation = (windows - windows.mean(dim=-1, keepdim=True)).abs().numpy()
    truth = np.broadcast_to(labels, flagged.shape)
    result = {
        "tpr": float(flagged[truth].mean()) if truth.any() else float("nan"),
        "fpr": float(flagged[~truth].mean()),
        "auc": float("nan"),
    }
    if truth.any() and (~truth).any():
        result["auc"] = float(roc_auc_score(truth.ravel(), deviation.ravel()))
    return result
