"""Saved policies: role state-dicts plus the config needed to rebuild the model.

Saving by role, not by BenchMARL module path, is what lets a 5-agent cooperative policy
load into a 6- or 11-agent environment with adversaries added.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import torch

from advcomm.devices import on_cpu
from advcomm.validation import InputFileError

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


def check_policy_scenario(path: Path, scenario: str) -> None:
    """Refuse a policy trained on another scenario than the one it is asked to play."""
    trained_on = load_policy(path)[1]["scenario"]
    if trained_on != scenario:
        raise PolicyFileError(f"{path} was trained on {trained_on}, not {scenario}")
