"""RoleCritic: one value MLP per role, each agent valued from its own input; modes freeze
roles as the actor's do; fixed shapes under ``vmap``."""

from __future__ import annotations

import pytest
import torch
from role_models import seeded_model
from tensordict import TensorDict
from torchrl.data import Composite, Unbounded

from advcomm import keys
from advcomm.models.role_critic import RoleCritic, RoleCriticConfig, role_runs
from advcomm.models.role_policy import ADVERSARY, trains

OBS_DIM = 7
VALUE = (keys.GROUP, "state_value")
ROLES_4 = ("vip", "regular", "regular", "adversary")


def make_critic(roles=ROLES_4, mode="cooperative", seed=0, centralised=False, **config_kwargs):
    n = len(roles)
    observation = {"obs": Unbounded(shape=(n, OBS_DIM)), "pos": Unbounded(shape=(n, 2))}
    input_spec = Composite(
        {keys.GROUP: Composite({"observation": Composite(observation, shape=(n,))}, shape=(n,))}
    )
    output_spec = Composite(
        {keys.GROUP: Composite({"state_value": Unbounded(shape=(n, 1))}, shape=(n,))}
    )
    config = RoleCriticConfig(roles=tuple(roles), num_cells=[16], mode=mode, **config_kwargs)
    config.is_critic = True
    return seeded_model(
        config, input_spec, output_spec, Composite(), seed=seed, centralised=centralised
    )


def make_td(obs: torch.Tensor, pos: torch.Tensor) -> TensorDict:
    return TensorDict({keys.OBS: obs, keys.POS: pos}, batch_size=obs.shape[:-2])


def random_inputs(n: int, lead=(), seed=1) -> tuple[torch.Tensor, torch.Tensor]:
    g = torch.Generator().manual_seed(seed)
    return torch.randn(*lead, n, OBS_DIM, generator=g), torch.randn(*lead, n, 2, generator=g)


def reference(critic: RoleCritic, obs: torch.Tensor, pos: torch.Tensor) -> torch.Tensor:
    """Per-agent loop: agent i's role network on agent i's own (obs, pos)."""
    with torch.no_grad():
        return torch.stack(
            [
                critic.role_nets[role](torch.cat([obs[..., i, :], pos[..., i, :]], -1))
                for i, role in enumerate(critic.roles)
            ],
            dim=-2,
        )


@pytest.mark.parametrize(
    ("roles", "runs"),
    [
        (("a", "a", "b"), [("a", 0, 2), ("b", 2, 1)]),
        (("a", "b", "a"), [("a", 0, 1), ("b", 1, 1), ("a", 2, 1)]),
        (("a",), [("a", 0, 1)]),
    ],
)
def test_role_runs(roles, runs):
    assert role_runs(roles) == runs


@pytest.mark.parametrize("lead", [(), (5,), (3, 7)])
def test_value_shape_and_keys(lead):
    critic = make_critic()
    obs, pos = random_inputs(4, lead)
    out = critic(make_td(obs, pos))
    assert out.get(VALUE).shape == (*lead, 4, 1)
    assert critic.in_keys == [keys.OBS, keys.POS]
    assert critic.out_keys == [VALUE]


@pytest.mark.parametrize(
    "roles", [ROLES_4, ("regular", "adversary", "regular"), ("cooperative",) * 3]
)
def test_each_agent_is_valued_by_its_role_network_on_its_own_input(roles):
    critic = make_critic(roles)
    obs, pos = random_inputs(len(roles), (6,))
    values = critic(make_td(obs, pos)).get(VALUE)
    torch.testing.assert_close(values, reference(critic, obs, pos))


def test_an_agents_value_ignores_the_other_agents_inputs():
    critic = make_critic()
    obs, pos = random_inputs(4)
    before = critic(make_td(obs, pos)).get(VALUE)
    obs[2] += 1.0
    after = critic(make_td(obs, pos)).get(VALUE)
    changed = ~torch.isclose(before, after).squeeze(-1)
    assert changed.tolist() == [False, False, True, False]


