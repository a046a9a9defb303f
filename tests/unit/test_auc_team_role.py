"""The detection tables' team readings (``team_role``): every type's pooled rows, and in a
team of several roles (VIP) the rows ranking the adversary against the agents of the role
it impersonates, as the score stage writes them. Planted VIP scores: the VIP far from
everyone's mean, the adversary moderately off, the regular agents at it."""

import importlib.util
import json
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
from sklearn.metrics import roc_auc_score

from advcomm.evaluation.detection import detection_rates, own_role_agents, own_role_rates
from advcomm.evaluation.roles import several_roles
from advcomm.evaluation.tables import POOLED, TEAM_ROLE, auc_tables
from advcomm.report import verdicts
from advcomm.roles import ADVERSARY
from advcomm.validation import InputFileError

ROOT = Path(__file__).resolve().parents[2]
RULES = ("mean_std", "median_mad")
VIP_ROLES = ["vip", "regular", "regular", "regular", "malicious"]
DISCOVERY_ROLES = ["cooperative"] * 4 + ["malicious"]


def planted(episodes: int = 5, steps: int = 16, seed: int = 0) -> np.ndarray:
    """[E, T, A] window scores: the first agent at 8, the next three at 0, the last at 2."""
    rng = np.random.default_rng(seed)
    scores = np.array([8.0, 0.0, 0.0, 0.0, 2.0]) + 0.3 * rng.standard_normal((episodes, steps, 5))
    scores[:, :3] = np.nan  # no full window yet
    return scores.astype(np.float32)


def scored(scores: np.ndarray, roles: list[str], detectors=("temporal",)) -> dict:
    """A score JSON's result of one type, as stages/score.py writes it."""
    found = {}
    for detector in detectors:
        found[detector] = {"rates": {r: detection_rates(scores, roles, 1.0, r) for r in RULES}}
        if several_roles(roles):
            found[detector]["own_role"] = own_role_rates(scores, roles, "regular", 1.0, RULES)
    return {"agent_type": "malicious", "roles": roles, "detectors": found}


def deviation_auc(scores: np.ndarray, roles: list[str]) -> float:
    """sklearn's AUC of |score − step mean| over every full window, computed afresh."""
    windows = scores[np.isfinite(scores).all(axis=-1)]
    deviation = np.abs(windows - windows.mean(axis=-1, keepdims=True))
    truth = np.broadcast_to([r == "malicious" for r in roles], deviation.shape)
    return float(roc_auc_score(truth.ravel(), deviation.ravel()))


def reading_auc(counts: pd.DataFrame, pairs: pd.DataFrame, detector: str, reading: str) -> float:
    def of(frame: pd.DataFrame) -> pd.DataFrame:
        return frame[(frame.detector == detector) & (frame[TEAM_ROLE] == reading)]

    return verdicts.PooledAUC.of(of(counts), of(pairs)).estimate()


def test_vip_team_gets_own_role_rows_beside_the_pooled_ones():
    scores = planted()
    counts, pairs = auc_tables({"malicious": scored(scores, VIP_ROLES)}, seed=3)
    assert set(counts[TEAM_ROLE]) == set(pairs[TEAM_ROLE]) == {POOLED, "regular"}
    assert set(counts.seed) == {3}
    pooled = reading_auc(counts, pairs, "temporal", POOLED)
    own = reading_auc(counts, pairs, "temporal", "regular")
    assert pooled < 0.5 < 0.95 < own  # the VIP hides the adversary in the pooled reading
    assert pooled == pytest.approx(deviation_auc(scores, VIP_ROLES))
    regular = slice(1, None)  # the regular agents and the adversary impersonating one
    assert own == pytest.approx(deviation_auc(scores[..., regular], VIP_ROLES[regular]))
    windows = counts.set_index(TEAM_ROLE)
    assert list(windows.loc[POOLED, "team_windows"]) == [4 * 13] * 5  # VIP and regulars
    assert list(windows.loc["regular", "team_windows"]) == [3 * 13] * 5  # regulars only
    assert list(windows.loc["regular", "adversary_windows"]) == [13] * 5


def test_the_w1_detector_gets_its_own_role_rows_too():
    result = scored(planted(), VIP_ROLES, detectors=("temporal", "spatial_w1"))
    counts, pairs = auc_tables({"malicious": result}, seed=0)
    readings = counts.groupby("detector")[TEAM_ROLE].unique()
    assert all(set(r) == {POOLED, "regular"} for r in readings)
    assert set(readings.index) == {"temporal", "spatial_w1"}
    assert reading_auc(counts, pairs, "spatial_w1", "regular") > 0.95


