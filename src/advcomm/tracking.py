"""MLflow tracking: one run per stage execution, tagged so runs can be compared.

Under ``dvc repro`` every stage CLI runs inside a run named after its DVC stage
(``DVC_STAGE``, set by DVC), so every stage execution has its wall time and commit on
record; a stage that tracks more (params, per-iteration metrics) logs into that run.
Stages track to ``sqlite:///mlflow.db`` unless ``MLFLOW_TRACKING_URI`` says otherwise.
"""

from __future__ import annotations

import fcntl
import os
import subprocess
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager, nullcontext
from pathlib import Path
from typing import Any

import mlflow
from mlflow.entities import Run

EXPERIMENT = "advcomm"
DEFAULT_TRACKING_URI = "sqlite:///mlflow.db"
# MLflow 3's UI opens an experiment without this tag on its GenAI pages ("send your first
# trace"); this value is its classic model-training view, the runs table.
EXPERIMENT_KIND = {"mlflow.experimentKind": "custom_model_development"}


def tracking_uri() -> str:
    return os.environ.get("MLFLOW_TRACKING_URI", DEFAULT_TRACKING_URI)


def use_store(uri: str) -> None:
    """Point MLflow at ``uri`` and select the project's experiment, creating both if new.

    Two processes that open a fresh SQLite store at once both run MLflow's schema
    migrations, and one fails (alembic: "expected to match one row"); stages launched
    side by side do that. An exclusive lock on ``<db>.lock`` makes the first creation
    one at a time; it is held only while the store is opened.
    """
    mlflow.set_tracking_uri(uri)
    prefix = "sqlite:///"
    if not uri.startswith(prefix):
        select_experiment()
        return
    lock = Path(uri.removeprefix(prefix) + ".lock")
    lock.parent.mkdir(parents=True, exist_ok=True)
    with lock.open("w") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        select_experiment()


def select_experiment() -> None:
    """Select the project's experiment, tagged with :data:`EXPERIMENT_KIND` (a store made
    before the tag gets it too) so the UI opens on its runs."""
    experiment = mlflow.set_experiment(EXPERIMENT)
    for key, value in EXPERIMENT_KIND.items():
        if experiment.tags.get(key) != value:
            mlflow.set_experiment_tag(key, value)


def git_commit(cwd: Path | None = None) -> str:
    """The checkout's commit, or ``unknown`` outside git (runs must still be tracked)."""
    try:
        out = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=cwd, capture_output=True, text=True, check=True
        )
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return out.stdout.strip()


def flatten(params: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested params as MLflow's flat ``a.b.c`` keys."""
    flat: dict[str, Any] = {}
    for key, value in params.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            flat.update(flatten(value, f"{name}."))
        else:
            flat[name] = value
    return flat


@contextmanager
def stage_run(
    tracking_uri: str,
    stage: str,
    params: Mapping[str, Any],
    tags: Mapping[str, str],
    run_name: str | None = None,
) -> Iterator[mlflow.ActiveRun]:
    """The MLflow run of one stage execution, with params and tags logged up front.

    Inside the run ``dvc_stage_run`` opened, that run is used (one run per execution).
    """
    active = mlflow.active_run()
    if active is None:
        use_store(tracking_uri)
    with nullcontext(active) if active else mlflow.start_run(run_name=run_name or stage) as run:
        mlflow.set_tags({"stage": stage, "git_commit": git_commit(), **tags})
        mlflow.log_params(flatten(params))
        yield run


def tag_active_run(tags: Mapping[str, str]) -> None:
    """Tag the stage's MLflow run, when one is open (under ``dvc repro``)."""
    if mlflow.active_run() is not None:
        mlflow.set_tags(dict(tags))


def repro_run_name(commit: str) -> str:
    """The MLflow name of the run that stands for a whole ``dvc repro``."""
    return f"dvc repro @ {commit[:7]}"


def stand_for_repro(run_id: str, commit: str, stage_runs: Sequence[Run]) -> None:
    """Make run ``run_id`` (the report's) the one that stands for the whole ``dvc repro``:
    named for it and its commit, with every DVC stage's run (and so its seeds') under it,
    so the UI's runs table opens on one row per repro."""
    client = mlflow.MlflowClient()
    client.set_tag(run_id, "mlflow.runName", repro_run_name(commit))
    for child in stage_runs:
        if "dvc_stage" in child.data.tags:
            client.set_tag(child.info.run_id, "mlflow.parentRunId", run_id)


def join_report_run() -> None:
    """Make the open stage run a child of the newest report run.

    The report makes itself the parent of the stage runs that finished before it; a stage
    that nothing downstream reads (``animations``) runs after it in ``dvc repro``, so it
    joins the report itself. Run before the report, its run is re-parented by the next one.
    """
    active = mlflow.active_run()
    if active is None:
        return
    reports = mlflow.MlflowClient().search_runs(
        [active.info.experiment_id],
        filter_string="tags.stage = 'report' and attributes.status = 'FINISHED'",
        order_by=["attributes.start_time DESC"],
        max_results=1,
    )
    if reports:
        mlflow.set_tag("mlflow.parentRunId", reports[0].info.run_id)


@contextmanager
def dvc_stage_run() -> Iterator[None]:
    """A run named after the DVC stage being executed, when ``dvc repro`` runs us."""
    name = os.environ.get("DVC_STAGE")
    if not name:
        yield
        return
    tags = {"dvc_stage": name}
    with stage_run(tracking_uri(), name.split("@")[0], {}, tags, run_name=name):
        yield