def test_one_network_per_role():
    critic = make_critic()
    assert list(critic.role_nets) == ["vip", "regular", "adversary"]
    ptrs = [{p.data_ptr() for p in net.parameters()} for net in critic.role_nets.values()]
    assert all(a.isdisjoint(b) for i, a in enumerate(ptrs) for b in ptrs[i + 1 :])
    obs, pos = random_inputs(1)
    same = make_td(obs.expand(4, OBS_DIM), pos.expand(4, 2))  # every agent sees the same
    values = critic(same).get(VALUE)
    torch.testing.assert_close(values[1], values[2])
    assert not torch.allclose(values[0], values[1])
    assert not torch.allclose(values[1], values[3])


@pytest.mark.parametrize("mode", ["cooperative", "adversarial", "detection"])
def test_mode_freezes_the_roles_the_actor_freezes(mode):
    critic = make_critic(mode=mode)
    assert critic.mode == mode
    for role, net in critic.role_nets.items():
        assert {p.requires_grad for p in net.parameters()} == {trains(role, mode)}, role


def test_adversarial_step_changes_only_the_adversary_critic():
    critic = make_critic(mode="adversarial")
    before = {role: [p.clone() for p in net.parameters()] for role, net in critic.role_nets.items()}
    optimizer = torch.optim.Adam(critic.parameters(), lr=1e-2)
    values = critic(make_td(*random_inputs(4, (5,)))).get(VALUE)
    values.sub(3.0).pow(2).mean().backward()  # every agent's value error in the loss
    optimizer.step()
    for role, net in critic.role_nets.items():
        moved = [not torch.equal(a, b) for a, b in zip(before[role], net.parameters(), strict=True)]
        assert all(moved) if role == ADVERSARY else not any(moved), role


def test_forward_under_vmap_matches_batched_call():
    critic = make_critic(("regular", "adversary", "regular", "vip"))
    obs, pos = random_inputs(4, (6,))

    def value(o, p):
        return critic(TensorDict({keys.OBS: o, keys.POS: p}, batch_size=[])).get(VALUE)

    torch.testing.assert_close(torch.vmap(value)(obs, pos), critic(make_td(obs, pos)).get(VALUE))


def test_invalid_configs_raise():
    with pytest.raises(ValueError, match="roles has 2 entries"):
        RoleCriticConfig(roles=("a", "b"), num_cells=[16]).get_model(
            input_spec=make_critic().input_spec,
            output_spec=make_critic().output_spec,
            agent_group=keys.GROUP,
            input_has_agent_dim=True,
            n_agents=4,
            centralised=False,
            share_params=True,
            device="cpu",
            action_spec=Composite(),
        )
    with pytest.raises(ValueError, match="unknown activation"):
        make_critic(activation="sigmoid")
    with pytest.raises(ValueError, match="not a global one"):
        make_critic(centralised=True)


def test_a_joint_role_reads_every_agents_input_and_the_others_only_their_own():
    critic = make_critic(joint_roles=(ADVERSARY,))
    obs, pos = random_inputs(4)
    before = critic(make_td(obs, pos)).get(VALUE)
    obs[1] += 1.0  # a regular agent moves
    after = critic(make_td(obs, pos)).get(VALUE)
    changed = ~torch.isclose(before, after).squeeze(-1)
    assert changed.tolist() == [False, True, False, True]


def test_a_joint_roles_value_is_its_network_on_its_own_then_everyones_input():
    critic = make_critic(joint_roles=(ADVERSARY,))
    obs, pos = random_inputs(4, (3,))
    values = critic(make_td(obs, pos)).get(VALUE)
    inputs = torch.cat([obs, pos], -1)
    with torch.no_grad():
        expected = critic.role_nets[ADVERSARY](torch.cat([inputs[:, 3], inputs.flatten(-2)], -1))
        regular = critic.role_nets["regular"](inputs[:, 1])
    torch.testing.assert_close(values[:, 3], expected)
    torch.testing.assert_close(values[:, 1], regular)


def test_a_joint_critic_under_vmap_matches_batched_call():
    critic = make_critic(("regular", "adversary", "regular", "vip"), joint_roles=(ADVERSARY,))
    obs, pos = random_inputs(4, (6,))

    def value(o, p):
        return critic(TensorDict({keys.OBS: o, keys.POS: p}, batch_size=[])).get(VALUE)

    torch.testing.assert_close(torch.vmap(value)(obs, pos), critic(make_td(obs, pos)).get(VALUE))
