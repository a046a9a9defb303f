"""Resuming picks the newest readable checkpoint and never unpickles arbitrary objects."""

from __future__ import annotations

import collections
import shutil
from pathlib import Path

import pytest
import torch

import advcomm
from advcomm.training import stage
from advcomm.training.experiment import latest_checkpoint
from advcomm.validation import InputFileError


def save(folder, frames: int, payload) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    torch.save(payload, folder / f"checkpoint_{frames}.pt")


def state(frames: int) -> collections.OrderedDict:
    """What BenchMARL saves: nested ordered dicts of numbers and tensors."""
    return collections.OrderedDict(
        state=collections.OrderedDict(total_frames=frames, mean_return=1.5),
        loss_agents=collections.OrderedDict(weight=torch.ones(3)),
    )


def test_newest_readable_checkpoint_wins_over_a_truncated_one(tmp_path):
    folder = tmp_path / "run" / "checkpoints"
    save(folder, 10, state(10))
    save(folder, 20, state(20))
    newest = folder / "checkpoint_20.pt"
    newest.write_bytes(newest.read_bytes()[:100])
    assert latest_checkpoint(tmp_path) == folder / "checkpoint_10.pt"


class Payload:
    """Stands for anything that would run code while unpickled."""


def test_a_checkpoint_holding_objects_is_refused_with_one_line(tmp_path):
    folder = tmp_path / "run" / "checkpoints"
    save(folder, 10, {"state": Payload()})
    with pytest.raises(InputFileError) as err:
        latest_checkpoint(tmp_path)
    message = str(err.value)
    assert "checkpoint_10.pt: checkpoint holds objects other than tensors" in message
    assert "\n" not in message


def test_no_checkpoint(tmp_path):
    assert latest_checkpoint(tmp_path) is None


def test_saved_values_are_moved_to_the_cpu():
    from advcomm.devices import on_cpu

    nested = {"a": [torch.ones(2, requires_grad=True), (torch.zeros(1), 3)], "b": "text"}
    moved = on_cpu(nested)
    assert moved["b"] == "text" and moved["a"][1][1] == 3
    assert isinstance(moved["a"][1], tuple)
    assert all(
        t.device.type == "cpu" and not t.requires_grad for t in (moved["a"][0], moved["a"][1][0])
    )


def test_a_code_change_keys_a_fresh_checkpoint_folder(tmp_path, monkeypatch):
    """A checkpoint is resumed only by the code that wrote it: editing any source file
    changes the fingerprint, so the same settings get a new folder and the old is removed."""
    package = tmp_path / "advcomm"
    shutil.copytree(Path(advcomm.__file__).parent, package)
    monkeypatch.setattr(advcomm, "__file__", str(package / "__init__.py"))
    settings = {"lr": 0.1, "source_sha256": stage.source_fingerprint()}
    before = stage.checkpoint_dir(tmp_path / "checkpoints", settings)
    before.mkdir(parents=True)
    assert stage.checkpoint_dir(tmp_path / "checkpoints", dict(settings)) == before

    graph = package / "comms" / "graph.py"
    graph.write_text(graph.read_text() + "\n# an edit\n")
    edited = {**settings, "source_sha256": stage.source_fingerprint()}
    after = stage.checkpoint_dir(tmp_path / "checkpoints", edited)
    assert after != before and not before.exists()
