"""Detectors: planted outliers in synthetic cooperative traffic, save/load, seeds, errors.

Cooperative logs are smooth (per-dimension sinusoids with an agent phase, a component
shared by all agents, a slow random walk, small noise); the communication graph comes
from random-walking positions. A planted agent then emits white noise (same mean and
std as the cooperative messages), its messages plus a constant offset, or one message
held constant. Each detector is tested on the plants it can see (see PLANTED).
"""

from __future__ import annotations

import re

import numpy as np
import pytest
import torch
from sklearn.metrics import roc_auc_score

from advcomm.comms import comms_adjacency
from advcomm.detection import (
    DETECTORS,
    DetectorFileError,
    NotFittedError,
    TemporalDetector,
    make_detector,
    sliding_windows,
)
from advcomm.detection.detectors import DominantDetector, OCGNNDetector
from advcomm.messages.schema import MessageLog

E, T, A, D, W = 8, 40, 6, 8, 10
PLANTED_AGENT = 2
FAST = {"window": W, "epochs": 30, "hid_dim": 16, "batch_size": 32, "lr": 0.01}
CONFIGS = {
    "dominant": {**FAST, "use_delta": True},
    "anomalydae": {**FAST, "use_delta": True, "emb_dim": 16},
    "cola": FAST,
    # One GCN layer: deeper OCGNNs keep the offset only partly (AUC 0.8-0.9 at 2 layers).
    "ocgnn": {**FAST, "num_layers": 1, "hid_dim": 64},
    "zscore": {"window": W},
}
# (detector, plant) pairs expected to rank the planted agent first with AUC > 0.9.
PLANTED = [
    ("dominant", "noise"),
    ("dominant", "offset"),
    ("anomalydae", "noise"),
    ("cola", "noise"),
    ("ocgnn", "offset"),
    ("zscore", "noise"),
    ("zscore", "stuck"),
]


