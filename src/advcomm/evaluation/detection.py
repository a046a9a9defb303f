"""Detector scores per agent (Tables 6.3, 6.10) and how well the threshold rule detects.

Beyond the thesis: agent-level ROC-AUC and the true/false positive rates of the
thesis's rule (and of the robust rule), so "the scores diverge" becomes a measured claim,
and the AUC's per-episode pair counts, so the report can bootstrap it over episodes. In a
team of several roles the same rates are read once more against the role the adversaries
impersonate (:func:`own_role_rates`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch
from sklearn.metrics import roc_auc_score

from advcomm.comms.filter import Rule, outliers
from advcomm.evaluation.roles import agent_columns, is_adversary
from advcomm.validation import InputFileError


def score_cells(scores: np.ndarray, roles: Sequence[str]) -> dict[str, tuple[float, float, float]]:
    """Column -> (mean, std, window std) of that agent's window scores.

    ``mean`` is over every scored window; ``std`` is over the agent's per-episode mean
    scores, the spread the thesis reports (about 0.01-0.08); ``window std`` is the spread
    of single windows, which also holds the step-to-step noise inside an episode.
    """
    cells = {}
    for agent, column in enumerate(agent_columns(roles)):
        values = scores[..., agent]  # [E, T], NaN before the first full window
        scored = np.isfinite(values)
        finite = values[scored]
        episodes = scored.any(axis=1)
        per_episode = np.nanmean(values[episodes], axis=1)
        cells[column] = (float(finite.mean()), float(per_episode.std()), float(finite.std()))
    return cells


def auc_pairs(
    deviation: np.ndarray, episode: np.ndarray, labels: np.ndarray, n_episodes: int
) -> dict[str, list]:
    """Per-episode counts from which the pooled AUC of any resample of episodes follows.

    ``pairs[i][j]`` counts the (adversary window of episode i, team window of episode j)
    pairs that the deviation ranks correctly (ties count one half), so the AUC of a
    resample with episode multiplicities ``w`` is ``w·pairs·w / ((w·adv)(w·team))``.
    """
    positive, negative = deviation[:, labels], deviation[:, ~labels]
    pos_values, pos_episode = positive.ravel(), np.repeat(episode, labels.sum())
    neg_episode = np.repeat(episode, (~labels).sum())
    neg_values = negative.ravel()
    pairs = np.zeros((n_episodes, n_episodes))
    for j in range(n_episodes):
        team = np.sort(neg_values[neg_episode == j])
        below = np.searchsorted(team, pos_values, side="left")
        ties = np.searchsorted(team, pos_values, side="right") - below
        pairs[:, j] = np.bincount(pos_episode, weights=below + 0.5 * ties, minlength=n_episodes)
    return {
        "adversary_windows": np.bincount(pos_episode, minlength=n_episodes).tolist(),
        "team_windows": np.bincount(neg_episode, minlength=n_episodes).tolist(),
        "auc_pairs": pairs.tolist(),
    }


def detection_rates(
    scores: np.ndarray,
    roles: Sequence[str],
    threshold_std: float,
    rule: Rule,
    groups: Sequence[str] | None = None,
) -> dict:
    """AUC of the raw scores, and TPR/FPR of the rule, over all scored (step, agent) pairs;
    the window-level spread of the team's and the adversaries' scores; and under
    ``episodes`` the AUC's per-episode pair counts (:func:`auc_pairs`).

    AUC uses |score - per-step mean| (the rule is two-sided: the thesis's adversaries
    scored *lower* than the team), so it measures what the rule can act on.
    """
    labels = is_adversary(roles)
    valid = np.isfinite(scores).all(axis=-1)  # [E, T]: steps with a full window
    windows = torch.from_numpy(scores[valid])  # [n, A]
    flagged = outliers(windows, threshold_std, rule, groups).numpy()
    deviation = (windows - windows.mean(dim=-1, keepdim=True)).abs().numpy()
    truth = np.broadcast_to(labels, flagged.shape)
    raw = windows.numpy()
    result = {
        "tpr": float(flagged[truth].mean()) if truth.any() else float("nan"),
        "fpr": float(flagged[~truth].mean()),
        "auc": float("nan"),
        "window_std_team": float(raw[:, ~labels].std()),
        "window_std_adversary": float(raw[:, labels].std()) if labels.any() else float("nan"),
    }
    if truth.any() and (~truth).any():
        result["auc"] = float(roc_auc_score(truth.ravel(), deviation.ravel()))
        episode = np.nonzero(valid)[0]
        result["episodes"] = auc_pairs(deviation, episode, labels, scores.shape[0])
    return result


def own_role_agents(roles: Sequence[str], template: str) -> list[int]:
    """The agents of role ``template`` and the adversaries, who impersonate it: the
    grouping the per-role filter normalises over (``RolePolicy._filter``)."""
    adversaries = is_adversary(roles)
    return [i for i, role in enumerate(roles) if role == template or adversaries[i]]


def own_role_rates(
    scores: np.ndarray,
    roles: Sequence[str],
    template: str,
    threshold_std: float,
    rules: Sequence[Rule],
) -> dict:
    """For a team of several roles (:func:`~advcomm.evaluation.roles.several_roles`):
    :func:`detection_rates` over ``template``'s agents and the adversaries impersonating
    it only. The team side counts that role's windows, and the deviation is from the step
    mean of that group, so a role that scores apart (the VIP) neither drags the mean onto
    the adversary nor outranks it. ``{"role": template, "rates": {rule: rates}}``."""
    group = own_role_agents(roles, template)
    members = [roles[i] for i in group]
    if template not in members:
        raise InputFileError(
            f"the log's roles {list(roles)} hold no agent of the role its adversaries "
            f"impersonate ({template!r}): a log of another scenario?"
        )
    return {
        "role": template,
        "rates": {
            rule: detection_rates(scores[..., group], members, threshold_std, rule)
            for rule in rules
        },
    }
