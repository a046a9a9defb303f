"""Which torch device a stage runs on, decided without importing torch until asked."""

from __future__ import annotations


def resolve_device(device: str) -> str:
    """``auto`` picks CUDA when present, so the same params run on a laptop or a GPU box."""
    if device == "auto":
        import torch  # only here: table and report stages never need torch otherwise

        return "cuda" if torch.cuda.is_available() else "cpu"
    return device
