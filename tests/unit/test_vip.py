"""VIP mechanics with hand-placed agents, projectiles and VIP targets, and ``home_on``."""

from __future__ import annotations

import math

import pytest
import torch

from advcomm.scenarios.cards import AGENT_RADIUS, CONTACT_MARGIN
from advcomm.scenarios.vip import home_on

DT = 0.1  # VMAS World default, which the scenario keeps
PROJECTILE_SIZE = 0.03  # default projectile_size
PROJECTILE_REACH = AGENT_RADIUS + PROJECTILE_SIZE + CONTACT_MARGIN  # 0.09
TARGET_REACH = AGENT_RADIUS + 0.05 + CONTACT_MARGIN  # 0.11 with the default vip_target_size
FAR = [(-0.6, 0.6), (0.6, -0.6), (-0.6, -0.6), (0.6, 0.6)]
SPAWN = 0.3  # default projectile_radius: the spawn circle around the VIP
MAX_REWARD = 10.0  # default projectile_max_reward


def build(
    make_env,
    place,
    vip=(0.0, 0.0),
    agents=(),
    adversaries=(),
    projectiles=(),
    targets=(),
    num_envs=1,
    **kwargs,
):
    """A VIP env with exactly the listed entities, each placed and at rest."""
    env = make_env(
        "vip",
        num_envs=num_envs,
        n_agents=len(agents),
        n_adversaries=len(adversaries),
        n_projectiles=len(projectiles),
        n_vip_targets=len(targets),
        **kwargs,
    )
    scenario = env.scenario
    assert env.world.dt == DT
    for entity, xy in zip(env.agents, [vip, *agents, *adversaries], strict=True):
        place(entity, xy)
    for entity, xy in zip(scenario.projectiles, projectiles, strict=True):
        place(entity, xy)
    for entity, xy in zip(scenario.vip_targets, targets, strict=True):
        place(entity, xy)
    return env


def rewards_of(step_result) -> torch.Tensor:
    return torch.stack(step_result[1], dim=-1)  # [num_envs, n_agents]


def pos(entity, env_index: int = 0) -> torch.Tensor:
    return entity.state.pos[env_index].clone()


def dist(a: torch.Tensor, b: torch.Tensor) -> float:
    return float(torch.linalg.vector_norm(a - b))


# ---- projectiles -------------------------------------------------------------------


@pytest.mark.parametrize("penalty", [-5.0, -2.5])
@pytest.mark.parametrize("n_hits", [1, 2])
def test_projectile_hitting_vip_costs_every_agent(make_env, place, step_still, penalty, n_hits):
    projectiles = [*[(0.08, 0.0), (0.0, -0.085)][:n_hits], (0.0, 0.5)]
    env = build(
        make_env,
        place,
        agents=FAR[:2],
        adversaries=FAR[2:3],
        projectiles=projectiles,
        vip_penalty=penalty,
    )
    scenario = env.scenario
    result = step_still(env)
    expected = torch.full((1, 4), n_hits * penalty)
    torch.testing.assert_close(rewards_of(result), expected, rtol=0, atol=0)
    vip = pos(scenario.vip)
    for projectile in scenario.projectiles[:n_hits]:  # respawned on the circle
        assert dist(pos(projectile), vip) == pytest.approx(SPAWN, abs=1e-5)
    # The far one only moved closer.
    assert dist(pos(scenario.projectiles[-1]), vip) == pytest.approx(0.5 - 0.08 * DT, abs=1e-6)
    for info in result[3]:
        assert info["vip_hits"].tolist() == [n_hits]
        assert info["projectiles_stopped"].tolist() == [0]


def expected_pay(dist_to_vip: float, rule: str, max_reward: float, spawn: float) -> float:
    """A stop's pay, computed by hand: the owner's proportional rule or the earlier
    distance reading."""
    if rule == "distance":
        return min(dist_to_vip, max_reward)
    return min(max_reward * dist_to_vip / spawn, max_reward)


