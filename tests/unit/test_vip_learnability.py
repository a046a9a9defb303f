"""The VIP rules as configured can be won: a scripted team with true positions beats the
thesis's learned team, while standing still or acting at random loses (issue: a scenario
is only as good as its learnability). Rules, not timings: fixed seeds, full episodes."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest
import torch
import yaml

from advcomm.scripted import (
    assign_nearest,
    guard_points,
    oracle_policy,
    play,
    random_policy,
    zero_policy,
)

ROOT = Path(__file__).resolve().parents[2]
NUM_ENVS = 8


@pytest.fixture(scope="module")
def vip_task() -> tuple[dict, int]:
    params = yaml.safe_load((ROOT / "params.yaml").read_text())["scenarios"]["vip"]
    return params["task"], params["max_steps"]


@pytest.fixture(scope="module")
def thesis_team_returns() -> pd.Series:
    """Every cooperative reward the thesis reports for VIP (Tables 6.11-6.13)."""
    tables = pd.read_csv(ROOT / "reference" / "thesis_tables.csv", dtype={"table": str})
    vip = tables[tables.table.isin(["6.11", "6.12", "6.13"])]
    return vip[vip.column.str.startswith("Cooperative reward")]["mean"]


def test_scripted_team_clearly_beats_the_thesis_learned_team(vip_task, thesis_team_returns):
    task, max_steps = vip_task
    events = play(oracle_policy(), NUM_ENVS, max_steps, seed=0, **task)
    assert events.team_return > 1.5 * thesis_team_returns.max()
    assert events.captures > events.hits


@pytest.mark.parametrize("policy", [zero_policy, random_policy], ids=["zero", "random"])
def test_doing_nothing_or_acting_at_random_loses(vip_task, policy):
    task, max_steps = vip_task
    events = play(policy, NUM_ENVS, max_steps, seed=0, **task)
    assert events.team_return < 0
    assert events.hits > events.captures


def test_table_b2_spawn_radius_is_unwinnable_even_for_the_script(vip_task, thesis_team_returns):
    """The evidence behind the spawn-radius decision: with Table B.2's 0.2 read as the
    spawn circle, the scripted team stays below every learned return the thesis reports."""
    task, max_steps = vip_task
    events = play(
        oracle_policy(), NUM_ENVS, max_steps, seed=0, **{**task, "projectile_radius": 0.2}
    )
    assert events.team_return < thesis_team_returns.min()


def test_guards_stand_between_the_vip_and_the_nearest_projectiles():
    vip = torch.tensor([[0.0, 0.0]])
    projectiles = torch.tensor([[[1.0, 0.0], [0.0, 0.5], [-0.05, 0.0]]])
    points = guard_points(vip, projectiles, n_guards=4, radius=0.15)
    expected = torch.tensor([[[-0.05, 0.0], [0.0, 0.15], [0.15, 0.0], [-0.05, 0.0]]])
    torch.testing.assert_close(points, expected)


def test_each_guard_takes_a_different_point():
    guards = torch.tensor([[[1.0, 0.0], [-1.0, 0.0]]])
    points = torch.tensor([[[-0.9, 0.0], [0.9, 0.0]]])
    torch.testing.assert_close(assign_nearest(guards, points), points.flip(1))
