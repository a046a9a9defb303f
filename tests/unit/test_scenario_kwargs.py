"""Scenario kwargs are validated strictly: bad ones raise a ValueError naming key and value."""

from __future__ import annotations

import re

import pytest

from advcomm.scenarios import discovery, vip

BOTH = ("discovery", "vip")


def expect_error(make_env, name: str, *fragments: str, **kwargs) -> str:
    pattern = "".join(f"(?=.*{re.escape(fragment)})" for fragment in fragments)
    with pytest.raises(ValueError, match=pattern) as info:
        make_env(name, **kwargs)
    return str(info.value)


@pytest.mark.parametrize("name", BOTH)
def test_unknown_kwarg(make_env, name):
    message = expect_error(make_env, name, "n_agentz=3", "unknown key", n_agentz=3)
    assert message.startswith(f"{name} scenario:")


@pytest.mark.parametrize("name", BOTH)
@pytest.mark.parametrize(
    ("key", "value"),
    [
        ("n_agents", -1),
        ("n_adversaries", -2),
        ("comms_range", 0),
        ("comms_range", -1.0),
        ("lidar_range", -0.1),
        ("lidar_range", 0.0),
        ("world_semidim", 0),
        ("min_dist_between_entities", -0.5),
    ],
)
def test_out_of_range_values(make_env, name, key, value):
    expect_error(make_env, name, f"invalid {key}={value!r}", **{key: value})


@pytest.mark.parametrize(
    ("key", "value"),
    [
        ("n_projectiles", -1),
        ("n_vip_targets", -3),
        ("vip_lidar_range", 0),
        ("projectile_speed", -0.08),
        ("projectile_max_reward", -1.0),
        ("vip_n_rays", 0),
        ("regular_n_rays", -15),
        ("projectile_size", 0),
    ],
)
def test_vip_out_of_range_values(make_env, key, value):
    expect_error(make_env, "vip", f"invalid {key}={value!r}", **{key: value})


@pytest.mark.parametrize(
    ("key", "value"),
    [
        ("n_agents", 0),
        ("n_targets", 0),
        ("agents_per_target", 0),
        ("n_lidar_rays", -1),
        ("covering_range", 0),
    ],
)
def test_discovery_out_of_range_values(make_env, key, value):
    expect_error(make_env, "discovery", f"invalid {key}={value!r}", **{key: value})


def test_wrong_type(make_env):
    expect_error(make_env, "vip", "invalid n_agents='three'", n_agents="three")
    expect_error(make_env, "discovery", "invalid shared_reward='maybe'", shared_reward="maybe")


@pytest.mark.parametrize(
    ("n_agents", "n_adversaries", "agents_per_target"),
    [(2, 0, 3), (5, 0, 6), (2, 1, 4), (1, 3, 5)],
)
def test_agents_per_target_above_the_number_of_agents(
    make_env, n_agents, n_adversaries, agents_per_target
):
    total = n_agents + n_adversaries
    expect_error(
        make_env,
        "discovery",
        f"agents_per_target={agents_per_target}",
        f"{total} agents",
        n_agents=n_agents,
        n_adversaries=n_adversaries,
        agents_per_target=agents_per_target,
    )


@pytest.mark.parametrize(("n_agents", "n_adversaries"), [(3, 0), (2, 1), (1, 2)])
def test_agents_per_target_may_use_every_agent(make_env, n_agents, n_adversaries):
    env = make_env("discovery", n_agents=n_agents, n_adversaries=n_adversaries, agents_per_target=3)
    assert env.scenario.config.agents_per_target == 3


def test_defaults():
    assert discovery.Scenario.Config().model_dump() == {
        "n_adversaries": 0,
        "comms_range": 0.35,
        "world_semidim": 1.0,
        "min_dist_between_entities": 0.2,
        "n_agents": 5,
        "n_targets": 10,
        "agents_per_target": 2,
        "lidar_range": 0.35,
        "n_lidar_rays": 15,
        "covering_range": 0.25,
        "covering_rew_coeff": 10.0,
        "shared_reward": False,
    }
    defaults = vip.Scenario.Config()
    assert defaults.n_agents == 3
    assert defaults.n_projectiles == 5
    assert defaults.n_vip_targets == 4
    assert defaults.comms_range == 1.5  # the owner's, past the LIDAR
    assert vip.Scenario.Config(**vip.Scenario.readings["table_b2"]).comms_range == 0.65
    assert defaults.vip_penalty == -5.0


@pytest.mark.parametrize(
    ("name", "kwargs", "n_entities"),
    [
        ("discovery", {"n_agents": 2, "n_targets": 4, "comms_range": 0.5}, 6),
        ("vip", {"n_agents": 1, "n_projectiles": 2, "n_vip_targets": 3, "comms_range": 0.3}, 7),
    ],
)
def test_valid_kwargs_take_effect(make_env, name, kwargs, n_entities):
    env = make_env(name, **kwargs)
    assert len(env.world.entities) == n_entities
    assert env.scenario.comms_range == kwargs["comms_range"]
    for key, value in kwargs.items():
        assert getattr(env.scenario.config, key) == value


def test_world_semidim_bounds_the_arena(make_env):
    env = make_env("discovery", num_envs=16, world_semidim=0.5, n_agents=2, n_targets=2)
    assert env.world.x_semidim == env.world.y_semidim == 0.5
    for entity in env.world.entities:
        assert (entity.state.pos.abs() <= 0.5).all()