@pytest.mark.parametrize("shielder", [1, 2, 3])  # agent_0, agent_1, adversary_0
@pytest.mark.parametrize("max_reward", [10.0, 0.5])
@pytest.mark.parametrize(
    ("rule", "spawn"), [("proportional", 1.0), ("proportional", 0.5), ("distance", 1.0)]
)
def test_projectile_stopped_pays_the_shielder(
    make_env, place, step_still, shielder, max_reward, rule, spawn
):
    spots = [(-0.6, 0.6), (0.6, 0.6), (-0.6, -0.6)]
    spots[shielder - 1] = (0.6, 0.0)
    env = build(
        make_env,
        place,
        agents=spots[:2],
        adversaries=spots[2:],
        projectiles=[(0.69, 0.0)],  # 0.09 from the shielder, then 0.082 after moving
        projectile_max_reward=max_reward,
        projectile_radius=spawn,
        stop_reward=rule,
    )
    scenario = env.scenario
    start = pos(scenario.projectiles[0])
    result = step_still(env)
    vip = pos(scenario.vip)
    moved = start + (vip - start) / dist(vip, start) * 0.08 * DT
    expected = torch.zeros(1, 4)
    expected[0, shielder] = expected_pay(dist(moved, vip), rule, max_reward, spawn)
    torch.testing.assert_close(rewards_of(result), expected, rtol=0, atol=1e-5)
    assert dist(pos(scenario.projectiles[0]), vip) == pytest.approx(spawn, abs=1e-5)
    for i, info in enumerate(result[3]):
        assert info["projectiles_stopped"].tolist() == [int(i == shielder)]
        assert info["vip_hits"].tolist() == [0]


def test_a_stop_at_the_spawn_circle_pays_the_table_maximum(make_env, place, step_still):
    """Table B.2's 10 acts: a projectile stopped as it leaves the spawn circle pays it,
    one stopped halfway to the VIP half of it (proportional rule, the default)."""
    env = build(
        make_env,
        place,
        agents=[(0.0, 0.92), (0.0, -0.42)],
        projectiles=[(0.0, 1.0), (0.0, -0.5)],  # 0.092 after moving: both in contact
        projectile_radius=1.0,
    )
    rewards = rewards_of(step_still(env))
    torch.testing.assert_close(rewards, torch.tensor([[0.0, 9.92, 4.92]]), rtol=0, atol=1e-5)


def test_projectile_out_of_contact_is_not_stopped(make_env, place, step_still):
    env = build(make_env, place, agents=[(0.6, 0.0), FAR[0]], projectiles=[(0.7, 0.0)])
    rewards = rewards_of(step_still(env))
    assert (rewards == 0).all()  # 0.092 from the shielder after moving: reach is 0.09
    torch.testing.assert_close(
        pos(env.scenario.projectiles[0]), torch.tensor([0.7 - 0.08 * DT, 0.0])
    )


def test_nearest_shielder_takes_the_projectile(make_env, place, step_still):
    # After moving to (0.682, 0): agent_0 is 0.082 away, agent_1 0.087: both in contact.
    env = build(make_env, place, agents=[(0.6, 0.0), (0.682, 0.087)], projectiles=[(0.69, 0.0)])
    rewards = rewards_of(step_still(env))
    pay = expected_pay(0.682, "proportional", MAX_REWARD, SPAWN)
    torch.testing.assert_close(rewards, torch.tensor([[0.0, pay, 0.0]]), rtol=0, atol=1e-5)


def test_hit_beats_stop(make_env, place, step_still):
    """A projectile touching both the VIP and a shielder hits the VIP; no-one is paid."""
    # After moving to (0.077, 0) it is 0.077 from the VIP and 0.085 from agent_0.
    env = build(make_env, place, agents=[(0.077, 0.085)], projectiles=[(0.085, 0.0)])
    result = step_still(env)
    torch.testing.assert_close(pos(env.agents[1]), torch.tensor([0.077, 0.085]))
    torch.testing.assert_close(rewards_of(result), torch.tensor([[-5.0, -5.0]]), rtol=0, atol=0)
    assert result[3][1]["projectiles_stopped"].tolist() == [0]


def test_projectile_near_but_not_touching_the_vip(make_env, place, step_still):
    env = build(make_env, place, agents=[FAR[0]], projectiles=[(0.0, 0.105)])
    rewards = rewards_of(step_still(env))
    assert (rewards == 0).all()  # 0.097 from the VIP after moving: reach is 0.09
    torch.testing.assert_close(
        pos(env.scenario.projectiles[0]), torch.tensor([0.0, 0.105 - 0.08 * DT])
    )


