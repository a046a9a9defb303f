"""Shared helpers for the scenario tests (build VMAS envs, hand-place entities, step still)
and how `make test` shares the suite among its workers."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import pytest
import torch
import vmas
from vmas.simulator.core import Entity

from advcomm.scenarios import discovery, vip

SCENARIO_MODULES = {"discovery": discovery, "vip": vip}
ROOT = Path(__file__).resolve().parents[1]


# The end-to-end files, each a DAG run, longest first (the smoke DAG took 738 s on the
# 2-core machine on 2026-12-21 and 1620 s on 2026-12-22, when it ran at half speed).
DAG_FILES = (
    "tests/e2e/test_smoke_pipeline.py",
    "tests/e2e/test_extension_on_cluster.py",
)


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Hand `make test`'s workers the longest work first (``--dist loadfile
    --no-loadscope-reorder``: files in this order, each file's tests on one worker so its
    module fixtures run once). On two workers the smoke DAG then runs on one while the
    extension-on-a-cluster DAG runs on the other, and the short files fill in behind
    them; in collection order one worker could run both DAGs and the other wait."""
    missing = [path for path in DAG_FILES if not (ROOT / path).is_file()]
    if missing:  # a renamed DAG file would silently fall back to collection order
        raise pytest.UsageError(f"tests/conftest.py: DAG_FILES names no file {missing}")
    rank = {path: i for i, path in enumerate(DAG_FILES)}
    items.sort(key=lambda item: rank.get(item.nodeid.split("::")[0], len(DAG_FILES)))


# The scenarios' tensors are tiny: with more than one intra-op thread, OpenMP hand-offs
# make a single reduction cost milliseconds instead of microseconds (VMAS's LIDAR).
torch.set_num_threads(1)


def _make_env(name: str, num_envs: int = 1, seed: int = 0, **kwargs):
    return vmas.make_env(
        scenario=SCENARIO_MODULES[name].Scenario(), num_envs=num_envs, seed=seed, **kwargs
    )


def _place(entity: Entity, xy: Sequence[float], env_index: int | None = None) -> None:
    """Put ``entity`` at ``xy`` (every env, or one) and stop it."""
    pos = torch.tensor(xy, dtype=torch.float32)
    vel = torch.zeros(2)
    if env_index is None:
        pos = pos.repeat(entity.batch_dim, 1)
        vel = vel.repeat(entity.batch_dim, 1)
    entity.set_pos(pos, batch_index=env_index)
    if entity.movable:
        entity.set_vel(vel, batch_index=env_index)


def _zero_actions(env) -> list[torch.Tensor]:
    return [torch.zeros(env.num_envs, env.get_agent_action_size(agent)) for agent in env.agents]


def _step_still(env):
    """One step with every agent's action zero: returns obs, rewards, dones, infos."""
    return env.step(_zero_actions(env))


def _ray_distance(
    origin: Sequence[float], angle: float, centre: Sequence[float], radius: float
) -> float:
    """Distance along the ray from ``origin`` at ``angle`` to a sphere (inf on a miss)."""
    dx, dy = centre[0] - origin[0], centre[1] - origin[1]
    ux, uy = math.cos(angle), math.sin(angle)
    along = dx * ux + dy * uy
    perp_sq = dx * dx + dy * dy - along * along
    if along <= 0 or perp_sq > radius * radius:
        return math.inf
    return along - math.sqrt(radius * radius - perp_sq)


@pytest.fixture
def make_env() -> Callable:
    """``make_env(name, num_envs=1, seed=0, **kwargs)``: a reset VMAS env of a scenario."""
    return _make_env


@pytest.fixture
def place() -> Callable:
    """``place(entity, (x, y), env_index=None)``: set a position and zero the velocity."""
    return _place


@pytest.fixture
def step_still() -> Callable:
    """``step_still(env)``: one step with zero actions for every agent."""
    return _step_still


@pytest.fixture
def ray_distance() -> Callable:
    """``ray_distance(origin, angle, centre, radius)``: exact LIDAR reading on a sphere."""
    return _ray_distance


def _message_log(messages, roles, adjacency=None, positions=None):
    """A valid MessageLog around hand-made messages [E, T, A, D] (zero rewards)."""
    from advcomm.messages import MessageLog

    shape = messages.shape[:3]
    n = shape[-1]
    if adjacency is None:
        adjacency = np.broadcast_to(~np.eye(n, dtype=bool), (*shape, n)).copy()
    return MessageLog(
        messages=messages.astype(np.float32),
        positions=np.zeros((*shape, 2), np.float32) if positions is None else positions,
        adjacency=adjacency,
        roles=tuple(roles),
        task_rewards=np.zeros(shape, dtype=np.float32),
        train_rewards=np.zeros(shape, dtype=np.float32),
        metadata={
            "scenario": "discovery",
            "policy": "synthetic",
            "seed": 0,
            "params_hash": "synthetic",
            "agent_type": roles[-1],
        },
    )


@pytest.fixture(scope="session")
def message_log() -> Callable:
    return _message_log
