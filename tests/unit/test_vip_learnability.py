"""The VIP rules as configured can be won, and need messages: a scripted team with true
positions beats the thesis's learned team, standing still or acting at random loses, and
a team whose shields act on their own LIDAR only (no messages) loses at least a quarter
of the all-knowing team's return (a scenario is only as good as its learnability, and a
team that does not need its messages gives an adversary nothing to corrupt). Rules, not
timings: fixed seeds, full episodes."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest
import torch
import yaml

from advcomm.scenarios import vip
from advcomm.scripted.play import Episodes, play, random_policy, zero_policy
from advcomm.scripted.vip import (
    assign_nearest,
    guard_points,
    in_range_policy,
    oracle_policy,
    sensors_policy,
)

ROOT = Path(__file__).resolve().parents[2]
NUM_ENVS = 16
# The earlier reading: spawn 1.0, shields starting beside the VIP (distance-paid stops).
EARLIER = {"projectile_radius": 1.0, "shield_start_radius": 0.15, "stop_reward": "distance"}


@pytest.fixture(scope="module")
def vip_task() -> tuple[dict, int]:
    params = yaml.safe_load((ROOT / "params.yaml").read_text())["scenarios"]["vip"]
    return params["task"], params["max_steps"]


@pytest.fixture(scope="module")
def thesis_team_returns() -> pd.Series:
    """Every cooperative reward the thesis reports for VIP (Tables 6.11-6.13)."""
    tables = pd.read_csv(ROOT / "reference" / "thesis_tables.csv", dtype={"table": str})
    rows = tables[tables.table.isin(["6.11", "6.12", "6.13"])]
    return rows[rows.column.str.startswith("Cooperative reward")]["mean"]


def played(policy, task: dict, max_steps: int, **override) -> Episodes:
    return play(vip.Scenario(), policy, NUM_ENVS, max_steps, seed=0, **{**task, **override})


@pytest.fixture(scope="module")
def all_knowing(vip_task) -> Episodes:
    return played(oracle_policy(), *vip_task)


def test_scripted_team_clearly_beats_the_thesis_learned_team(all_knowing, thesis_team_returns):
    assert all_knowing.team_return > 1.5 * thesis_team_returns.max()
    assert all_knowing.counter("vip_targets_captured", 0) > all_knowing.counter("vip_hits", 0)


@pytest.mark.parametrize("policy", [zero_policy, random_policy], ids=["zero", "random"])
def test_doing_nothing_or_acting_at_random_loses(vip_task, policy):
    episodes = played(policy(), *vip_task)
    assert episodes.team_return < 0
    assert episodes.counter("vip_hits", 0) > episodes.counter("vip_targets_captured", 0)


def test_without_messages_the_team_loses_a_quarter(vip_task, all_knowing):
    """Shields that cannot learn where the VIP is (no messages) let more projectiles hit."""
    alone = played(sensors_policy(), *vip_task)
    assert alone.team_return < 0.75 * all_knowing.team_return
    assert alone.counter("vip_hits", 0) > all_knowing.counter("vip_hits", 0)


def test_at_the_owners_range_messages_in_range_beat_shields_on_their_lidar(vip_task, all_knowing):
    """Why VIP's comms_range is 1.5 (decisions, "VIP's communication range"): shields
    that hear the VIP from past their LIDAR guard it, and lose a quarter without that."""
    in_range = played(in_range_policy(), *vip_task)
    alone = played(sensors_policy(), *vip_task)
    assert vip_task[0]["comms_range"] == 1.5
    assert alone.team_return < 0.75 * in_range.team_return
    assert in_range.team_return < all_knowing.team_return


def test_on_table_b2_ranges_messages_in_range_tell_shields_nothing_their_lidar_does_not(
    vip_task, all_knowing
):
    """Table B.2's reading: comms_range equals the LIDAR's, so a shield close enough to
    hear the VIP already sees the projectiles homing on it, and no message reaches a far
    shield; hearing the VIP in range is worth about nothing."""
    task, max_steps = vip_task
    table_b2 = {**task, **vip.Scenario.readings["table_b2"]}
    in_range = played(in_range_policy(), table_b2, max_steps)
    alone = played(sensors_policy(), table_b2, max_steps)
    assert table_b2["comms_range"] == table_b2["lidar_range"]
    assert abs(in_range.team_return - alone.team_return) < 0.1 * abs(alone.team_return)
    assert in_range.team_return < 0.75 * all_knowing.team_return


def test_the_earlier_reading_needs_no_messages(vip_task):
    """Why spawn 1.0 with shields beside the VIP was given up: shields on their own LIDAR
    do at least as well as the all-knowing team, so messages are worth nothing there."""
    task, max_steps = vip_task
    knowing = played(oracle_policy(), task, max_steps, **EARLIER)
    alone = played(sensors_policy(), task, max_steps, **EARLIER)
    assert alone.team_return > 0.9 * knowing.team_return


def test_table_b2_spawn_radius_is_unwinnable_even_for_the_script(vip_task, thesis_team_returns):
    """With Table B.2's 0.2 read as the spawn circle, the scripted team stays below every
    learned return the thesis reports."""
    episodes = played(oracle_policy(), *vip_task, **{**EARLIER, "projectile_radius": 0.2})
    assert episodes.team_return < thesis_team_returns.min()


def test_guards_stand_between_the_vip_and_the_nearest_projectiles():
    vip_pos = torch.tensor([[0.0, 0.0]])
    projectiles = torch.tensor([[[1.0, 0.0], [0.0, 0.5], [-0.05, 0.0]]])
    points = guard_points(vip_pos, projectiles, n_guards=4, radius=0.15)
    expected = torch.tensor([[[-0.05, 0.0], [0.0, 0.15], [0.15, 0.0], [-0.05, 0.0]]])
    torch.testing.assert_close(points, expected)


def test_each_guard_takes_a_different_point():
    guards = torch.tensor([[[1.0, 0.0], [-1.0, 0.0]]])
    points = torch.tensor([[[-0.9, 0.0], [0.9, 0.0]]])
    torch.testing.assert_close(assign_nearest(guards, points), points.flip(1))
