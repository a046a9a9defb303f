"""What every stage CLI shares: reading a params file and the exit-code-2 contract.

Bad input (a params typo, a missing or corrupt file) is reported as one line on stderr
with exit code 2 before any compute; anything else is a bug and keeps its traceback.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from pathlib import Path

import yaml

from advcomm.params import Params, ParamsError, parse_params
from advcomm.tracking import dvc_stage_run
from advcomm.validation import InputFileError


class InputError(ValueError):
    """Input a user can fix: a missing file, a corrupt checkpoint or log."""


def load_params(path: Path) -> Params:
    """Read and validate a params file."""
    if not path.is_file():
        raise InputError(f"params file not found: {path}")
    try:
        raw = yaml.safe_load(path.read_text())
    except yaml.YAMLError as err:
        raise InputError(f"{path}: not valid YAML ({err.__class__.__name__})") from None
    try:
        return parse_params(raw)
    except ParamsError as err:
        raise InputError(f"{path}: {err}") from None


def require_scenario(params: Params, scenario: str, path: Path) -> None:
    """A stage asked for a scenario its params file has no section for."""
    if scenario not in params.scenarios:
        raise InputError(f"{path}: no section scenarios.{scenario}")


def run(main: Callable[[], None]) -> None:
    """Run a stage's ``main`` (in its DVC stage's MLflow run); input errors become one
    line on stderr and exit code 2."""
    torch = sys.modules.get("torch")  # imported before advcomm set OMP_NUM_THREADS
    if torch is not None:
        torch.set_num_threads(int(os.environ["OMP_NUM_THREADS"]))
    try:
        with dvc_stage_run():
            main()
    except (InputError, ParamsError, InputFileError) as err:
        print(f"error: {err}", file=sys.stderr)
        sys.exit(2)
