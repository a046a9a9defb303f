"""Every integration test logs to its own MLflow store, never to the checkout's.

Stages started without ``MLFLOW_TRACKING_URI`` log to ``sqlite:///mlflow.db`` in the
working directory, which for a test run is the user's checkout.
"""

from __future__ import annotations

import pytest


@pytest.fixture(autouse=True)
def own_tracking_store(tmp_path_factory, monkeypatch) -> None:
    store = tmp_path_factory.mktemp("mlflow") / "mlflow.db"
    monkeypatch.setenv("MLFLOW_TRACKING_URI", f"sqlite:///{store}")
