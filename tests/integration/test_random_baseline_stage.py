"""The random_baseline stage CLI: real output on tiny params, exit 2 on bad input."""

import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
STAGE = ROOT / "stages" / "random_baseline.py"


def tiny_params(tmp_path: Path, **changes) -> Path:
    raw = yaml.safe_load((ROOT / "params.yaml").read_text())
    for section in raw["scenarios"].values():
        section.update(num_envs=2, max_steps=5)
    raw["check"]["episodes"] = 1
    raw.update(changes)
    path = tmp_path / "params.yaml"
    path.write_text(yaml.safe_dump(raw))
    return path


def run_stage(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, str(STAGE), *args], capture_output=True, text=True, timeout=120
    )


@pytest.mark.parametrize("scenario", ["discovery", "vip"])
def test_writes_the_baseline(tmp_path, scenario):
    out = tmp_path / "baseline.json"
    result = run_stage(
        "--params", str(tiny_params(tmp_path)), "--scenario", scenario, "--out", str(out)
    )
    assert result.returncode == 0, result.stderr
    summary = json.loads(out.read_text())
    assert summary["episodes"] == 2
    assert summary["observation_width"] == 19
    assert len(summary["mean_return_per_agent"]) == len(summary["roles"])


def test_typo_in_params_exits_2_with_one_line(tmp_path):
    result = run_stage(
        "--params",
        str(tiny_params(tmp_path, sede=1)),
        "--scenario",
        "vip",
        "--out",
        str(tmp_path / "x.json"),
    )
    assert result.returncode == 2
    assert result.stderr.strip().splitlines() == [
        f"error: {tmp_path / 'params.yaml'}: params: invalid sede=1 (unknown key)"
    ]
    assert not (tmp_path / "x.json").exists()


@pytest.mark.parametrize(
    ("content", "message"),
    [(None, "params file not found"), ("seed: [1\n", "not valid YAML")],
)
def test_missing_or_corrupt_params_exit_2(tmp_path, content, message):
    path = tmp_path / "params.yaml"
    if content is not None:
        path.write_text(content)
    result = run_stage("--params", str(path), "--scenario", "vip", "--out", str(tmp_path / "o"))
    assert result.returncode == 2
    assert message in result.stderr
