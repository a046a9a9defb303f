"""Where each seed's results live: ``{seed}`` in a stage's path options, ``seed_<k>``
entries in a stage's folder. Kept apart from the engine so that the table and report
stages, which only read per-seed folders, depend on nothing else."""

from __future__ import annotations

from pathlib import Path

SEED = "{seed}"


def seed_entry(folder: Path, seed: int, suffix: str = "") -> Path:
    """Where a per-seed stage put one seed's result in its folder: ``seed_<k><suffix>``."""
    return folder / f"seed_{seed}{suffix}"


def seed_path(template: Path, seed: int) -> Path:
    """A path option with ``{seed}`` filled in."""
    return Path(str(template).replace(SEED, str(seed)))