def test_shared_reward_spreads_a_stop(make_env, place, step_still):
    env = build(
        make_env,
        place,
        agents=[(0.6, 0.0), FAR[0]],
        projectiles=[(0.69, 0.0)],
        shared_reward=True,
    )
    rewards = rewards_of(step_still(env))
    pay = expected_pay(0.682, "proportional", MAX_REWARD, SPAWN)
    torch.testing.assert_close(rewards, torch.full((1, 3), pay / 3), rtol=0, atol=1e-5)


@pytest.mark.parametrize("speed", [0.08, 0.25])
def test_projectiles_home_on_the_vip(make_env, place, step_still, speed):
    env = build(
        make_env,
        place,
        vip=(0.1, -0.1),
        agents=[(-0.6, -0.6), (-0.6, 0.6)],
        projectiles=[(0.6, 0.2), (-0.2, 0.3)],
        projectile_speed=speed,
    )
    scenario = env.scenario
    vip = pos(scenario.vip)
    starts = [pos(p) for p in scenario.projectiles]
    for step in range(1, 5):
        step_still(env)
        torch.testing.assert_close(pos(scenario.vip), vip, rtol=0, atol=0)
        for projectile, start in zip(scenario.projectiles, starts, strict=True):
            heading = (vip - start) / dist(vip, start)
            expected = start + heading * speed * DT * step
            torch.testing.assert_close(pos(projectile), expected, rtol=0, atol=1e-5)


def test_home_on_moves_by_step_without_overshoot():
    points = torch.tensor(
        [[[3.0, 4.0], [0.0, 0.05], [0.0, 0.0]], [[1.0, 1.0], [2.0, 1.0], [1.0, 1.0]]]
    )
    goal = torch.tensor([[0.0, 0.0], [1.0, 1.0]])
    moved = home_on(points, goal, step=0.1)
    expected = torch.tensor(
        [[[2.94, 3.92], [0.0, 0.0], [0.0, 0.0]], [[1.0, 1.0], [1.9, 1.0], [1.0, 1.0]]]
    )
    torch.testing.assert_close(moved, expected)


def test_reset_puts_projectiles_on_the_circle(make_env):
    env = make_env("vip", num_envs=16, projectile_radius=0.3, vip_target_radius=0.25)
    vip = env.scenario.vip.state.pos
    for projectile in env.scenario.projectiles:
        gaps = torch.linalg.vector_norm(projectile.state.pos - vip, dim=-1)
        torch.testing.assert_close(gaps, torch.full((16,), 0.3))
    for target in env.scenario.vip_targets:
        gaps = torch.linalg.vector_norm(target.state.pos - vip, dim=-1)
        assert (gaps <= 0.25 + 1e-6).all()


def test_vip_alone(make_env, place, step_still):
    """No regular agents nor adversaries: nothing can stop a projectile."""
    env = build(make_env, place, projectiles=[(0.08, 0.0), (0.5, 0.0)])
    result = step_still(env)
    torch.testing.assert_close(rewards_of(result), torch.tensor([[-5.0]]), rtol=0, atol=0)
    for _ in range(3):
        step_still(env)


# ---- VIP targets -------------------------------------------------------------------


@pytest.mark.parametrize("reward", [5.0, 1.5])
@pytest.mark.parametrize("n_touching", [1, 2])
def test_vip_target_capture(make_env, place, step_still, reward, n_touching):
    touching = [(0.105, 0.0), (0.0, -0.105)][:n_touching]
    env = build(
        make_env,
        place,
        agents=FAR[:2],
        adversaries=FAR[2:3],
        targets=[*touching, (-0.5, 0.0)],
        vip_target_reward=reward,
        num_envs=8,
    )
    targets = env.scenario.vip_targets
    before = [target.state.pos.clone() for target in targets]
    result = step_still(env)
    expected = torch.full((8, 4), n_touching * reward)
    torch.testing.assert_close(rewards_of(result), expected, rtol=0, atol=0)
    vip = env.scenario.vip.state.pos
    for target, start in zip(targets[:n_touching], before, strict=False):
        assert (target.state.pos != start).any(dim=-1).all()
        gaps = torch.linalg.vector_norm(target.state.pos - vip, dim=-1)
        assert (gaps <= 0.2 + 1e-6).all()
    torch.testing.assert_close(targets[-1].state.pos, before[-1], rtol=0, atol=0)
    for info in result[3]:
        assert info["vip_targets_captured"].tolist() == [n_touching] * 8


