"""Per-iteration reward curves: CSV for the learning stage, metrics for MLflow.

Returns are computed from the *task* reward (before an agent type's rewrite), per role;
the adversary's rewritten (training) return is recorded beside it.
"""

from __future__ import annotations

import csv
from collections.abc import Callable, Sequence
from pathlib import Path

import torch
from benchmarl.experiment.callback import Callback
from tensordict import TensorDictBase

from advcomm import keys

ADVERSARY = "adversary"
COLUMNS = (
    "iteration",
    "frames",
    "cooperative_return",
    "adversary_task_return",
    "adversary_train_return",
)


def episode_returns(batch: TensorDictBase, key: tuple) -> torch.Tensor:
    """Mean over envs of each agent's summed reward in the batch, [n_agents].

    One iteration collects exactly one full episode per env, so a sum over the time
    dimension is an episode return.
    """
    reward = batch.get(("next", *key))  # [envs, steps, agents, 1]
    return reward.sum(dim=1).mean(dim=0).squeeze(-1)


def curve_row(batch: TensorDictBase, roles: Sequence[str], iteration: int) -> dict[str, float]:
    task = episode_returns(batch, keys.TASK_REWARD)
    train = episode_returns(batch, keys.REWARD)
    cooperative = torch.tensor([role != ADVERSARY for role in roles])
    row = {
        "iteration": iteration,
        "frames": batch.numel(),
        "cooperative_return": float(task[cooperative].mean()),
        "adversary_task_return": float("nan"),
        "adversary_train_return": float("nan"),
    }
    if not cooperative.all():
        row["adversary_task_return"] = float(task[~cooperative].mean())
        row["adversary_train_return"] = float(train[~cooperative].mean())
    return row


def truncate_curve(path: Path, iterations: int) -> None:
    """Keep the rows of the first ``iterations`` iterations (those a checkpoint covers)."""
    if not path.is_file():
        return
    with path.open() as f:
        rows = [r for r in csv.DictReader(f) if int(r["iteration"]) <= iterations]
    write_rows(path, rows, mode="w")


def write_rows(path: Path, rows: list[dict], mode: str = "a") -> None:
    new = mode == "w" or not path.is_file()
    with path.open(mode, newline="") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS)
        if new:
            writer.writeheader()
        writer.writerows(rows)


class CurveCallback(Callback):
    """Appends one row per iteration to the curve CSV and hands it to ``on_row``."""

    def __init__(
        self, path: Path, roles: Sequence[str], on_row: Callable[[dict], None] | None = None
    ):
        super().__init__()
        self.path = path
        self.roles = tuple(roles)
        self.on_row = on_row

    def on_batch_collected(self, batch: TensorDictBase) -> None:
        row = curve_row(batch, self.roles, self.experiment.n_iters_performed + 1)
        write_rows(self.path, [row])
        if self.on_row is not None:
            self.on_row(row)

    def __getstate__(self) -> dict:
        # BenchMARL pickles callbacks into its config.pkl; the experiment and the
        # MLflow hook are live objects that must not go with them.
        return {**self.__dict__, "experiment": None, "on_row": None}
