"""Agent-type transforms: reward rewrites on known rewards, faulty sensors, real VMAS envs."""

from __future__ import annotations

import pytest
import torch
from tensordict import TensorDict
from torchrl.envs import Compose, RewardSum, TransformedEnv
from torchrl.envs.libs.vmas import VmasEnv
from torchrl.envs.utils import MarlGroupMapType, check_env_specs

from advcomm.agents import (
    AGENT_TYPES,
    Disruptive,
    Faulty,
    Malicious,
    SelfInterested,
    agent_indices,
    make_agent_transform,
)
from advcomm.keys import OBS, REWARD, TASK_REWARD
from advcomm.scenarios.discovery import Scenario

ROLES = ("cooperative", "cooperative", "cooperative", "adversary")
N_OBS = 19


def step_td(rewards=(1.0, 2.0, 3.0, 10.0), n_envs: int = 2, seed: int = 0) -> TensorDict:
    """One step's ``next`` tensordict: every env pays ``rewards`` to agents 0..n-1."""
    n = len(rewards)
    reward = torch.tensor(rewards).reshape(1, n, 1).expand(n_envs, n, 1).clone()
    obs = torch.rand(n_envs, n, N_OBS, generator=torch.Generator().manual_seed(seed))
    return TensorDict({REWARD: reward, OBS: obs}, batch_size=[n_envs])


def transform(name: str, **params):
    return make_agent_transform(name, ROLES, **params)


# ---- roles and registry -------------------------------------------------------------
def test_agent_indices_from_roles():
    assert agent_indices(ROLES) == ([0, 1, 2], [3])
    assert agent_indices(("vip", "regular", "adversary", "regular", "adversary")) == (
        [0, 1, 3],
        [2, 4],
    )


def test_registry_names_every_thesis_type():
    assert set(AGENT_TYPES) == {
        "cooperative",
        "faulty",
        "self_interested",
        "disruptive",
        "malicious",
        "omniscient",
    }


def test_unknown_type_lists_known_ones():
    with pytest.raises(ValueError, match="unknown agent type 'xyz'; known: cooperative, "):
        make_agent_transform("xyz", ROLES)


def test_rejects_bad_indices():
    with pytest.raises(ValueError, match="both adversaries and cooperative"):
        Malicious(adversaries=[3], cooperative=[0, 3])
    with pytest.raises(ValueError, match="non-negative"):
        Malicious(adversaries=[-1])
    with pytest.raises(ValueError, match="repeated"):
        Malicious(adversaries=[3, 3])
    with pytest.raises(ValueError, match=r"indices \[7\] out of range for 4 agents"):
        Malicious(adversaries=[7])(step_td())


# ---- reward rewrites ----------------------------------------------------------------
@pytest.mark.parametrize(
    ("name", "adversary_reward"),
    [("cooperative", 10.0), ("self_interested", 10.0), ("disruptive", -6.0), ("malicious", 4.0)],
)
def test_reward_rewrite(name, adversary_reward):
    td = transform(name)(step_td())
    expected = torch.tensor([1.0, 2.0, 3.0, adversary_reward]).reshape(1, 4, 1).expand(2, 4, 1)
    assert torch.equal(td[REWARD], expected)
    assert torch.equal(td[TASK_REWARD], step_td()[REWARD])  # raw reward kept for all agents


def test_several_adversaries_and_explicit_cooperative():
    td = step_td(rewards=(1.0, 2.0, 3.0, 10.0, 20.0))
    out = Malicious(adversaries=[3, 4], cooperative=[0, 1, 2])(td.clone())
    assert out[REWARD][0, :, 0].tolist() == [1.0, 2.0, 3.0, 4.0, 14.0]
    # default cooperative = every non-adversary, so agent 4 then counts as team
    out = Disruptive(adversaries=[3])(td.clone())
    assert out[REWARD][0, :, 0].tolist() == [1.0, 2.0, 3.0, -26.0, 20.0]


def test_composed_types_rewrite_from_the_task_reward():
    td = step_td(rewards=(1.0, 2.0, 3.0, 10.0, 20.0))
    td = Disruptive(adversaries=[4], cooperative=[0, 1, 2])(td)
    td = Malicious(adversaries=[3], cooperative=[0, 1, 2])(td)
    assert td[REWARD][0, :, 0].tolist() == [1.0, 2.0, 3.0, 4.0, -6.0]
    assert td[TASK_REWARD][0, :, 0].tolist() == [1.0, 2.0, 3.0, 10.0, 20.0]


def test_reward_types_leave_observations_alone():
    for name in ("cooperative", "self_interested", "disruptive", "malicious"):
        assert torch.equal(transform(name)(step_td())[OBS], step_td()[OBS])
    assert isinstance(transform("self_interested"), SelfInterested)


# ---- faulty sensors -----------------------------------------------------------------
def test_faulty_prob_one_always_corrupts_only_the_faulty_lidar():
    before = step_td(n_envs=64)
    after = transform("faulty", fault_prob=1.0)(before.clone())
    assert torch.equal(after[OBS][:, :3], before[OBS][:, :3])  # cooperative untouched
    assert torch.equal(after[OBS][:, 3, :4], before[OBS][:, 3, :4])  # own pos/vel true
    assert (after[OBS][:, 3, 4:] != before[OBS][:, 3, 4:]).all(-1).all()
    assert torch.equal(after[REWARD], before[REWARD])  # reward stays the task reward
    assert torch.equal(after[TASK_REWARD], before[REWARD])


def test_faulty_prob_zero_never_corrupts():
    before = step_td(n_envs=64)
    assert torch.equal(transform("faulty", fault_prob=0.0)(before.clone())[OBS], before[OBS])


