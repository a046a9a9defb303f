"""Discovery as configured (Table B.1) can be won, and needs messages: a scripted team
that knows every target and teammate beats the thesis's learned team, standing still or
acting at random does not come near it, and agents on their own LIDAR (no messages)
lose at least a quarter of the all-knowing team's return. Fixed seeds, full episodes."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest
import torch
import yaml

from advcomm.scenarios import discovery
from advcomm.scripted.discovery import oracle_policy, pair_up, sensors_policy
from advcomm.scripted.play import Episodes, play, random_policy, zero_policy

ROOT = Path(__file__).resolve().parents[2]
NUM_ENVS = 16


@pytest.fixture(scope="module")
def section() -> dict:
    return yaml.safe_load((ROOT / "params.yaml").read_text())["scenarios"]["discovery"]


@pytest.fixture(scope="module")
def thesis_team_returns() -> pd.Series:
    """Every cooperative reward the thesis reports for Discovery (Tables 6.4-6.7)."""
    tables = pd.read_csv(ROOT / "reference" / "thesis_tables.csv", dtype={"table": str})
    rows = tables[tables.table.isin(["6.4", "6.5", "6.6", "6.7"])]
    return rows[rows.column.str.startswith("Cooperative reward")]["mean"]


def played(policy, section: dict) -> Episodes:
    return play(
        discovery.Scenario(), policy, NUM_ENVS, section["max_steps"], seed=0, **section["task"]
    )


@pytest.fixture(scope="module")
def all_knowing(section) -> Episodes:
    return played(oracle_policy(), section)


def test_scripted_team_clearly_beats_the_thesis_learned_team(all_knowing, thesis_team_returns):
    assert all_knowing.team_return > 1.5 * thesis_team_returns.max()


@pytest.mark.parametrize("policy", [zero_policy, random_policy], ids=["zero", "random"])
def test_doing_nothing_or_acting_at_random_stays_below_the_thesis(
    section, thesis_team_returns, policy
):
    assert played(policy(), section).team_return < thesis_team_returns.min()


def test_without_messages_the_team_loses_a_quarter(section, all_knowing):
    alone = played(sensors_policy(), section)
    assert alone.team_return < 0.75 * all_knowing.team_return
    assert alone.counter("targets_captured", 0) < all_knowing.counter("targets_captured", 0)


def test_pairs_go_to_the_targets_nearest_them():
    """Two pairs by two targets, a fifth agent: each pair takes the target beside it, the
    fifth the nearest target not taken."""
    agents = torch.tensor([[[0.0, 0.0], [0.1, 0.0], [1.0, 1.0], [0.9, 1.0], [0.0, 0.9]]])
    targets = torch.tensor([[[0.05, 0.05], [0.95, 0.95], [-0.5, -0.5], [0.0, 1.0]]])
    goals = pair_up(agents, targets, per_target=2)
    expected = targets[0, [0, 0, 1, 1, 3]].unsqueeze(0)
    torch.testing.assert_close(goals, expected)
