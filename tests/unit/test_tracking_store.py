"""Opening a fresh MLflow SQLite store from several processes at once (stages launched
side by side): every one must get the project's experiment, none a migration error."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

OPEN_STORE = (
    "import sys, mlflow; from advcomm.tracking import EXPERIMENT, use_store; "
    "use_store(sys.argv[1]); print(mlflow.get_experiment_by_name(EXPERIMENT).experiment_id)"
)


def test_processes_opening_a_fresh_store_together_all_get_the_experiment(tmp_path: Path):
    uri = f"sqlite:///{tmp_path / 'mlflow.db'}"
    procs = [
        subprocess.Popen(
            [sys.executable, "-c", OPEN_STORE, uri],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for _ in range(4)
    ]
    results = [proc.communicate(timeout=600) for proc in procs]
    errors = [err for proc, (_, err) in zip(procs, results, strict=True) if proc.returncode]
    assert not errors, errors[0][-2000:]
    assert len({out.strip() for out, _ in results}) == 1  # one experiment, seen by all
