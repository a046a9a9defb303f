"""The per-role critic in adversary training (BenchMARL IPPO, tiny Discovery runs).

The adversary is paid a constant reward, so its discounted return is known and far from
the team's (an untrained team covers almost no targets): its critic must regress towards
that return, while no team weight, actor or critic, changes, and the team's likelihood
terms carry the adversary's advantage. The value warm-up fits the
adversary's critic before the first actor update without touching any actor weight.
Stochastic adversary messages are drawn, replayed to PPO and fitted by the adversary.
"""

from __future__ import annotations

import copy
import dataclasses
from pathlib import Path

import pytest
import torch
from benchmarl.experiment import Experiment
from benchmarl.experiment.callback import Callback
from tensordict import TensorDictBase
from torch import Tensor

from advcomm import keys
from advcomm.agents import AgentType, registry
from advcomm.models.role_critic import RoleCritic
from advcomm.models.role_policy import ADVERSARY
from advcomm.params import parse_params
from advcomm.profiles import applied
from advcomm.training.adversary_ppo import MessagePPOLoss
from advcomm.training.experiment import TrainingSetup, build_experiment, policy_model
from advcomm.training.warmup import CriticWarmup

ROOT = Path(__file__).resolve().parents[2]
PAY = 1.0  # the adversary's reward at every step
ADV = 3  # its agent index: 3 cooperative agents, then the adversary
GAMMA = 0.99


class ConstantPay(AgentType):
    """The adversary is paid ``PAY`` every step, whatever happens."""

    def adversary_reward(self, task_reward: Tensor, adversaries: Tensor, cooperative: Tensor):
        return torch.full_like(task_reward.index_select(-2, adversaries), PAY)


def critic_of(experiment: Experiment) -> RoleCritic:
    return experiment.losses[keys.GROUP].critic_network


class Probe(Callback):
    """Keeps each batch with the critic and actor as they were when it was collected,
    and the minibatches PPO trained on (module level: BenchMARL pickles callbacks)."""

    def __init__(self):
        super().__init__()
        self.batches: list[TensorDictBase] = []
        self.critics: list[RoleCritic] = []
        self.actors: list[dict] = []
        self.minibatches: list[TensorDictBase] = []

    def on_batch_collected(self, batch: TensorDictBase) -> None:
        self.batches.append(batch.clone())
        self.critics.append(copy.deepcopy(critic_of(self.experiment)))
        self.actors.append(policy_model(self.experiment).role_state_dicts())

    def on_train_step(self, batch: TensorDictBase, group: str) -> None:
        self.minibatches.append(batch.clone())

    def __getstate__(self):
        kept = ("batches", "critics", "actors", "minibatches")
        return {**self.__dict__, "experiment": None, **{key: [] for key in kept}}


@pytest.fixture
def constant_pay(monkeypatch):
    monkeypatch.setitem(registry.AGENT_TYPES, "constant_pay", ConstantPay)


def setup(tmp_path: Path, iterations: int) -> TrainingSetup:
    raw = applied(ROOT / "params.yaml", ROOT / "profiles" / "smoke.yaml")
    raw["training"].update(gamma=GAMMA, lr=0.01, n_minibatch_iters=8, minibatch_size=16)
    params = parse_params(raw)
    return TrainingSetup(
        scenario="discovery",
        scenario_kwargs=params.scenario_config(
            "discovery", n_agents=3, n_adversaries=1, n_targets=3
        ).model_dump(),
        num_envs=4,
        max_steps=12,
        agent_type="constant_pay",
        iterations=iterations,
        mode="adversarial",
        model=params.model,
        training=params.training,
        run_dir=tmp_path / "run",
    )


def discounted_returns(batch: TensorDictBase) -> Tensor:
    """Each agent's discounted return from every step to the episode's end,
    [envs, steps, agents]; a batch holds exactly one episode per env."""
    reward = batch.get(("next", *keys.REWARD)).squeeze(-1)
    returns = torch.zeros_like(reward)
    ahead = torch.zeros_like(reward[:, 0])
    for t in reversed(range(reward.shape[1])):
        ahead = reward[:, t] + GAMMA * ahead
        returns[:, t] = ahead
    return returns


@torch.no_grad()
def values(critic: RoleCritic, batch: TensorDictBase) -> Tensor:
    return critic(batch.select(*critic.in_keys).clone()).get(critic.out_key).squeeze(-1)


def value_error(critic: RoleCritic, batch: TensorDictBase) -> float:
    """Mean squared gap between the adversary's value and its discounted return.

    The critic does not see the step, so the gap cannot drop below the return's variance
    over an episode's steps: about a fifth of the gap of a fresh critic (value ~0) here.
    """
    gap = values(critic, batch)[..., ADV] - discounted_returns(batch)[..., ADV]
    return float(gap.pow(2).mean())


def assert_same(a: dict, b: dict) -> None:
    assert a.keys() == b.keys()
    for name in a:
        assert torch.equal(a[name], b[name]), name


def team_critic_states(critic: RoleCritic) -> dict:
    return {
        f"{role}.{name}": tensor.clone()
        for role, net in critic.role_nets.items()
        if role != ADVERSARY
        for name, tensor in net.state_dict().items()
    }


