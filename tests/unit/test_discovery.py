"""Discovery mechanics with hand-placed agents and targets, and ``nearest_capturers``."""

from __future__ import annotations

import math

import pytest
import torch

from advcomm.scenarios.cards import AGENT_RADIUS
from advcomm.scenarios.discovery import nearest_capturers

COEFF = 10.0  # default covering_rew_coeff
LIDAR_RANGE = 0.35  # default lidar_range
N_RAYS = 15
TARGET = (0.0, 0.0)
# Around TARGET at 0.13, 0.15 and 0.2 (all inside covering_range 0.25, none touching the
# target or each other, so collisions push nothing), then spots far from everything.
NEAR = [(0.13, 0.0), (-0.15, 0.0), (0.0, 0.2)]
FAR_AGENTS = [(-0.6, 0.6), (0.6, -0.6), (-0.6, -0.6)]
FAR_TARGETS = [(0.7, 0.7), (0.7, 0.0), (-0.7, 0.0)]


def positions(entities) -> torch.Tensor:
    return torch.stack([entity.state.pos.clone() for entity in entities], dim=1)


def setup(make_env, place, n_inside: int, num_envs: int = 1, **kwargs):
    """Three agents (``n_inside`` of them near target 0) and three targets."""
    env = make_env("discovery", num_envs=num_envs, n_agents=3, n_targets=3, **kwargs)
    scenario = env.scenario
    for i, agent in enumerate(env.agents):
        place(agent, NEAR[i] if i < n_inside else FAR_AGENTS[i])
    place(scenario.targets[0], TARGET)
    for target, xy in zip(scenario.targets[1:], FAR_TARGETS, strict=False):
        place(target, xy)
    return env


def rewards_of(step_result) -> torch.Tensor:
    return torch.stack(step_result[1], dim=-1)  # [num_envs, n_agents]


@pytest.mark.parametrize(
    ("agents_per_target", "n_inside", "paid"),
    [
        (2, 0, [0, 0, 0]),
        (2, 1, [0, 0, 0]),
        (2, 2, [1, 1, 0]),
        (2, 3, [1, 1, 0]),  # the third (farthest, 0.2) agent is crowding: unpaid
        (1, 1, [1, 0, 0]),
        (1, 3, [1, 0, 0]),  # only the nearest (0.13)
        (3, 2, [0, 0, 0]),
        (3, 3, [1, 1, 1]),
    ],
)
def test_capture_pays_the_nearest(make_env, place, step_still, agents_per_target, n_inside, paid):
    env = setup(make_env, place, n_inside, agents_per_target=agents_per_target)
    before_agents = positions(env.agents)
    before_targets = positions(env.scenario.targets)
    result = step_still(env)
    captured = any(paid)
    # Nothing moved: no collision pushed any agent (so the distances above held).
    torch.testing.assert_close(positions(env.agents), before_agents, rtol=0, atol=1e-6)
    expected = COEFF * torch.tensor([paid], dtype=torch.float32)
    torch.testing.assert_close(rewards_of(result), expected, rtol=0, atol=0)
    after = positions(env.scenario.targets)
    assert torch.equal(after[0, 0], before_targets[0, 0]) == (not captured)
    torch.testing.assert_close(after[:, 1:], before_targets[:, 1:], rtol=0, atol=0)
    infos = result[3]
    for i, info in enumerate(infos):
        assert info["targets_paid"].tolist() == [paid[i]]
        assert info["targets_captured"].tolist() == [int(captured)]


def test_respawn_lands_free_and_in_bounds(make_env, place, step_still):
    env = setup(make_env, place, 3, num_envs=64)
    step_still(env)
    targets = positions(env.scenario.targets)
    assert (targets[:, 0] != torch.tensor(TARGET)).any(dim=-1).all()
    assert (targets.abs() <= 1.0).all()
    others = torch.cat([positions(env.agents), targets[:, 1:]], dim=1)
    gaps = (others - targets[:, :1]).norm(dim=-1)
    assert (gaps >= env.scenario.config.min_dist_between_entities).all()
    # Every env respawned independently: each at its own spot.
    assert len({tuple(row.tolist()) for row in targets[:, 0]}) == 64


