"""Which torch device a stage runs on, decided without importing torch until asked."""

from __future__ import annotations

from typing import Any


def resolve_device(device: str) -> str:
    """``auto`` picks CUDA when present, so the same params run on a laptop or a GPU box."""
    if device == "auto":
        import torch  # only here: table and report stages never need torch otherwise

        return "cuda" if torch.cuda.is_available() else "cpu"
    return device


def on_cpu(value: Any) -> Any:
    """``value`` with every tensor inside (nested dicts, lists, tuples) moved to the CPU:
    what a stage saves must load on a machine without the GPU that made it."""
    import torch

    if isinstance(value, torch.Tensor):
        return value.detach().cpu()
    if isinstance(value, dict):
        return {key: on_cpu(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return type(value)(on_cpu(item) for item in value)
    return value