def test_faulty_rate_and_readings_within_the_sensor_range():
    faulty = transform("faulty", fault_prob=0.5, sensor_range=0.35, seed=3)
    before = step_td(n_envs=4000)
    corrupted = faulty(before.clone())[OBS][:, 3, 4:]
    hit = (corrupted != before[OBS][:, 3, 4:]).all(-1)
    assert 0.45 < hit.float().mean() < 0.55  # 4000 draws: sd of the rate ≈ 0.008
    wrong = corrupted[hit]
    assert wrong.min() >= 0 and wrong.max() <= 0.35  # a distance the sensor could read
    assert 0.17 < wrong.mean() < 0.18  # uniform on [0, 0.35]: mean 0.175


def test_faulty_keeps_the_padding_past_its_own_rays():
    before = step_td(n_envs=16)
    after = transform("faulty", fault_prob=1.0, n_readings=2)(before.clone())[OBS][:, 3]
    assert (after[:, 4:6] != before[OBS][:, 3, 4:6]).all()
    assert torch.equal(after[:, 6:], before[OBS][:, 3, 6:])


def test_faulty_draws_fresh_faults_each_step():
    faulty = transform("faulty", seed=1)
    first = faulty(step_td(n_envs=200))[OBS]
    second = faulty(step_td(n_envs=200))[OBS]
    assert not torch.equal(first, second)


def test_faulty_reproducible_with_seed_and_clone():
    first = transform("faulty", seed=7)
    again = transform("faulty", seed=7)
    other = transform("faulty", seed=8)
    outputs = [t(step_td(n_envs=32))[OBS] for t in (first, again, other)]
    assert torch.equal(outputs[0], outputs[1])
    assert not torch.equal(outputs[0], outputs[2])
    assert torch.equal(first.clone()(step_td(n_envs=32))[OBS], outputs[0])  # restarts


@pytest.mark.parametrize(
    ("params", "message"),
    [
        ({"fault_prob": 1.5}, r"fault_prob must lie in \[0, 1\], got 1.5"),
        ({"sensor_range": -1.0}, "sensor_range must be positive, got -1.0"),
        ({"n_readings": 0}, "n_readings must be positive, got 0"),
        ({"corrupt_from": -2}, "corrupt_from must be non-negative, got -2"),
    ],
)
def test_faulty_rejects_bad_params(params, message):
    with pytest.raises(ValueError, match=message):
        Faulty(adversaries=[3], **params)


# ---- on the real Discovery environment ------------------------------------------------
@pytest.fixture(scope="module")
def base_env() -> VmasEnv:
    # A huge covering range and one agent per target: every step pays someone.
    return VmasEnv(
        scenario=Scenario(),
        num_envs=4,
        n_adversaries=1,
        covering_range=5.0,
        agents_per_target=1,
        max_steps=8,
        group_map=MarlGroupMapType.ALL_IN_ONE_GROUP,
        seed=0,
    )


@pytest.mark.parametrize("name", sorted(AGENT_TYPES))
def test_on_vmas_env(base_env, name):
    roles = base_env._env.scenario.roles
    agent_type = make_agent_transform(
        name, roles, base_env._env.scenario, **({"fault_prob": 1.0} if name == "faulty" else {})
    )
    env = TransformedEnv(base_env, agent_type)
    check_env_specs(env)
    assert env.observation_spec[TASK_REWARD].shape == (4, 6, 1)
    assert env.reward_keys == [REWARD]  # task_reward is an observation, not a reward
    rollout = env.rollout(5)
    task, reward = rollout["next", *TASK_REWARD], rollout["next", *REWARD]
    assert task.shape == reward.shape == (4, 5, 6, 1)
    assert task.abs().sum() > 0
    assert torch.equal(reward[..., :5, :], task[..., :5, :])  # cooperative unchanged
    team = task[..., :5, :].sum(-2)
    expected = {
        "cooperative": task[..., 5, :],
        "faulty": task[..., 5, :],
        "self_interested": task[..., 5, :],
        "disruptive": -team,
        "malicious": task[..., 5, :] - team,
        "omniscient": task[..., 5, :] - team,  # malicious, trained against the filter
    }[name]
    torch.testing.assert_close(reward[..., 5, :], expected)
    obs = rollout["next", *OBS]
    lidar_in_range = (obs[..., 4:] >= 0) & (obs[..., 4:] <= 0.35 + 1e-6)
    assert lidar_in_range.all()  # faulty readings are wrong, not out of range
    if name == "faulty":  # the sensor's range and rays came from the scenario
        assert (agent_type.sensor_range, agent_type.n_readings) == (0.35, 15)
        assert (obs[..., 5, 4:] < 0.35 - 1e-6).float().mean() > 0.9  # rarely "nothing seen"


def test_faulty_applies_on_reset(base_env):
    env = TransformedEnv(base_env, Faulty(adversaries=[5], fault_prob=1.0, sensor_range=0.2))
    obs = env.reset()[OBS]
    assert (obs[:, :5, 4:] == 0.35).any()  # true rays that see nothing read the full range
    assert (obs[:, 5, 4:] <= 0.2).all()


def test_with_benchmarl_reward_sum(base_env):
    """BenchMARL appends RewardSum(reset_keys=['_reset']): it must sum the rewritten reward."""
    env = TransformedEnv(base_env, Compose(Malicious([5]), RewardSum(reset_keys=["_reset"])))
    check_env_specs(env)
    rollout = env.rollout(3)
    torch.testing.assert_close(
        rollout["next", "agents", "episode_reward"][:, -1], rollout["next", *REWARD].sum(1)
    )
