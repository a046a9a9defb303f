"""Checks every advcomm scenario must pass, for 0, 1 and 3 adversaries."""

from __future__ import annotations

import pytest
import torch
from vmas.simulator.utils import Color

SCENARIOS = ("discovery", "vip")
ADVERSARIES = (0, 1, 3)
DEFAULT_AGENTS = {"discovery": 5, "vip": 3}
N_RAYS = 15  # both scenarios' default LIDAR size

pytestmark = pytest.mark.parametrize("n_adversaries", ADVERSARIES)


@pytest.fixture(params=SCENARIOS)
def scenario(request) -> str:
    return request.param


def expected_roles(scenario: str, n_adversaries: int) -> tuple[str, ...]:
    team = ("cooperative",) * DEFAULT_AGENTS[scenario]
    if scenario == "vip":
        team = ("vip", *("regular",) * DEFAULT_AGENTS[scenario])
    return (*team, *("adversary",) * n_adversaries)


def all_positions(env) -> torch.Tensor:
    """Positions of every entity (agents, then landmarks): [num_envs, n_entities, 2]."""
    entities = env.world.agents + env.world.landmarks
    return torch.stack([entity.state.pos.clone() for entity in entities], dim=1)


def agent_velocities(env) -> torch.Tensor:
    return torch.stack([agent.state.vel.clone() for agent in env.world.agents], dim=1)


def seeded_actions(env, generator: torch.Generator) -> list[torch.Tensor]:
    return [
        torch.rand(env.num_envs, env.get_agent_action_size(agent), generator=generator) * 2 - 1
        for agent in env.agents
    ]


def test_agents_roles_and_colours(make_env, scenario, n_adversaries):
    env = make_env(scenario, n_adversaries=n_adversaries)
    roles = expected_roles(scenario, n_adversaries)
    assert env.n_agents == len(roles)
    assert env.scenario.roles == roles
    assert [agent.role for agent in env.agents] == list(roles)
    assert [agent.index for agent in env.agents] == list(range(len(roles)))
    adversaries = [agent for agent in env.agents if agent.role == "adversary"]
    assert [agent.name for agent in adversaries] == [f"adversary_{i}" for i in range(n_adversaries)]
    assert all(agent is env.agents[-n_adversaries + i] for i, agent in enumerate(adversaries))
    for agent in env.agents:
        is_red = tuple(agent.color) == Color.RED.value
        assert is_red == (agent.role == "adversary"), agent.name


@pytest.mark.parametrize("num_envs", [1, 6])
def test_observation_dict_shapes(make_env, scenario, n_adversaries, num_envs):
    env = make_env(scenario, num_envs=num_envs, n_adversaries=n_adversaries)
    for stage in ("reset", "step"):
        if stage == "reset":
            obs_list = env.reset()
        else:
            obs_list, rewards, dones, _ = env.step(env.get_random_actions())
        assert len(obs_list) == env.n_agents
        for agent, obs in zip(env.agents, obs_list, strict=True):
            assert isinstance(obs, dict)
            assert set(obs) == {"obs", "pos", "vel"}
            assert obs["obs"].shape == (num_envs, 4 + N_RAYS)
            assert obs["pos"].shape == (num_envs, 2)
            assert obs["vel"].shape == (num_envs, 2)
            torch.testing.assert_close(obs["pos"], agent.state.pos, rtol=0, atol=0)
            torch.testing.assert_close(obs["vel"], agent.state.vel, rtol=0, atol=0)
            torch.testing.assert_close(obs["obs"][:, :2], obs["pos"], rtol=0, atol=0)
            torch.testing.assert_close(obs["obs"][:, 2:4], obs["vel"], rtol=0, atol=0)
    assert len(rewards) == env.n_agents
    for reward in rewards:
        assert reward.shape == (num_envs,)
        assert reward.dtype == torch.float32
    assert dones.shape == (num_envs,)


def test_random_steps(make_env, scenario, n_adversaries):
    env = make_env(scenario, num_envs=4, seed=3, n_adversaries=n_adversaries)
    env.reset()
    start = all_positions(env)
    for _ in range(15):
        obs, rewards, dones, infos = env.step(env.get_random_actions())
        assert not dones.any()
        for o, r, info in zip(obs, rewards, infos, strict=True):
            assert torch.isfinite(o["obs"]).all()
            assert torch.isfinite(r).all()
            assert all(value.shape[0] == 4 for value in info.values())
        agents = torch.stack([agent.state.pos for agent in env.agents], dim=1)
        assert (agents.abs() <= 1.0 + 1e-6).all()
        for agent, o in zip(env.agents, obs, strict=True):
            max_range = agent.lidar.max_range
            assert (o["obs"][:, 4:] <= max_range + 1e-6).all()
    moved = (all_positions(env) - start)[:, : env.n_agents].norm(dim=-1)
    assert (moved > 0).all()


def test_reset_at_resets_only_that_env(make_env, scenario, n_adversaries):
    env = make_env(scenario, num_envs=3, seed=1, n_adversaries=n_adversaries)
    for _ in range(5):
        env.step(env.get_random_actions())
    positions, velocities = all_positions(env), agent_velocities(env)
    assert (velocities.norm(dim=-1) > 0).all()
    obs = env.reset_at(1)
    after_pos, after_vel = all_positions(env), agent_velocities(env)
    for kept in (0, 2):
        torch.testing.assert_close(after_pos[kept], positions[kept], rtol=0, atol=0)
        torch.testing.assert_close(after_vel[kept], velocities[kept], rtol=0, atol=0)
    assert ((after_pos[1] - positions[1]).norm(dim=-1) > 0).all()
    assert (after_vel[1] == 0).all()
    assert (env.scenario._rewards[1] == 0).all()
    for agent, o in zip(env.agents, obs, strict=True):
        torch.testing.assert_close(o["pos"], agent.state.pos)


def rollout(make_env, scenario: str, n_adversaries: int, seed: int, steps: int = 20):
    env = make_env(scenario, num_envs=4, seed=seed, n_adversaries=n_adversaries)
    generator = torch.Generator().manual_seed(1234)
    positions, rewards = [all_positions(env)], []
    for _ in range(steps):
        _, reward, _, _ = env.step(seeded_actions(env, generator))
        positions.append(all_positions(env))
        rewards.append(torch.stack(reward, dim=-1))
    return torch.stack(positions), torch.stack(rewards)


def test_same_seed_same_trajectory(make_env, scenario, n_adversaries):
    pos_a, rew_a = rollout(make_env, scenario, n_adversaries, seed=11)
    pos_b, rew_b = rollout(make_env, scenario, n_adversaries, seed=11)
    torch.testing.assert_close(pos_a, pos_b, rtol=0, atol=0)
    torch.testing.assert_close(rew_a, rew_b, rtol=0, atol=0)
    pos_c, _ = rollout(make_env, scenario, n_adversaries, seed=12, steps=1)
    assert not torch.equal(pos_a[:2], pos_c)