def test_vip_target_respawn_radius_and_bounds(make_env, place, step_still):
    env = build(
        make_env,
        place,
        vip=(0.95, 0.95),
        targets=[(0.95, 0.845)],
        vip_target_radius=0.4,
        num_envs=32,
    )
    step_still(env)
    target = env.scenario.vip_targets[0].state.pos
    gaps = torch.linalg.vector_norm(target - env.scenario.vip.state.pos, dim=-1)
    assert (gaps <= 0.4 + 1e-6).all()
    assert (target.abs() <= 1.0).all()  # ring points beyond the wall are mirrored inside
    assert (gaps >= TARGET_REACH).all()  # ... and keep their distance to the VIP
    assert (gaps > 0.2).any()  # the radius kwarg is used, not the default 0.2


def test_regular_agent_does_not_capture_vip_targets(make_env, place, step_still):
    env = build(make_env, place, agents=[(0.5, 0.5)], targets=[(0.5, 0.6)])
    rewards = rewards_of(step_still(env))
    assert (rewards == 0).all()
    torch.testing.assert_close(pos(env.scenario.vip_targets[0]), torch.tensor([0.5, 0.6]))


def test_vip_targets_never_spawn_in_contact(make_env):
    env = make_env("vip", num_envs=64, seed=0)
    vip = env.scenario.vip.state.pos
    for target in env.scenario.vip_targets:
        gaps = torch.linalg.vector_norm(target.state.pos - vip, dim=-1)
        assert (gaps >= TARGET_REACH).all()


# ---- sensing -----------------------------------------------------------------------


def lidar(obs, n_rays: int = 15) -> torch.Tensor:
    return obs["obs"][0, 4 : 4 + n_rays]


def expected_lidar(ray_distance, origin, spheres, max_range: float, n_rays: int = 15):
    return torch.tensor(
        [
            min(
                max_range,
                *(
                    ray_distance(origin, 2 * math.pi * k / n_rays, centre, radius)
                    for centre, radius in spheres
                ),
            )
            for k in range(n_rays)
        ]
    )


def test_lidars_ignore_agents_and_the_other_kind(make_env, place, step_still):
    """Regular: blind to agents and VIP targets. VIP: blind to projectiles and agents."""
    env = build(
        make_env,
        place,
        vip=(0.5, 0.5),
        agents=[(-0.7, -0.7), (-0.58, -0.7)],
        projectiles=[(0.5, 0.65)],  # 0.15 above the VIP
        targets=[(-0.7, -0.58)],  # 0.12 above agent_0
        lidar_range=0.3,
        vip_lidar_range=0.3,
    )
    obs = step_still(env)[0]
    assert (rewards_of(step_still(env)) == 0).all()
    for agent_obs in obs:
        torch.testing.assert_close(lidar(agent_obs), torch.full((15,), 0.3))


def test_lidars_see_their_own_kind(make_env, place, step_still, ray_distance):
    env = build(
        make_env,
        place,
        vip=(0.5, 0.5),
        agents=[(-0.7, -0.7), (0.7, -0.7)],
        projectiles=[(-0.55, -0.7)],
        targets=[(0.3, 0.5)],  # 0.2 left of the VIP: not in contact
        lidar_range=0.3,
        vip_lidar_range=0.3,
    )
    obs = step_still(env)[0]
    scenario = env.scenario
    vip_expected = expected_lidar(
        ray_distance, [0.5, 0.5], [(pos(scenario.vip_targets[0]).tolist(), 0.05)], 0.3
    )
    torch.testing.assert_close(lidar(obs[0]), vip_expected, rtol=0, atol=1e-5)
    assert lidar(obs[0])[7] < 0.3 or lidar(obs[0])[8] < 0.3  # rays near 180°
    projectile = pos(scenario.projectiles[0]).tolist()
    regular_expected = expected_lidar(
        ray_distance, [-0.7, -0.7], [(projectile, PROJECTILE_SIZE)], 0.3
    )
    torch.testing.assert_close(lidar(obs[1]), regular_expected, rtol=0, atol=1e-5)
    assert lidar(obs[1])[0] < 0.15
    torch.testing.assert_close(lidar(obs[2]), torch.full((15,), 0.3))


