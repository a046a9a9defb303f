"""The project's MLflow experiment opens on its runs, and every stage run, the animations'
included, sits under the report's parent run."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import mlflow
import numpy as np
import pytest

from advcomm.messages import write_log
from advcomm.tracking import EXPERIMENT, EXPERIMENT_KIND, use_store

ROOT = Path(__file__).resolve().parents[2]
KIND = "mlflow.experimentKind"


@pytest.fixture(scope="module")
def blank_store(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A migrated SQLite store without the project's experiment (migrations take seconds)."""
    path = tmp_path_factory.mktemp("blank") / "mlflow.db"
    mlflow.MlflowClient(f"sqlite:///{path}").search_experiments()
    return path


@pytest.fixture
def store(blank_store: Path, tmp_path: Path) -> str:
    shutil.copy(blank_store, tmp_path / "mlflow.db")
    return f"sqlite:///{tmp_path / 'mlflow.db'}"


def experiment_tags(uri: str) -> dict[str, str]:
    return mlflow.MlflowClient(uri).get_experiment_by_name(EXPERIMENT).tags


def test_a_new_experiment_is_tagged_for_the_classic_runs_view(store: str):
    use_store(store)
    assert experiment_tags(store)[KIND] == EXPERIMENT_KIND[KIND] == "custom_model_development"


def test_an_experiment_made_before_the_tag_gets_it(store: str):
    mlflow.MlflowClient(store).create_experiment(EXPERIMENT)
    assert KIND not in experiment_tags(store)
    use_store(store)
    assert experiment_tags(store)[KIND] == "custom_model_development"


def report_run(uri: str) -> str:
    """A finished run like the report stage's; its id."""
    use_store(uri)
    with mlflow.start_run(run_name="report") as run:
        mlflow.set_tag("stage", "report")
    return run.info.run_id


def test_the_animations_run_joins_the_newest_report_run(
    store: str, tmp_path: Path, message_log: Callable
):
    report_run(store)
    time.sleep(0.01)  # start times in ms: the newer report is unambiguous
    newest = report_run(store)
    rollouts = tmp_path / "rollouts"
    messages = np.zeros((1, 2, 3, 2), np.float32)
    write_log(rollouts / "malicious" / "seed_0_filtered.npz", message_log(messages, ["agent"] * 3))
    env = {**os.environ, "MLFLOW_TRACKING_URI": store, "DVC_STAGE": "animations@discovery"}
    result = subprocess.run(
        [
            sys.executable,
            str(ROOT / "stages" / "animations.py"),
            "--params",
            str(ROOT / "params.yaml"),
            "--rollouts",
            str(rollouts),
            "--out",
            str(tmp_path / "out"),
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr[-2000:]
    assert (tmp_path / "out" / "malicious_filtered.gif").is_file()
    runs = mlflow.search_runs(
        experiment_names=[EXPERIMENT],
        filter_string="tags.dvc_stage = 'animations@discovery'",
        output_format="list",
    )
    assert len(runs) == 1
    assert runs[0].data.tags["mlflow.parentRunId"] == newest