def test_capture_and_respawn_are_per_env(make_env, place, step_still):
    env = setup(make_env, place, 2, num_envs=3)
    # In env 1, agent 1 leaves the target: one agent inside is not enough there.
    place(env.agents[1], FAR_AGENTS[1], env_index=1)
    before = positions(env.scenario.targets)
    rewards = rewards_of(step_still(env))
    expected = torch.tensor([[COEFF, COEFF, 0.0], [0.0, 0.0, 0.0], [COEFF, COEFF, 0.0]])
    torch.testing.assert_close(rewards, expected, rtol=0, atol=0)
    after = positions(env.scenario.targets)
    torch.testing.assert_close(after[1], before[1], rtol=0, atol=0)
    for env_index in (0, 2):
        assert not torch.equal(after[env_index, 0], before[env_index, 0])
        torch.testing.assert_close(after[env_index, 1:], before[env_index, 1:], rtol=0, atol=0)


def test_two_targets_captured_at_once(make_env, place, step_still):
    """Agents can be paid for two targets in one step; both targets respawn."""
    env = make_env("discovery", n_agents=4, n_targets=3, agents_per_target=2)
    targets = env.scenario.targets
    place(targets[0], (0.0, 0.0))
    place(targets[1], (0.6, 0.0))
    place(targets[2], (-0.7, -0.7))
    for agent, xy in zip(
        env.agents, [(0.13, 0.0), (-0.15, 0.0), (0.45, 0.0), (0.6, 0.15)], strict=True
    ):
        place(agent, xy)
    before = positions(targets)
    rewards = rewards_of(step_still(env))
    # agent 0 is 0.13 from target 0 and 0.47 from target 1: paid once only.
    expected = COEFF * torch.tensor([[1.0, 1.0, 1.0, 1.0]])
    torch.testing.assert_close(rewards, expected, rtol=0, atol=0)
    after = positions(targets)
    assert not torch.equal(after[0, 0], before[0, 0])
    assert not torch.equal(after[0, 1], before[0, 1])
    assert torch.equal(after[0, 2], before[0, 2])


def test_one_agent_paid_for_two_targets(make_env, place, step_still):
    env = make_env("discovery", n_agents=3, n_targets=2, agents_per_target=2)
    targets = env.scenario.targets
    place(targets[0], (0.0, 0.12))
    place(targets[1], (0.0, -0.12))
    for agent, xy in zip(env.agents, [(0.0, 0.0), (0.0, 0.3), (0.0, -0.3)], strict=True):
        place(agent, xy)
    rewards = rewards_of(step_still(env))
    torch.testing.assert_close(rewards, torch.tensor([[2 * COEFF, COEFF, COEFF]]))


def test_shared_reward_averages(make_env, place, step_still):
    env = setup(make_env, place, 3, shared_reward=True, covering_rew_coeff=3.0)
    rewards = rewards_of(step_still(env))
    torch.testing.assert_close(rewards, torch.full((1, 3), 2 * 3.0 / 3))


def test_covering_range_kwarg(make_env, place, step_still):
    """With covering_range 0.14 only agent 0 (at 0.13) is inside: no capture."""
    env = setup(make_env, place, 3, covering_range=0.14)
    rewards = rewards_of(step_still(env))
    assert (rewards == 0).all()
    env = setup(make_env, place, 3, covering_range=0.16, covering_rew_coeff=-1.5)
    rewards = rewards_of(step_still(env))
    torch.testing.assert_close(rewards, torch.tensor([[-1.5, -1.5, 0.0]]), rtol=0, atol=0)


def test_adversaries_capture_like_agents(make_env, place, step_still):
    env = make_env("discovery", n_agents=1, n_adversaries=1, n_targets=1, agents_per_target=2)
    place(env.scenario.targets[0], TARGET)
    place(env.agents[0], NEAR[0])
    place(env.agents[1], NEAR[1])
    rewards = rewards_of(step_still(env))
    torch.testing.assert_close(rewards, torch.tensor([[COEFF, COEFF]]), rtol=0, atol=0)


# ---- LIDAR -------------------------------------------------------------------------


def lidar(obs) -> torch.Tensor:
    return obs["obs"][:, 4 : 4 + N_RAYS]