@pytest.mark.parametrize(("vip_rays", "regular_rays"), [(7, 11), (20, 5)])
def test_observations_padded_to_the_widest_lidar(make_env, vip_rays, regular_rays):
    env = make_env("vip", num_envs=3, vip_n_rays=vip_rays, regular_n_rays=regular_rays)
    obs = env.step(env.get_random_actions())[0]
    width = 4 + max(vip_rays, regular_rays)
    for agent, agent_obs, n_rays in zip(
        env.agents, obs, [vip_rays, regular_rays, regular_rays, regular_rays], strict=True
    ):
        assert agent_obs["obs"].shape == (3, width)
        readings = agent_obs["obs"][:, 4 : 4 + n_rays]
        torch.testing.assert_close(readings, env.scenario.lidar_readings(agent))
        assert (agent_obs["obs"][:, 4 + n_rays :] == 0).all()


def test_max_speeds(make_env):
    env = make_env("vip", num_envs=4, vip_agent_speed=0.03, agents_speed=0.07)
    push = [torch.ones(4, 2) for _ in env.agents]
    speeds = []
    for _ in range(5):
        env.step(push)
        speeds.append(torch.stack([a.state.vel.norm(dim=-1) for a in env.agents], dim=1))
    top = torch.stack(speeds).amax(dim=(0, 1))
    assert top[0] == pytest.approx(0.03, abs=1e-4)
    assert (top[1:] <= 0.07 + 1e-4).all()
    assert (top[1:] > 0.05).all()


def test_reset_at_places_around_that_envs_vip(make_env, place, step_still):
    env = build(
        make_env,
        place,
        agents=[(0.6, 0.0), FAR[0]],
        projectiles=[(0.69, 0.0), (0.08, 0.0)],
        targets=[(-0.105, 0.0)],
        num_envs=3,
    )
    place(env.scenario.vip, (-0.5, -0.5), env_index=0)  # env 0: nothing happens
    place(env.agents[1], FAR[1], env_index=0)
    step_still(env)
    scenario = env.scenario
    env.reset_at(2)
    vip = scenario.vip.state.pos
    for projectile in scenario.projectiles:
        gap = torch.linalg.vector_norm(projectile.state.pos[2] - vip[2])
        assert float(gap) == pytest.approx(SPAWN, abs=1e-5)
    gap = torch.linalg.vector_norm(scenario.vip_targets[0].state.pos[2] - vip[2])
    assert float(gap) <= 0.2 + 1e-6
    rewards = torch.stack([scenario.reward(agent) for agent in env.agents], dim=-1)
    # Env 1 kept its step: a hit (-5 each), a capture (+5 each) and agent_0's stop.
    pay = expected_pay(0.682, "proportional", MAX_REWARD, SPAWN)
    expected = torch.tensor([[0.0, 0.0, 0.0], [0.0, pay, 0.0], [0.0, 0.0, 0.0]])
    torch.testing.assert_close(rewards, expected, rtol=0, atol=1e-5)
    infos = [scenario.info(agent) for agent in env.agents]
    assert infos[1]["projectiles_stopped"].tolist() == [0, 1, 0]
    assert infos[0]["vip_hits"].tolist() == [0, 1, 0]
    assert infos[0]["vip_targets_captured"].tolist() == [0, 1, 0]


@pytest.mark.parametrize("radius", [0.15, 0.4])
def test_shields_start_on_the_circle_around_the_vip(make_env, radius):
    env = make_env("vip", num_envs=32, n_adversaries=1, shield_start_radius=radius)
    vip = env.scenario.vip.state.pos
    for agent in env.agents[1:]:
        gap = torch.linalg.vector_norm(agent.state.pos - vip, dim=-1)
        assert torch.allclose(gap, torch.full_like(gap, radius), atol=1e-5)
        assert (agent.state.pos.abs() <= 1.0 + 1e-6).all()  # mirrored back into the world


def test_shields_start_anywhere_without_a_radius(make_env):
    env = make_env("vip", num_envs=32, shield_start_radius=None)
    vip = env.scenario.vip.state.pos
    gaps = torch.linalg.vector_norm(env.agents[1].state.pos - vip, dim=-1)
    assert gaps.max() > 0.5
