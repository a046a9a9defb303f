"""Profiles: small override files merged onto params.yaml (smoke, demo, timing).

A profile changes sizes, never semantics, so the smoke pipeline exercises the exact
code and DAG of the thesis run, only with tiny numbers.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml


def merge(
    base: dict[str, Any], overrides: dict[str, Any], path: tuple[str, ...] = ()
) -> dict[str, Any]:
    """Deep-merge ``overrides`` onto ``base`` (mappings merge, everything else replaces).

    A key absent from ``base`` is an error: a profile that mistypes a key would
    otherwise silently run with the thesis value.
    """
    merged = dict(base)
    for key, value in overrides.items():
        where = (*path, str(key))
        if key not in base:
            raise ValueError(f"profile key {'.'.join(where)} is not in params")
        if isinstance(value, dict) and isinstance(base[key], dict):
            merged[key] = merge(base[key], value, where)
        else:
            merged[key] = value
    return merged


def applied(params: Path, profile: Path) -> dict[str, Any]:
    """The raw params of ``params`` with ``profile`` merged on (not yet validated)."""
    base = yaml.safe_load(params.read_text())
    return merge(base, yaml.safe_load(profile.read_text()) or {})
