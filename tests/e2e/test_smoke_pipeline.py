"""The whole DAG on the smoke profile, in a throw-away copy of this checkout."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.e2e


@pytest.fixture(scope="module")
def smoke_copy(tmp_path_factory) -> Path:
    dest = tmp_path_factory.mktemp("smoke")
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}:{os.environ['PATH']}"}
    result = subprocess.run(
        [str(ROOT / "tools" / "smoke.sh"), str(dest)],
        capture_output=True,
        text=True,
        env=env,
        timeout=1200,
    )
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    return dest


def declared_outputs(copy: Path) -> list[Path]:
    lock = yaml.safe_load((copy / "dvc.lock").read_text())
    return [
        copy / out["path"] for stage in lock["stages"].values() for out in stage.get("outs", [])
    ]


def test_every_declared_output_exists_and_parses(smoke_copy):
    outputs = declared_outputs(smoke_copy)
    assert outputs, "the DAG declared no outputs"
    for path in outputs:
        assert path.exists(), path
        if path.suffix == ".json":
            json.loads(path.read_text())


def test_smoke_profile_was_applied(smoke_copy):
    summary = json.loads((smoke_copy / "data" / "vip" / "random_baseline.json").read_text())
    assert summary["episodes"] == 2  # 1 episode x 2 envs, not the thesis's 60 envs


def test_one_mlflow_run_per_training_stage_execution(smoke_copy):
    import mlflow

    lock = yaml.safe_load((smoke_copy / "dvc.lock").read_text())
    trained = sorted(name.split("@")[0] for name in lock["stages"] if name.startswith("train_"))
    mlflow.set_tracking_uri(f"sqlite:///{smoke_copy / 'mlflow.db'}")
    runs = mlflow.search_runs(experiment_names=["advcomm"], output_format="list")
    assert sorted(run.data.tags["stage"] for run in runs) == trained
    assert len(trained) == 2 + 2 * 4  # per scenario: cooperative + four adversary types


@pytest.mark.parametrize(
    ("scenario", "table"),
    [("discovery", "6.1"), ("discovery", "6.2"), ("vip", "6.8"), ("vip", "6.9")],
)
def test_statistics_tables_have_the_thesis_rows(smoke_copy, scenario, table):
    import pandas as pd

    reference = pd.read_csv(ROOT / "reference" / "thesis_tables.csv", dtype={"table": str})
    expected = list(dict.fromkeys(reference[reference.table == table].row))
    ours = pd.read_csv(smoke_copy / "reports" / "tables" / scenario / f"table_{table}.csv")
    assert list(ours["row"]) == expected
    assert not ours.isna().any().any()


def test_second_repro_runs_nothing(smoke_copy):
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}:{os.environ['PATH']}"}
    result = subprocess.run(
        ["dvc", "repro"], cwd=smoke_copy, capture_output=True, text=True, env=env, timeout=300
    )
    assert result.returncode == 0, result.stderr
    assert "Running stage" not in result.stdout
    assert "Data and pipelines are up to date" in result.stdout
