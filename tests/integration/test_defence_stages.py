"""Stages train_ensemble and defences on a tiny trained team: the ensemble's team is the
cooperative one trained further on ablated messages, and bad input (an unknown defence,
k beyond what an agent hears, a missing or mismatched ensemble policy) is one line and
exit code 2 before any compute."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
import torch
import yaml

from advcomm.profiles import merge
from advcomm.training.policy_file import load_policy

ROOT = Path(__file__).resolve().parents[2]
TINY = yaml.safe_load((ROOT / "profiles" / "smoke.yaml").read_text())


def write_params(tmp: Path, **defences) -> None:
    raw = merge(yaml.safe_load((ROOT / "params.yaml").read_text()), TINY)
    raw["defences"]["ablation_ensemble"].update(defences)
    raw["defences"]["adaptive"] = []  # this tiny team has no adaptive attackers trained
    (tmp / "params.yaml").write_text(yaml.safe_dump(raw))


def stage(tmp: Path, name: str, *args: str) -> subprocess.CompletedProcess:
    cmd = [sys.executable, str(ROOT / "stages" / f"{name}.py"), "--params", "params.yaml"]
    env = {**os.environ, "MLFLOW_TRACKING_URI": f"sqlite:///{tmp / 'mlflow.db'}"}
    return subprocess.run(
        [*cmd, "--scenario", "discovery", *args],
        cwd=tmp,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )


def train_ensemble(tmp: Path) -> subprocess.CompletedProcess:
    return stage(
        tmp,
        "train_ensemble",
        "--cooperative-policy",
        "coop/seed_{seed}/policy.pt",
        "--out",
        "ensemble/seed_{seed}",
        "--checkpoints",
        "ckpt/ensemble/seed_{seed}",
    )


def defences(tmp: Path, name: str) -> subprocess.CompletedProcess:
    return stage(
        tmp,
        "defences",
        "--defence",
        name,
        "--team-policy",
        "coop/seed_{seed}/policy.pt",
        "--adversaries",
        "adv",
        "--detector",
        "detector/seed_{seed}/detector.pt",
        "--ensemble",
        "ensemble/seed_{seed}/policy.pt",
        "--messages",
        "messages",
        "--rollouts",
        "rollouts",
        "--multi",
        "multi",
        "--out",
        f"out/{name}/seed_{{seed}}.csv",
    )


@pytest.fixture(scope="module")
def trained(tmp_path_factory) -> Path:
    tmp = tmp_path_factory.mktemp("defences")
    write_params(tmp)
    coop = stage(
        tmp, "train_coop", "--out", "coop/seed_{seed}", "--checkpoints", "ckpt/coop/seed_{seed}"
    )
    assert coop.returncode == 0, coop.stderr[-3000:]
    ensemble = train_ensemble(tmp)
    assert ensemble.returncode == 0, ensemble.stderr[-3000:]
    for agent_type in ("faulty", "self_interested", "disruptive", "malicious", "omniscient"):
        # stand-ins the refusals below never get to play
        (tmp / "adv" / agent_type / "seed_0").mkdir(parents=True)
        team = (tmp / "coop" / "seed_0" / "policy.pt").read_bytes()
        (tmp / "adv" / agent_type / "seed_0" / "policy.pt").write_bytes(team)
    return tmp


def test_the_ensemble_is_the_team_trained_further_on_k_messages(trained):
    team, _ = load_policy(trained / "coop" / "seed_0" / "policy.pt")
    ensemble, meta = load_policy(trained / "ensemble" / "seed_0" / "policy.pt")
    assert meta["message_ablation"] == {"k": 2, "seed": 0}
    assert meta["roles"] == ["cooperative"] * 5
    changed = [
        not torch.equal(team["cooperative"][name], tensor)
        for name, tensor in ensemble["cooperative"].items()
    ]
    assert any(changed)
    assert (trained / "ensemble" / "seed_0" / "curve.csv").is_file()


def one_error_line(result: subprocess.CompletedProcess) -> str:
    assert result.returncode == 2, result.stderr[-3000:]
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    return lines[0]


def test_an_unknown_defence_is_refused(trained):
    line = one_error_line(defences(trained, "firewall"))
    assert "--defence 'firewall': unknown defence" in line and "ablation_ensemble" in line


def test_a_missing_ensemble_policy_is_refused(trained, tmp_path):
    write_params(tmp_path)
    (tmp_path / "coop" / "seed_0").mkdir(parents=True)
    (tmp_path / "coop" / "seed_0" / "policy.pt").write_bytes(
        (trained / "coop" / "seed_0" / "policy.pt").read_bytes()
    )
    (tmp_path / "adv").mkdir()
    line = one_error_line(defences(tmp_path, "ablation_ensemble"))
    assert "input not found: ensemble/seed_0/policy.pt" in line


def test_an_ensemble_trained_on_another_k_is_refused(trained):
    write_params(trained, k=1)
    try:
        line = one_error_line(defences(trained, "ablation_ensemble"))
    finally:
        write_params(trained)
    assert "trained on k=2" in line and "defences.ablation_ensemble.k=1" in line


def test_k_beyond_what_an_agent_hears_is_refused_before_training(trained):
    write_params(trained, k=5)
    try:
        line = one_error_line(train_ensemble(trained))
    finally:
        write_params(trained)
    assert "invalid defences.ablation_ensemble.k=5" in line and "at most 4 others" in line
