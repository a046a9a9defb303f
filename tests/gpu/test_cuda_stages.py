"""The GPU path: the smoke DAG's training, collection, detector and filtered-rollout
stages run with ``device: cuda``, and every tensor they hand to the next stage is saved on
the CPU (a result must load on a machine without a GPU). Skipped where CUDA is absent."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
import yaml

from advcomm.profiles import applied

ROOT = Path(__file__).resolve().parents[2]
pytestmark = [
    pytest.mark.gpu,
    pytest.mark.skipif(not torch.cuda.is_available(), reason="needs a CUDA device"),
]
SCENARIO = "vip"


def stage(tmp: Path, name: str, *args: str) -> None:
    result = subprocess.run(
        [
            sys.executable,
            str(ROOT / "stages" / f"{name}.py"),
            "--params",
            str(tmp / "params.yaml"),
            *args,
        ],
        cwd=tmp,
        env={**os.environ, "MLFLOW_TRACKING_URI": f"sqlite:///{tmp / 'mlflow.db'}"},
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert result.returncode == 0, f"{name}: {result.stderr[-3000:]}"


def tensors(value) -> list[torch.Tensor]:
    """Every tensor inside nested dicts, lists and tuples."""
    if isinstance(value, torch.Tensor):
        return [value]
    if isinstance(value, dict):
        return [t for v in value.values() for t in tensors(v)]
    if isinstance(value, list | tuple):
        return [t for v in value for t in tensors(v)]
    return []


@pytest.fixture(scope="module")
def outputs(tmp_path_factory) -> Path:
    tmp = tmp_path_factory.mktemp("cuda")
    raw = applied(ROOT / "params.yaml", ROOT / "profiles" / "smoke.yaml")
    raw["device"] = "cuda"
    (tmp / "params.yaml").write_text(yaml.safe_dump(raw))
    data = tmp / "data"
    seed = "seed_{seed}"  # the smoke profile runs seed 0 only
    ckpt = ("--checkpoints", str(tmp / "checkpoints" / seed))
    stage(tmp, "train_coop", "--scenario", SCENARIO, "--out", str(data / "coop" / seed), *ckpt)
    stage(
        tmp,
        "train_adversary",
        *("--scenario", SCENARIO, "--agent-type", "malicious"),
        *("--coop-policy", str(data / "coop" / seed / "policy.pt")),
        *("--out", str(data / "malicious" / seed), "--checkpoints", str(tmp / "ck_adv" / seed)),
    )
    for agent_type, policy in (("cooperative", "coop"), ("malicious", "malicious")):
        stage(
            tmp,
            "collect_messages",
            *("--scenario", SCENARIO, "--agent-type", agent_type),
            *("--policy", str(data / policy / seed / "policy.pt")),
            *("--out", str(data / "messages" / agent_type / f"{seed}.npz")),
        )
    stage(
        tmp,
        "train_detector",
        *("--scenario", SCENARIO, "--log", str(data / "messages" / "cooperative" / f"{seed}.npz")),
        *("--out", str(data / "detector" / seed)),
    )
    stage(
        tmp,
        "filtered_rollouts",
        *("--scenario", SCENARIO, "--agent-type", "malicious"),
        *("--policy", str(data / "malicious" / seed / "policy.pt")),
        *("--detector", str(data / "detector" / seed / "detector.pt")),
        *("--unfiltered", str(data / "messages" / "malicious" / f"{seed}.npz")),
        *("--out-log", str(data / "rollouts" / "malicious" / f"{seed}_filtered.npz")),
        *("--out", str(data / "rollouts" / "malicious" / f"{seed}.json")),
    )
    return data


@pytest.mark.parametrize(
    "saved", ["coop/seed_0/policy.pt", "malicious/seed_0/policy.pt", "detector/seed_0/detector.pt"]
)
def test_saved_tensors_are_on_the_cpu(outputs, saved):
    found = tensors(torch.load(outputs / saved, weights_only=True))  # no map_location
    assert found and all(t.device.type == "cpu" for t in found)


@pytest.mark.parametrize(
    "log",
    [
        "messages/cooperative/seed_0.npz",
        "messages/malicious/seed_0.npz",
        "rollouts/malicious/seed_0_filtered.npz",
    ],
)
def test_message_logs_hold_finite_arrays(outputs, log):
    with np.load(outputs / log, allow_pickle=False) as archive:
        assert all(
            np.isfinite(archive[k]).all() for k in archive.files if archive[k].dtype.kind == "f"
        )
