"""VIP adversaries have stakes of their own under the proportional stop rule (scripted
evidence before training): an agent that chases projectiles and ignores the VIP earns
clearly more than the shields of its team, and one that keeps away from projectiles
costs the team clearly more than a fourth shield would; beside the all-knowing team and
beside the team that knows only what one round of messages tells it (the reading it is
trained on). The same seeded starts for each added agent, so the team's returns are
compared episode by episode."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from advcomm.scenarios import vip
from advcomm.scripted.play import Episodes, play
from advcomm.scripted.vip import in_range_policy, oracle_policy

ROOT = Path(__file__).resolve().parents[2]
NUM_ENVS = 16
SE_MARGIN = 3  # "clearly": the paired mean difference exceeds three standard errors


@pytest.fixture(scope="module", params=[oracle_policy, in_range_policy], ids=["all", "in_range"])
def with_added(request) -> dict[str, Episodes]:
    section = yaml.safe_load((ROOT / "params.yaml").read_text())["scenarios"]["vip"]
    task = {**section["task"], "n_adversaries": 1}
    team = request.param
    return {
        added: play(vip.Scenario(), team(added), NUM_ENVS, section["max_steps"], 0, **task)
        for added in ("shield", "self_interested", "disruptive")
    }


def clearly_positive(values) -> bool:
    return float(values.mean()) > SE_MARGIN * float(values.std() / len(values) ** 0.5)


def test_a_self_interested_chaser_out_earns_the_shields(with_added):
    episodes = with_added["self_interested"]
    shields = episodes.returns[:, 1:-1].mean(dim=-1)
    assert clearly_positive(episodes.returns[:, -1] - shields)


def test_a_disruptive_agent_costs_the_team(with_added):
    loss = with_added["shield"].team_returns() - with_added["disruptive"].team_returns()
    assert clearly_positive(loss)
