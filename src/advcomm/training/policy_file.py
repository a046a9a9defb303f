"""Saved policies: role state-dicts plus the config needed to rebuild the model.

Saving by role, not by BenchMARL module path, is what lets a 5-agent cooperative policy
load into a 6- or 11-agent environment with adversaries added.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import torch

from advcomm.devices import on_cpu
from advcomm.validation import InputFileError

if TYPE_CHECKING:
    from advcomm.params import Params

FORMAT = "advcomm-policy/1"


class PolicyFileError(InputFileError):
    """A policy file that is missing, unreadable or not an advcomm policy."""


def save_policy(path: Path, role_states: dict[str, dict], meta: dict[str, Any]) -> None:
    """Write atomically (temp file, then rename) so a kill never leaves half a policy."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    torch.save({"format": FORMAT, "roles": on_cpu(role_states), "meta": meta}, tmp)
    tmp.replace(path)


def load_policy(path: Path) -> tuple[dict[str, dict], dict[str, Any]]:
    """Role state-dicts and metadata of a saved policy."""
    if not path.is_file():
        raise PolicyFileError(f"policy not found: {path} (run the stage that trains it first)")
    try:
        saved = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as err:  # torch raises many types for truncated or foreign files
        raise PolicyFileError(
            f"{path}: not a readable policy file ({err.__class__.__name__})"
        ) from None
    if not isinstance(saved, dict) or saved.get("format") != FORMAT:
        raise PolicyFileError(f"{path}: not an advcomm policy (expected format {FORMAT})")
    return saved["roles"], saved["meta"]


def task_rules(scenario_kwargs: Mapping[str, Any]) -> dict[str, Any]:
    """The scenario rules a policy is bound to: its kwargs less the adversary count, which
    later stages change on purpose (more adversaries beside the same team)."""
    return {key: value for key, value in scenario_kwargs.items() if key != "n_adversaries"}


def task_digest(scenario_kwargs: Mapping[str, Any]) -> str:
    """Short hash of :func:`task_rules`: saved with every policy, compared where it loads."""
    text = json.dumps(task_rules(scenario_kwargs), sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:12]


def check_policy_task(
    path: Path, meta: Mapping[str, Any], scenario: str, scenario_kwargs: Mapping[str, Any]
) -> None:
    """Refuse a policy trained on another scenario, or on other rules of it (another
    ``comms_range``, say) than the params give: its results would be keyed on rules it
    never saw."""
    if meta["scenario"] != scenario:
        raise PolicyFileError(f"{path} was trained on {meta['scenario']}, not {scenario}")
    if meta.get("task_digest") != task_digest(scenario_kwargs):
        trained = meta.get("task", {})
        wanted = task_rules(scenario_kwargs)
        differ = [
            f"{key}={trained.get(key)!r}, params {wanted.get(key)!r}"
            for key in sorted(set(trained) | set(wanted))
            if trained.get(key) != wanted.get(key)
        ]
        raise PolicyFileError(
            f"{path} was trained on other {scenario} rules ({'; '.join(differ)}); "
            "re-run the stage that trains it"
        )


def check_policy_scenario(path: Path, params: Params, scenario: str) -> None:
    """Refuse a policy file trained on another scenario or on other rules than ``params``
    give it (see :func:`check_policy_task`)."""
    rules = params.scenario_config(scenario).model_dump()
    check_policy_task(path, load_policy(path)[1], scenario, rules)