def test_a_one_role_team_writes_only_the_pooled_rows():
    result = scored(planted(), DISCOVERY_ROLES, detectors=("temporal", "spatial_w1"))
    assert all("own_role" not in found for found in result["detectors"].values())
    counts, pairs = auc_tables({"malicious": result}, seed=0)
    assert set(counts[TEAM_ROLE]) == set(pairs[TEAM_ROLE]) == {POOLED}
    assert len(counts) == 2 * 5


def test_the_own_role_rows_feed_the_h3_verdict():
    counts, pairs = auc_tables({"malicious": scored(planted(), VIP_ROLES)}, seed=0)
    rates = pd.DataFrame(
        [{"agent_type": "malicious", "seed": 0, "detector": "temporal", "rule": "mean_std"}]
    ).assign(tpr=0.1, fpr=0.3)
    bootstrap = verdicts.Bootstrap(resamples=200, seed=0)
    verdict = verdicts.h3(counts, pairs, rates, bootstrap, several_roles=True)
    assert verdict.comparisons[0].label == "Malicious: AUC against the regular agents"
    assert verdict.outcome == verdicts.SUPPORTED


def test_several_roles_without_own_role_rates_is_an_input_file_error():
    result = scored(planted(), VIP_ROLES)
    del result["detectors"]["temporal"]["own_role"]
    with pytest.raises(InputFileError, match=r"no own-role rates.*re-run the score stage"):
        auc_tables({"malicious": result}, seed=0)


def test_the_own_role_group_is_the_per_role_filters():
    roles = ["vip", "regular", ADVERSARY, "regular"]
    groups = ["regular" if r == ADVERSARY else r for r in roles]  # RolePolicy._filter
    assert own_role_agents(roles, "regular") == [i for i, g in enumerate(groups) if g == "regular"]
    with pytest.raises(InputFileError, match="no agent of the role"):
        own_role_rates(planted(), ["vip"] * 4 + ["malicious"], "regular", 1.0, RULES)


@pytest.fixture
def score_stage():
    spec = importlib.util.spec_from_file_location("score_stage", ROOT / "stages" / "score.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    yield module
    del sys.modules[spec.name]


class Planted:
    """A detector stub that scores every log with the planted scores."""

    window = 4

    def score_agents(self, log) -> np.ndarray:
        return planted()


@pytest.mark.parametrize(
    ("scenario", "roles", "own"),
    [("vip", VIP_ROLES, "regular"), ("discovery", DISCOVERY_ROLES, None)],
)
def test_the_score_stage_writes_the_own_role_rates_of_a_team_of_several_roles(
    tmp_path, monkeypatch, message_log, score_stage, scenario, roles, own
):
    log = message_log(np.zeros((5, 16, 5, 2)), roles)
    log.metadata["scenario"] = scenario
    monkeypatch.setattr(score_stage, "read_log", lambda path: log)
    monkeypatch.setattr(score_stage, "detectors_in", lambda folder: {"temporal": Planted()})
    out = tmp_path / "scores" / "malicious" / "seed_0.json"
    args = SimpleNamespace(
        log=tmp_path / "log.npz", detectors=tmp_path, agent_type="malicious", out=out
    )
    params = SimpleNamespace(detection=SimpleNamespace(filter=SimpleNamespace(threshold_std=1.0)))
    score_stage.score(SimpleNamespace(args=args, params=params))
    result = json.loads(out.read_text())
    found = result["detectors"]["temporal"]
    assert (found.get("own_role") or {}).get("role") == own
    counts, _ = auc_tables({"malicious": result}, seed=0)
    assert set(counts[TEAM_ROLE]) == {POOLED} | ({own} if own else set())


def test_the_score_stage_needs_the_scenario_of_a_team_of_several_roles(message_log, score_stage):
    log = message_log(np.zeros((2, 4, 5, 2)), VIP_ROLES)
    del log.metadata["scenario"]
    with pytest.raises(InputFileError, match="no scenario in its metadata"):
        score_stage.impersonated(log, Path("log.npz"))
    assert (
        score_stage.impersonated(message_log(np.zeros((2, 4, 5, 2)), DISCOVERY_ROLES), None) is None
    )
