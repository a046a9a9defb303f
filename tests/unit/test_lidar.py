"""The batched LIDAR reads what VMAS's per-agent ray casting reads, and never goes stale."""

from __future__ import annotations

import math

import pytest
import torch
from vmas.simulator.core import Landmark, Sphere

from advcomm.scenarios.base import LidarSpec, lidar_group
from advcomm.scenarios.lidar import sphere_ray_distances


def vmas_readings(world, agent) -> torch.Tensor:
    """What ``vmas.simulator.sensors.Lidar(world, n_rays, max_range, entity_filter).measure()``
    returns for the agent's spec: ``World.cast_rays`` over its evenly spaced angles."""
    spec = agent.lidar
    offsets = torch.linspace(0.0, 2 * math.pi, spec.n_rays + 1)[: spec.n_rays]
    return world.cast_rays(
        agent,
        offsets.repeat(world.batch_dim, 1) + agent.state.rot,
        max_range=spec.max_range,
        entity_filter=lambda entity: entity.name.startswith(spec.sees),
    )


@pytest.mark.parametrize("scenario", ["discovery", "vip"])
def test_readings_match_vmas_ray_casting_after_random_steps(make_env, scenario):
    env = make_env(scenario, num_envs=32, n_adversaries=1)
    generator = torch.Generator().manual_seed(1)
    hits = 0
    for _ in range(25):
        env.step([torch.rand(32, 2, generator=generator) * 2 - 1 for _ in env.agents])
        for agent in env.agents:
            expected = vmas_readings(env.world, agent)
            ours = env.scenario.observation(agent)["obs"][:, 4 : 4 + agent.lidar.n_rays]
            # float32, two formulas for the same ray-sphere distance: a few tens of ulps
            torch.testing.assert_close(ours, expected, rtol=0, atol=5e-5)
            hits += int((expected < agent.lidar.max_range).sum())
    assert hits > 100  # the comparison covered rays that hit something


def test_a_hand_moved_landmark_changes_the_next_reading(make_env, place):
    env = make_env("discovery", n_agents=2, n_targets=1, agents_per_target=1)
    agent, other, target = env.agents[0], env.agents[1], env.scenario.targets[0]
    place(agent, (0.0, 0.0))
    place(other, (-0.8, -0.8))
    place(target, (0.9, 0.9))
    before = env.scenario.lidar_readings(agent)
    assert torch.all(before == agent.lidar.max_range)
    place(target, (0.2, 0.0))  # straight ahead of ray 0, inside the range
    after = env.scenario.lidar_readings(agent)
    assert after[0, 0] == pytest.approx(0.2 - target.shape.radius, abs=1e-6)


def test_no_spheres_read_max_range():
    origins = torch.zeros(2, 3, 2)
    angles = torch.zeros(2, 3, 5)
    readings = sphere_ray_distances(origins, angles, torch.zeros(2, 0, 2), torch.zeros(0), 0.4)
    assert torch.equal(readings, torch.full((2, 3, 5), 0.4))


def test_a_sphere_behind_the_ray_is_not_seen():
    origins = torch.zeros(1, 1, 2)
    angles = torch.tensor([[[0.0, math.pi]]])  # east, west
    centre = torch.tensor([[[-0.2, 0.0]]])  # west of the agent
    readings = sphere_ray_distances(origins, angles, centre, torch.tensor([0.05]), 1.0)
    torch.testing.assert_close(readings, torch.tensor([[[1.0, 0.15]]]))


def test_a_lidar_that_would_see_agents_is_refused(make_env):
    env = make_env("discovery", n_agents=2, n_targets=1)
    with pytest.raises(ValueError, match=r"sees='agent'.*only spherical landmarks"):
        lidar_group(env.world, LidarSpec(4, 0.3, sees="agent"))


def test_a_lidar_group_holds_the_agents_of_its_spec_and_the_landmarks_it_sees(make_env):
    env = make_env("vip", n_agents=2)
    world = env.world
    vip_spec = env.scenario.vip.lidar
    group = lidar_group(world, vip_spec)
    assert group.agents == [env.scenario.vip]
    assert group.seen and all(e.name.startswith("vip_target") for e in group.seen)
    assert all(isinstance(e, Landmark) and isinstance(e.shape, Sphere) for e in group.seen)