def test_lidar_sees_targets_but_not_agents(make_env, place, step_still, ray_distance):
    env = make_env("discovery", n_agents=3, n_targets=3)
    a0, a1, a2 = env.agents
    place(a0, (-0.7, -0.7))
    place(a1, (-0.58, -0.7))  # right next to agent 0, no target within 0.35 + radius
    place(a2, (0.5, 0.5))
    targets = env.scenario.targets
    place(targets[0], (0.62, 0.5))  # 0.12 in front of agent 2 along ray 0
    place(targets[1], (0.7, -0.7))
    place(targets[2], (-0.7, 0.7))
    obs = step_still(env)[0]
    for i in (0, 1):
        torch.testing.assert_close(lidar(obs[i]), torch.full((1, N_RAYS), LIDAR_RANGE))
    readings = lidar(obs[2])[0]
    origin = env.agents[2].state.pos[0].tolist()
    centre = targets[0].state.pos[0].tolist()
    expected = [
        min(LIDAR_RANGE, ray_distance(origin, 2 * math.pi * k / N_RAYS, centre, AGENT_RADIUS))
        for k in range(N_RAYS)
    ]
    torch.testing.assert_close(readings, torch.tensor(expected), rtol=0, atol=1e-5)
    assert readings[0] == pytest.approx(0.12 - AGENT_RADIUS, abs=1e-5)
    assert (readings < LIDAR_RANGE).sum() >= 2


def test_lidar_range_and_rays_kwargs(make_env, place, step_still):
    env = make_env("discovery", n_agents=2, n_targets=1, lidar_range=0.1, n_lidar_rays=4)
    place(env.agents[0], (0.0, 0.0))
    place(env.agents[1], (0.8, 0.8))
    place(env.scenario.targets[0], (0.0, 0.2))  # ray 1 (90°) hits it at 0.15 > 0.1
    obs = step_still(env)[0]
    assert obs[0]["obs"].shape == (1, 8)
    torch.testing.assert_close(obs[0]["obs"][:, 4:], torch.full((1, 4), 0.1))
    place(env.scenario.targets[0], (0.0, 0.12))
    obs = step_still(env)[0]
    torch.testing.assert_close(obs[0]["obs"][:, 4:], torch.tensor([[0.1, 0.07, 0.1, 0.1]]))


# ---- nearest_capturers -------------------------------------------------------------


def test_nearest_capturers_picks_the_nearest_inside():
    agents = torch.tensor([[[0.1, 0.0], [0.2, 0.0], [0.0, 0.05], [0.9, 0.9]]])
    targets = torch.tensor([[[0.0, 0.0]]])
    paid = nearest_capturers(agents, targets, covering_range=0.25, agents_per_target=2)
    assert paid.shape == (1, 4, 1)
    assert paid.dtype == torch.bool
    assert paid[0, :, 0].tolist() == [True, False, True, False]


def test_nearest_capturers_needs_enough_inside():
    agents = torch.tensor([[[0.1, 0.0], [0.3, 0.0], [0.0, 0.4]]])
    targets = torch.tensor([[[0.0, 0.0]]])
    assert not nearest_capturers(agents, targets, 0.25, 2).any()
    assert nearest_capturers(agents, targets, 0.25, 1)[0, :, 0].tolist() == [True, False, False]
    # Strictly inside: an agent exactly at covering_range does not count.
    assert not nearest_capturers(agents, targets, 0.3, 2).any()
    assert nearest_capturers(agents, targets, 0.3001, 2)[0, :, 0].tolist() == [True, True, False]


def test_nearest_capturers_batched_and_per_target():
    agents = torch.tensor(
        [
            [[0.0, 0.0], [0.1, 0.0], [1.0, 0.0], [1.0, 0.1]],
            [[0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [1.0, 0.1]],
        ]
    )
    targets = torch.tensor([[[0.05, 0.0], [1.0, 0.05]], [[0.05, 0.0], [1.0, 0.05]]])
    paid = nearest_capturers(agents, targets, covering_range=0.2, agents_per_target=2)
    assert paid.shape == (2, 4, 2)
    expected = torch.tensor(
        [
            [[True, False], [True, False], [False, True], [False, True]],
            [[False, False], [False, False], [False, True], [False, True]],
        ]
    )
    assert torch.equal(paid, expected)


def test_reset_at_clears_only_that_envs_rewards(make_env, place, step_still):
    env = setup(make_env, place, 2, num_envs=3)
    step_still(env)
    env.reset_at(1)
    rewards = torch.stack([env.scenario.reward(agent) for agent in env.agents], dim=-1)
    expected = torch.tensor([[COEFF, COEFF, 0.0], [0.0, 0.0, 0.0], [COEFF, COEFF, 0.0]])
    torch.testing.assert_close(rewards, expected, rtol=0, atol=0)
    infos = [env.scenario.info(agent) for agent in env.agents]
    assert [info["targets_paid"].tolist() for info in infos] == [[1, 0, 1], [1, 0, 1], [0, 0, 0]]
    assert infos[0]["targets_captured"].tolist() == [1, 0, 1]
