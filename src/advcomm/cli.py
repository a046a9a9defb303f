"""What every stage CLI shares: reading a params file and the exit-code-2 contract.

Bad input (a params typo, a missing or corrupt file) is reported as one line on stderr
with exit code 2 before any compute; anything else is a bug and keeps its traceback.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

import yaml

from advcomm.params import Params, ParamsError, parse_params
from advcomm.tracking import dvc_stage_run, tag_active_run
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


def stage_parser(
    description: str | None, *, scenario: bool = True, agent_type: bool = False
) -> argparse.ArgumentParser:
    """A stage's argument parser with the options stages share: ``--params`` and, where
    the stage takes them, ``--scenario`` and ``--agent-type``."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--params", type=Path, default=Path("params.yaml"))
    if scenario:
        parser.add_argument("--scenario", required=True)
    if agent_type:
        parser.add_argument("--agent-type", required=True)
    return parser


def stage_args(
    parser: argparse.ArgumentParser,
    known_types: Callable[[Params], Sequence[str]] | None = None,
) -> tuple[argparse.Namespace, Params]:
    """Parse a stage's arguments and validate its params before any compute: the params
    file, the scenario's section and, with ``known_types``, the agent type among them."""
    args = parser.parse_args()
    params = load_params(args.params)
    if getattr(args, "scenario", None) is not None:
        require_scenario(params, args.scenario, args.params)
    if known_types is not None:
        known = list(known_types(params))
        if args.agent_type not in known:
            raise InputError(
                f"unknown agent type {args.agent_type!r}; {args.params} knows {', '.join(known)}"
            )
    tag_active_run({"seeds": ",".join(map(str, params.seeds))})  # each seed's run: "seed"
    return args, params


def trained_types(params: Params) -> list[str]:
    """The agent types ``train_adversary`` trains: ``agents.types``."""
    return list(params.agents.types)


def logged_types(params: Params) -> list[str]:
    """Every agent type a message log can hold: the team, ``agents.types``, omniscient."""
    return ["cooperative", *params.agents.types, "omniscient"]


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
