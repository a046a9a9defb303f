"""Serve the MLflow UI on the tracking store, saying first where the runs are.

MLflow 3's UI opens on an experiment's GenAI pages unless the browser was told
otherwise (the sidebar's workflow switch lives in the browser's local storage), so this
prints the URL of the advcomm experiment's runs table and the switch to pick before it
serves. A store without the advcomm experiment (nothing run yet, or another URI) is one
line and exit 2, instead of an empty UI.
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
from pathlib import Path

from advcomm.tracking import EXPERIMENT, tracking_uri

SQLITE = "sqlite:///"
SIDEBAR = "Model training"  # the sidebar's workflow switch that shows runs, not traces


def experiment_id(uri: str) -> str | None:
    """The advcomm experiment's id in ``uri``, or None; a SQLite file that is not there
    is not created."""
    if uri.startswith(SQLITE) and not Path(uri.removeprefix(SQLITE)).is_file():
        return None
    from mlflow.tracking import MlflowClient

    found = MlflowClient(tracking_uri=uri).get_experiment_by_name(EXPERIMENT)
    return None if found is None else found.experiment_id


def runs_url(host: str, port: int, experiment: str) -> str:
    return f"http://{host}:{port}/#/experiments/{experiment}/runs"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--host", default="127.0.0.1")
    parser.add_argument("--port", type=int, default=5000)
    parser.add_argument("--check", action="store_true", help="print the URL, do not serve")
    args = parser.parse_args()
    uri = tracking_uri()
    experiment = experiment_id(uri)
    if experiment is None:
        print(
            f"error: {uri} holds no {EXPERIMENT!r} experiment (run dvc repro, or point "
            "MLFLOW_TRACKING_URI at a run's store, e.g. sqlite:///demo-run/mlflow.db)",
            file=sys.stderr,
        )
        sys.exit(2)
    print(f"advcomm runs: {runs_url(args.host, args.port, experiment)}")
    print(f"(if the page shows GenAI traces, pick '{SIDEBAR}' in the sidebar's switch)")
    sys.stdout.flush()
    if args.check:
        return
    mlflow = shutil.which("mlflow", path=str(Path(sys.executable).parent)) or "mlflow"
    command = [mlflow, "ui", "--backend-store-uri", uri, "--host", args.host]
    os.execv(mlflow, [*command, "--port", str(args.port)])


if __name__ == "__main__":
    main()
