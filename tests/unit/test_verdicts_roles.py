"""H3 in a team of several roles: the adversary is ranked against the cooperative agents
of the role it impersonates, the pooled reading beside it. Planted VIP scores: the VIP
scores far from everyone, which drags the step mean onto the adversary, so against every
team agent it looks the most normal, and against the regular agents it stands out."""

import numpy as np
import pandas as pd
import pytest
from sklearn.metrics import roc_auc_score

from advcomm.evaluation.detection import detection_rates
from advcomm.evaluation.tables import auc_tables
from advcomm.report import verdicts
from advcomm.report.verdicts import CONTRADICTED, POOLED, SUPPORTED, TEAM_ROLE
from advcomm.validation import InputFileError

BOOT = verdicts.Bootstrap(resamples=300, seed=0)
ROLES = ["vip", "regular", "regular", "regular", "malicious"]
OWN = slice(1, None)  # the regular agents and the adversary impersonating one


def planted(episodes: int = 6, steps: int = 20) -> np.ndarray:
    """[E, T, A] window scores: VIP at 8, regular agents at 0, the adversary at 2."""
    rng = np.random.default_rng(0)
    scores = np.array([8.0, 0.0, 0.0, 0.0, 2.0]) + 0.3 * rng.standard_normal((episodes, steps, 5))
    scores[:, :3] = np.nan  # no full window yet
    return scores.astype(np.float32)


def counts_of(scores: np.ndarray, roles: list[str], reading: str) -> tuple[pd.DataFrame, ...]:
    """The AUC counts the detection tables would write for one team reading."""
    rates = detection_rates(scores, roles, 1.0, "mean_std")
    found = {"malicious": {"detectors": {"temporal": {"rates": {"mean_std": rates}}}}}
    return tuple(frame.assign(**{TEAM_ROLE: reading}) for frame in auc_tables(found, seed=0))


def h3_inputs(readings: dict[str, tuple[slice, list[str]]]) -> tuple[pd.DataFrame, ...]:
    scores = planted()
    tables = [counts_of(scores[..., agents], roles, r) for r, (agents, roles) in readings.items()]
    counts, pairs = (pd.concat(frames, ignore_index=True) for frames in zip(*tables, strict=True))
    rates = pd.DataFrame(
        [{"agent_type": "malicious", "seed": 0, "detector": "temporal", "rule": "mean_std"}]
    ).assign(tpr=0.1, fpr=0.3)
    return counts, pairs, rates


BOTH = {POOLED: (slice(None), ROLES), "regular": (OWN, ROLES[OWN])}


def deviation_auc(scores: np.ndarray, adversary: np.ndarray) -> float:
    """sklearn's AUC of |score − step mean| over every full window, computed afresh."""
    windows = scores[np.isfinite(scores).all(axis=-1)]
    deviation = np.abs(windows - windows.mean(axis=-1, keepdims=True))
    truth = np.broadcast_to(adversary, deviation.shape)
    return float(roc_auc_score(truth.ravel(), deviation.ravel()))


def test_the_own_role_reading_finds_the_adversary_the_pooled_one_hides():
    verdict = verdicts.h3(*h3_inputs(BOTH), BOOT, several_roles=True)
    (own,) = verdict.comparisons
    pooled = verdict.aside[0]
    assert own.label == "Malicious: AUC against the regular agents"
    assert own.outcome == SUPPORTED and verdict.outcome == SUPPORTED
    assert pooled.label == "Malicious: AUC against every team agent (pooled)"
    assert pooled.outcome == CONTRADICTED and pooled.estimate < 0.5
    scores = planted()
    adversary = np.array([role == "malicious" for role in ROLES])
    assert pooled.estimate == pytest.approx(deviation_auc(scores, adversary))
    assert own.estimate == pytest.approx(deviation_auc(scores[..., OWN], adversary[OWN]))
    text = verdict.markdown()
    assert "Beside the verdict: Malicious: AUC against every team agent (pooled)" in text
    assert "cooperative agents of the role it impersonates" in verdict.rule
    assert "Malicious, seed 0: the thesis rule flags TPR 0.10 vs FPR 0.30" in text


def test_one_role_reads_the_pooled_counts_as_the_own_role_ones():
    counts, pairs, rates = h3_inputs({POOLED: (slice(None), ROLES)})
    verdict = verdicts.h3(
        counts.drop(columns=TEAM_ROLE), pairs.drop(columns=TEAM_ROLE), rates, BOOT
    )
    assert [c.label for c in verdict.comparisons] == ["Malicious: AUC"] and not verdict.aside


def test_several_roles_without_own_role_counts_is_an_input_file_error():
    counts, pairs, rates = h3_inputs({POOLED: (slice(None), ROLES)})
    with pytest.raises(InputFileError, match=r"no own-role rows .*'team_role'.*detection_tables"):
        verdicts.h3(counts, pairs, rates, BOOT, several_roles=True)
    vip = {**BOTH, "vip": (slice(None), ROLES)}
    with pytest.raises(InputFileError, match=r"own-role rows for \['regular', 'vip'\]"):
        verdicts.h3(*h3_inputs(vip), BOOT, several_roles=True)
