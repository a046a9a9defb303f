"""The MLflow UI opens on the runs: a real MLflow server on loopback, asked over its
REST API, holds the advcomm experiment with its classic-view tag, one top-level run named
for the dvc repro and its commit, and every stage's run nested under it."""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import mlflow
import pytest

from advcomm.tracking import EXPERIMENT, EXPERIMENT_KIND, dvc_stage_run, stage_run, stand_for_repro

ROOT = Path(__file__).resolve().parents[2]
COMMIT = "0123456789abcdef"


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def get(url: str) -> dict:
    with urllib.request.urlopen(url, timeout=10) as response:
        return json.load(response)


def post(url: str, body: dict) -> dict:
    request = urllib.request.Request(
        url, json.dumps(body).encode(), {"Content-Type": "application/json"}
    )
    with urllib.request.urlopen(request, timeout=10) as response:
        return json.load(response)


@pytest.fixture
def repro_store(tmp_path, monkeypatch) -> str:
    """A store as a dvc repro leaves it: two stage runs, one with a seed's run inside,
    then the report's run standing for the repro."""
    uri = f"sqlite:///{tmp_path / 'mlflow.db'}"
    monkeypatch.setenv("MLFLOW_TRACKING_URI", uri)
    for stage in ("train_coop@vip", "collect_cooperative@vip"):
        monkeypatch.setenv("DVC_STAGE", stage)
        with dvc_stage_run(), mlflow.start_run(run_name=f"{stage}/seed_0", nested=True):
            mlflow.set_tag("seed", "0")
    monkeypatch.setenv("DVC_STAGE", "report")
    with dvc_stage_run(), stage_run(uri, "report", {}, {}) as report:
        children = mlflow.search_runs(
            experiment_names=[EXPERIMENT],
            filter_string="tags.dvc_stage != 'report'",
            output_format="list",
        )
        stand_for_repro(report.info.run_id, COMMIT, children)
    return uri


@pytest.fixture
def server(repro_store):
    port = free_port()
    process = subprocess.Popen(
        [
            str(Path(sys.executable).parent / "mlflow"),
            "server",
            "--backend-store-uri",
            repro_store,
            "--host",
            "127.0.0.1",
            "--port",
            str(port),
            "--workers",
            "1",
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    base = f"http://127.0.0.1:{port}"
    try:
        for _ in range(120):  # at most a minute for the server to answer
            try:
                urllib.request.urlopen(f"{base}/health", timeout=2)
                break
            except OSError:
                time.sleep(0.5)
        else:
            pytest.fail("the MLflow server did not answer on loopback within a minute")
        yield base
    finally:
        process.terminate()
        process.wait(timeout=30)


def test_the_server_shows_one_repro_run_with_every_stage_under_it(server):
    found = get(f"{server}/api/2.0/mlflow/experiments/get-by-name?experiment_name={EXPERIMENT}")
    experiment = found["experiment"]
    tags = {tag["key"]: tag["value"] for tag in experiment.get("tags", [])}
    assert EXPERIMENT_KIND.items() <= tags.items()
    runs = post(
        f"{server}/api/2.0/mlflow/runs/search",
        {"experiment_ids": [experiment["experiment_id"]], "max_results": 100},
    )["runs"]
    by_id = {run["info"]["run_id"]: run for run in runs}
    tags_of = {
        run_id: {tag["key"]: tag["value"] for tag in run["data"].get("tags", [])}
        for run_id, run in by_id.items()
    }
    top = [run_id for run_id, tags in tags_of.items() if "mlflow.parentRunId" not in tags]
    assert len(top) == 1
    assert by_id[top[0]]["info"]["run_name"] == f"dvc repro @ {COMMIT[:7]}"
    stages = [
        run_id
        for run_id, tags in tags_of.items()
        if tags.get("dvc_stage") != "report" and "dvc_stage" in tags
    ]
    assert len(stages) == 2
    assert all(tags_of[run_id]["mlflow.parentRunId"] == top[0] for run_id in stages)
    seeds = [run_id for run_id, tags in tags_of.items() if "seed" in tags]
    assert len(seeds) == 2 and all(tags_of[s]["mlflow.parentRunId"] in stages for s in seeds)


def test_mlflow_ui_prints_the_runs_table_and_refuses_a_store_without_the_experiment(
    repro_store, tmp_path
):
    tool = [sys.executable, str(ROOT / "tools" / "mlflow_ui.py"), "--check", "--port", "5123"]
    ok = subprocess.run(tool, capture_output=True, text=True, timeout=120)
    assert ok.returncode == 0, ok.stderr
    experiment = mlflow.MlflowClient(tracking_uri=repro_store).get_experiment_by_name(EXPERIMENT)
    url = f"http://127.0.0.1:5123/#/experiments/{experiment.experiment_id}/runs"
    assert url in ok.stdout and "'Model training'" in ok.stdout
    empty = f"sqlite:///{tmp_path / 'empty' / 'mlflow.db'}"
    refused = subprocess.run(
        tool,
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, "MLFLOW_TRACKING_URI": empty},
    )
    assert refused.returncode == 2
    assert refused.stderr.strip().splitlines() == [
        f"error: {empty} holds no 'advcomm' experiment (run dvc repro, or point "
        "MLFLOW_TRACKING_URI at a run's store, e.g. sqlite:///demo-run/mlflow.db)"
    ]
    assert not (tmp_path / "empty").exists()
