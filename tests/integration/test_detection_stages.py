"""train_detector and score through their CLIs on synthetic logs with a planted agent."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from advcomm.messages import write_log

ROOT = Path(__file__).resolve().parents[2]


def smooth_messages(rng, n_agents: int, plant: str | None = None) -> np.ndarray:
    """A coherent team (one shared random walk plus small noise); the last agent white
    noise when ``plant == "noise"``."""
    episodes, steps, dims = 6, 40, 4
    walk = np.cumsum(0.05 * rng.normal(size=(episodes, steps, 1, dims)), axis=1)
    messages = walk + 0.02 * rng.normal(size=(episodes, steps, n_agents, dims))
    if plant == "noise":
        messages[:, :, -1] = rng.normal(size=(episodes, steps, dims))
    return messages


def stage(name: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, str(ROOT / "stages" / f"{name}.py"), *args],
        capture_output=True,
        text=True,
        timeout=600,
    )


@pytest.mark.parametrize("detector", ["dominant", "zscore"])
def test_planted_noisy_agent_is_ranked_first_through_the_stages(tmp_path, detector, message_log):
    raw = yaml.safe_load((ROOT / "params.yaml").read_text())
    raw["detection"].update(
        detector=detector,
        window=6,
        epochs=30,
        lr=0.01,
        batch_size=32,
        options={"hid_dim": 16} if detector == "dominant" else {},
    )
    raw["seeds"] = [0]
    params = tmp_path / "params.yaml"
    params.write_text(yaml.safe_dump(raw))
    rng = np.random.default_rng(0)
    team = message_log(smooth_messages(rng, 5), ["cooperative"] * 5)
    planted = message_log(smooth_messages(rng, 6, "noise"), ["cooperative"] * 5 + ["faulty"])
    write_log(tmp_path / "cooperative" / "seed_0.npz", team)
    write_log(tmp_path / "faulty" / "seed_0.npz", planted)

    trained = stage(
        "train_detector",
        "--params",
        str(params),
        "--scenario",
        "discovery",
        "--log",
        str(tmp_path / "cooperative" / "seed_{seed}.npz"),
        "--out",
        str(tmp_path / "det" / "seed_{seed}"),
    )
    assert trained.returncode == 0, trained.stderr[-2000:]
    scored = stage(
        "score",
        "--params",
        str(params),
        "--agent-type",
        "faulty",
        "--log",
        str(tmp_path / "faulty" / "seed_{seed}.npz"),
        "--detectors",
        str(tmp_path / "det" / "seed_{seed}"),
        "--out",
        str(tmp_path / "scores" / "seed_{seed}.json"),
    )
    assert scored.returncode == 0, scored.stderr[-2000:]
    result = json.loads((tmp_path / "scores" / "seed_0.json").read_text())
    result = result["detectors"]["temporal"]
    assert result["rates"]["mean_std"]["auc"] > 0.9
    assert result["rates"]["mean_std"]["tpr"] > 0.9
    means = {column: cell[0] for column, cell in result["scores"].items()}
    assert max(means, key=means.get) == "Adversarial Agent"


def score_every_seed(tmp_path: Path) -> subprocess.CompletedProcess:
    """``score`` on params.yaml's seeds, reading ``log/`` and ``det/``, writing ``s/``."""
    return stage(
        "score",
        *("--agent-type", "faulty", "--params", str(ROOT / "params.yaml")),
        *("--log", str(tmp_path / "log" / "seed_{seed}.npz")),
        *("--detectors", str(tmp_path / "det" / "seed_{seed}")),
        *("--out", str(tmp_path / "s" / "seed_{seed}.json")),
    )


def test_score_refuses_a_missing_detector(tmp_path, message_log):
    rng = np.random.default_rng(0)
    for seed in (0, 1, 2):  # params.yaml's seeds
        log = message_log(smooth_messages(rng, 3), ["cooperative"] * 3)
        write_log(tmp_path / "log" / f"seed_{seed}.npz", log)
        (tmp_path / "det" / f"seed_{seed}").mkdir(parents=True)
    result = score_every_seed(tmp_path)
    assert result.returncode == 2
    assert len(result.stderr.strip().splitlines()) == 1
    assert "seed_0/detector.pt" in result.stderr
    assert not (tmp_path / "s").exists()


def test_a_stage_names_the_seed_whose_input_is_missing(tmp_path):
    result = score_every_seed(tmp_path)
    assert result.returncode == 2
    assert result.stderr.strip() == (
        f"error: seed 0: input not found: {tmp_path / 'log' / 'seed_0.npz'}"
    )