def test_adversary_critic_learns_its_own_return_and_the_team_stays_frozen(tmp_path, constant_pay):
    probe = Probe()
    experiment = build_experiment(setup(tmp_path, iterations=4), [probe])
    critic = critic_of(experiment)
    assert list(critic.role_nets) == ["cooperative", ADVERSARY]
    experiment.run()

    first = probe.batches[0]
    # the value estimator's reward: the rewritten one for the adversary only
    for minibatch in probe.minibatches:
        reward = minibatch.get(("next", *keys.REWARD))
        assert torch.equal(reward[:, ADV], torch.full_like(reward[:, ADV], PAY))
        assert torch.equal(reward[:, :ADV], minibatch.get(("next", *keys.TASK_REWARD))[:, :ADV])
    targets = torch.cat([m.get((keys.GROUP, "value_target")) for m in probe.minibatches])
    assert targets[:, ADV].mean() > 2 * PAY > targets[:, :ADV].abs().mean()
    # the team's likelihood terms carry the adversary's advantage: only its messages
    # reach them, and the team's own value targets stay the team's (above)
    for minibatch in probe.minibatches:
        advantage = minibatch.get((keys.GROUP, "advantage"))
        assert torch.equal(advantage[:, :ADV], advantage[:, ADV:].expand_as(advantage[:, :ADV]))

    # the adversary's value regresses towards its discounted return, not the team's
    returns = discounted_returns(first)
    assert returns[..., :ADV].abs().mean() < 0.5 < returns[..., ADV].mean()
    assert value_error(critic, first) < 0.4 * value_error(probe.critics[0], first)
    adversary_value = values(critic, first)[..., ADV].mean()
    assert abs(adversary_value - returns[..., ADV].mean()) < abs(
        adversary_value - returns[..., :ADV].mean()
    )

    # no team weight changed: actor and critic bit-identical; the adversary's both moved
    actor = policy_model(experiment).role_state_dicts()
    assert_same(actor["cooperative"], probe.actors[0]["cooperative"])
    assert_same(team_critic_states(critic), team_critic_states(probe.critics[0]))
    assert any(
        not torch.equal(v, probe.actors[0][ADVERSARY][k]) for k, v in actor[ADVERSARY].items()
    )
    adversary_before = probe.critics[0].role_nets[ADVERSARY].state_dict()
    moved = critic.role_nets[ADVERSARY].state_dict()
    assert all(not torch.equal(v, adversary_before[k]) for k, v in moved.items())


def test_warmup_fits_the_critic_before_the_first_actor_update(tmp_path, constant_pay):
    probe = Probe()  # after the warm-up: callbacks run in list order
    experiment = build_experiment(setup(tmp_path, iterations=1), [CriticWarmup(), probe])
    fresh_critic = copy.deepcopy(critic_of(experiment))
    fresh_actor = policy_model(experiment).role_state_dicts()
    experiment.run()

    batch, warm_critic = probe.batches[0], probe.critics[0]
    assert value_error(warm_critic, batch) < 0.4 * value_error(fresh_critic, batch)
    for role, state in fresh_actor.items():  # no actor weight moved during the warm-up
        assert_same(probe.actors[0][role], state)
    assert_same(team_critic_states(warm_critic), team_critic_states(fresh_critic))


def test_the_adversary_advantage_is_standardised_over_the_batch(tmp_path, constant_pay):
    probe = Probe()
    base = setup(tmp_path, iterations=1)
    experiment = build_experiment(base, [probe])
    experiment.run()
    algorithm, batch = experiment.algorithm, probe.batches[0]

    def advantage(standardise: bool) -> Tensor:
        algorithm.standardise = standardise
        return algorithm.process_batch(keys.GROUP, batch.clone()).get((keys.GROUP, "advantage"))

    raw, standardised = advantage(False), advantage(True)
    own = raw[..., ADV, :]
    torch.testing.assert_close(standardised[..., ADV, :], (own - own.mean()) / own.std())
    assert abs(float(own.mean())) > 0.01  # the raw one was not standardised already
    for team in (raw, standardised):  # the team's terms carry the adversary's advantage
        assert torch.equal(team[..., :ADV, :], team[..., ADV:, :].expand_as(team[..., :ADV, :]))


def test_stochastic_messages_are_drawn_replayed_and_fitted_by_the_adversary(tmp_path, constant_pay):
    probe = Probe()
    base = setup(tmp_path, iterations=2)
    stochastic = base.training.model_copy(update={"adversary_messages": "stochastic"})
    experiment = build_experiment(dataclasses.replace(base, training=stochastic), [probe])
    assert isinstance(experiment.losses[keys.GROUP], MessagePPOLoss)
    experiment.run()

    first = probe.batches[0]
    sent, log_prob = first.get(keys.MESSAGE), first.get(keys.MESSAGE_LOG_PROB)
    assert torch.equal(log_prob[..., :ADV], torch.zeros_like(log_prob[..., :ADV]))
    assert (log_prob[..., ADV] != 0).all()
    # the adversary's message was drawn: it differs from its mean for the same observations
    model = policy_model(experiment)
    with torch.no_grad():
        before = copy.deepcopy(model)
        before.load_role_state_dicts(probe.actors[0])
        mean = before.role_nets[ADVERSARY].encoder(first.get(keys.OBS)[..., ADV, :])
    assert (sent[..., ADV, :] - mean).abs().mean() > 0.1
    for minibatch in probe.minibatches:  # PPO replays what was sent, with its log-prob
        assert minibatch.get(keys.MESSAGE_SAMPLE).shape == minibatch.get(keys.MESSAGE).shape
        assert minibatch.get(keys.MESSAGE_LOG_PROB_COLLECTED)[..., ADV].abs().sum() > 0

    actor = model.role_state_dicts()
    assert_same(actor["cooperative"], probe.actors[0]["cooperative"])
    std_before = probe.actors[0][ADVERSARY]["message_log_std"]
    assert not torch.equal(actor[ADVERSARY]["message_log_std"], std_before)