def cooperative(n_episodes: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    t = np.arange(T)[None, :, None, None]
    freq = rng.uniform(0.15, 0.4, size=(n_episodes, 1, 1, D))
    phase = rng.uniform(0, 2 * np.pi, size=(n_episodes, 1, A, D))
    shared = rng.uniform(0, 2 * np.pi, size=(n_episodes, 1, 1, D))
    walk = np.cumsum(rng.normal(0, 0.05, size=(n_episodes, T, A, D)), axis=1)
    noise = rng.normal(0, 0.05, size=(n_episodes, T, A, D))
    messages = np.sin(freq * t + phase) + 0.5 * np.sin(freq * t + shared) + walk + noise
    start = rng.uniform(-0.5, 0.5, size=(n_episodes, 1, A, 2))
    pos = start + np.cumsum(rng.normal(0, 0.05, size=(n_episodes, T, A, 2)), axis=1)
    adjacency = comms_adjacency(torch.tensor(pos, dtype=torch.float32), 0.6).numpy()
    return messages.astype(np.float32), adjacency


def plant(messages: np.ndarray, kind: str, agent: int, seed: int = 3) -> np.ndarray:
    rng = np.random.default_rng(seed)
    out = messages.copy()
    n_episodes = messages.shape[0]
    if kind == "noise":
        out[:, :, agent] = rng.normal(messages.mean(), messages.std(), size=(n_episodes, T, D))
    elif kind == "offset":
        out[:, :, agent] += 3 * messages.std()
    elif kind == "stuck":
        out[:, :, agent] = messages[:, :1, agent]
    else:
        raise ValueError(kind)
    return out


def make_log(messages: np.ndarray, adjacency: np.ndarray) -> MessageLog:
    e, t, a, _ = messages.shape
    zeros = np.zeros((e, t, a), dtype=np.float32)
    return MessageLog(
        messages=messages,
        positions=np.zeros((e, t, a, 2), dtype=np.float32),
        adjacency=adjacency,
        roles=("cooperative",) * a,
        task_rewards=zeros,
        train_rewards=zeros,
        metadata={"scenario": "s", "policy": "p", "seed": 0, "params_hash": "h", "agent_type": "c"},
    )


def agent_auc(scores: np.ndarray, agent: int) -> float:
    """ROC-AUC over (window, agent) pairs: the planted agent's windows are the positives."""
    scores = scores[:, W - 1 :]
    labels = np.zeros(scores.shape, dtype=int)
    labels[..., agent] = 1
    return float(roc_auc_score(labels.ravel(), scores.ravel()))


@pytest.fixture(scope="module")
def train_data():
    return cooperative(E, seed=0)


@pytest.fixture(scope="module")
def test_data():
    return cooperative(4, seed=1)


@pytest.fixture(scope="module")
def fitted(train_data):
    cache: dict[str, TemporalDetector] = {}

    def get(name: str) -> TemporalDetector:
        if name not in cache:
            cache[name] = make_detector(name, **CONFIGS[name]).fit(*train_data)
        return cache[name]

    return get


def test_registry_covers_every_detector():
    assert set(DETECTORS) == {"dominant", "anomalydae", "cola", "ocgnn", "zscore"}
    assert set(CONFIGS) == set(DETECTORS)
    for name, cls in DETECTORS.items():
        assert cls.name == name and issubclass(cls, TemporalDetector)


@pytest.mark.parametrize(("name", "kind"), PLANTED)
def test_planted_agent_ranks_first(fitted, test_data, name, kind):
    messages, adjacency = test_data
    scores = fitted(name).score_agents(make_log(plant(messages, kind, PLANTED_AGENT), adjacency))
    auc = agent_auc(scores, PLANTED_AGENT)
    mean_per_agent = np.nanmean(scores, axis=(0, 1))
    assert int(np.argmax(mean_per_agent)) == PLANTED_AGENT, mean_per_agent
    assert auc > 0.9, f"{name} on {kind}: AUC {auc:.3f}"


def test_zscore_is_blind_to_a_constant_offset(fitted, test_data):
    """Documented: it sees message changes only, and an offset does not change them."""
    messages, adjacency = test_data
    detector = fitted("zscore")
    plain = detector.score_agents(make_log(messages, adjacency))
    offset = detector.score_agents(make_log(plant(messages, "offset", PLANTED_AGENT), adjacency))
    np.testing.assert_allclose(offset, plain, rtol=1e-4, atol=1e-4)


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_score_shapes_and_causality(fitted, test_data, name):
    detector = fitted(name)
    messages, adjacency = test_data
    scores = detector.score_agents(make_log(messages, adjacency))
    assert scores.shape == (4, T, A) and scores.dtype == np.float32
    assert np.isnan(scores[:, : W - 1]).all()
    assert np.isfinite(scores[:, W - 1 :]).all()

    msgs, adj, _ = sliding_windows(messages, adjacency, W)
    windows = detector.score_windows(msgs, adj)
    assert isinstance(windows, torch.Tensor) and windows.shape == (msgs.shape[0], A)
    assert windows.dtype == torch.float32
    np.testing.assert_allclose(scores[:, W - 1 :].reshape(-1, A), windows.numpy(), atol=1e-5)
    # A window's score does not depend on the other windows scored with it.
    np.testing.assert_allclose(
        detector.score_windows(msgs[5:8], adj[5:8]).numpy(), windows[5:8].numpy(), atol=1e-5
    )

    cut = 20
    changed, changed_adj = messages.copy(), adjacency.copy()
    changed[:, cut + 1 :] = np.random.default_rng(0).normal(0, 5, changed[:, cut + 1 :].shape)
    changed_adj[:, cut + 1 :] = False
    after = detector.score_agents(make_log(changed, changed_adj))
    np.testing.assert_array_equal(after[:, : cut + 1], scores[:, : cut + 1])


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_save_load_round_trip(fitted, test_data, tmp_path, name):
    detector = fitted(name)
    log = make_log(*test_data)
    path = tmp_path / "sub" / f"{name}.pt"
    detector.save(path)
    for loader in (TemporalDetector, type(detector)):
        loaded = loader.load(path)
        assert type(loaded) is type(detector)
        assert loaded.get_params() == detector.get_params()
        assert loaded.n_agents_ == A and loaded.message_dim_ == D
        np.testing.assert_array_equal(loaded.score_agents(log), detector.score_agents(log))


def test_load_errors(fitted, tmp_path):
    missing = tmp_path / "missing.pt"
    with pytest.raises(DetectorFileError, match=re.escape(str(missing))) as info:
        TemporalDetector.load(missing)
    assert "\n" not in str(info.value)

    corrupt = tmp_path / "corrupt.pt"
    corrupt.write_bytes(b"this is not a detector")
    with pytest.raises(DetectorFileError, match=re.escape(str(corrupt))) as info:
        TemporalDetector.load(corrupt)
    assert "\n" not in str(info.value)
    assert issubclass(DetectorFileError, ValueError)

    good = tmp_path / "dominant.pt"
    fitted("dominant").save(good)
    truncated = tmp_path / "truncated.pt"
    truncated.write_bytes(good.read_bytes()[:200])
    with pytest.raises(DetectorFileError, match=re.escape(str(truncated))):
        TemporalDetector.load(truncated)
    with pytest.raises(DetectorFileError, match="not a OCGNNDetector"):
        OCGNNDetector.load(good)
    other = tmp_path / "other.pt"
    torch.save({"weights": torch.zeros(3)}, other)
    with pytest.raises(DetectorFileError, match="not an advcomm detector"):
        TemporalDetector.load(other)


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_same_seed_same_scores(train_data, test_data, name):
    params = {**CONFIGS[name], "epochs": 3}
    log = make_log(*test_data)
    first = make_detector(name, **params).fit(*train_data, seed=5).score_agents(log)
    again = make_detector(name, **params).fit(*train_data, seed=5).score_agents(log)
    np.testing.assert_array_equal(first, again)
    if name != "zscore":
        other = make_detector(name, **params).fit(*train_data, seed=6).score_agents(log)
        assert not np.array_equal(first, other, equal_nan=True)


def test_fit_accepts_torch_and_numpy(train_data, test_data):
    params = {**CONFIGS["dominant"], "epochs": 2}
    log = make_log(*test_data)
    from_numpy = make_detector("dominant", **params).fit(*train_data).score_agents(log)
    tensors = [torch.from_numpy(a) for a in train_data]
    from_torch = make_detector("dominant", **params).fit(*tensors).score_agents(log)
    np.testing.assert_array_equal(from_numpy, from_torch)


def test_fitted_attributes(fitted):
    detector = fitted("dominant")
    assert len(detector.loss_history_) == CONFIGS["dominant"]["epochs"]
    assert detector.loss_history_[-1] < detector.loss_history_[0]
    assert detector.feature_mean_.shape == (2 * D,)
    ocgnn = fitted("ocgnn")
    assert ocgnn.center_.shape == (64,) and ocgnn.radius_ > 0
    assert fitted("cola").negatives_.shape == (64, D)


def test_agent_count_at_scoring(fitted, test_data):
    messages, adjacency = test_data
    msgs, adj, _ = sliding_windows(messages[:, :, :5], adjacency[:, :, :5, :5], W)
    assert fitted("dominant").score_windows(msgs, adj).shape == (msgs.shape[0], 5)
    with pytest.raises(ValueError, match="fitted on 6 agents"):
        fitted("anomalydae").score_windows(msgs, adj)


def test_make_detector_errors():
    with pytest.raises(ValueError, match="unknown detector 'x'; known: ") as info:
        make_detector("x")
    for name in DETECTORS:
        assert name in str(info.value)
    with pytest.raises(ValueError, match=r"unknown parameters \['hidden'\]"):
        make_detector("dominant", hidden=3)
    with pytest.raises(ValueError, match="window"):
        make_detector("cola", window=0)
    with pytest.raises(ValueError, match="lr"):
        make_detector("ocgnn", lr=0)


def test_usage_errors(fitted, test_data):
    messages, adjacency = test_data
    with pytest.raises(NotFittedError):
        DominantDetector().score_windows(messages[:, :W], adjacency[:, :W])
    with pytest.raises(ValueError, match="window is 10"):
        fitted("zscore").score_windows(messages[:, :5], adjacency[:, :5])
    with pytest.raises(ValueError, match="message_dim"):
        fitted("cola").score_windows(messages[:, :W, :, :3], adjacency[:, :W])
    with pytest.raises(ValueError, match="fewer than window"):
        make_detector("zscore", window=W).fit(messages[:, :5], adjacency[:, :5])
