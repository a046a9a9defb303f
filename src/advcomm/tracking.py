"""MLflow tracking: one run per stage execution, tagged so runs can be compared.

The tracking URI is passed in by the caller (stages default to ``sqlite:///mlflow.db``
and honour ``MLFLOW_TRACKING_URI``); nothing here reads the environment.
"""

from __future__ import annotations

import subprocess
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import mlflow

EXPERIMENT = "advcomm"
DEFAULT_TRACKING_URI = "sqlite:///mlflow.db"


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
    """Start an MLflow run for one stage execution, logging params and tags up front."""
    mlflow.set_tracking_uri(tracking_uri)
    mlflow.set_experiment(EXPERIMENT)
    with mlflow.start_run(run_name=run_name or stage) as run:
        mlflow.set_tags({"stage": stage, "git_commit": git_commit(), **tags})
        mlflow.log_params(flatten(params))
        yield run
