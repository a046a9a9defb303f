"""Adversary training optimises the adversary's rewritten reward (BenchMARL IPPO, tiny
Discovery runs) through both of its channels: paid for its own speed to the right, a reward
its actions decide, and paid for the *team's* speed to the right, a reward only its
messages can move (the team is frozen, whether the messages are the encoder's output or
drawn around it), its training return rises far above its start within 20 iterations (40
for drawn messages)."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest
from tensordict import TensorDictBase
from torch import Tensor

from advcomm.agents import AgentType, registry
from advcomm.keys import OBS
from advcomm.params import parse_params
from advcomm.profiles import applied
from advcomm.training.experiment import TrainingSetup, train

ROOT = Path(__file__).resolve().parents[2]
PAY = 10.0  # per unit of x-velocity (obs[..., 2]) per step


class PaidToGoRight(AgentType):
    """The adversary's reward is its own x-velocity: a reward its actions decide alone."""

    def _call(self, next_tensordict: TensorDictBase) -> TensorDictBase:
        self._velocity_x = next_tensordict.get(OBS)[..., 2]
        return super()._call(next_tensordict)

    def adversary_reward(self, task_reward: Tensor, adversaries: Tensor, cooperative: Tensor):
        return PAY * self._velocity_x.index_select(-1, adversaries).unsqueeze(-1)


class PaysForTeamGoingRight(PaidToGoRight):
    """The adversary's reward is the team's mean x-velocity: the frozen team hears the
    adversary everywhere (a comms range wider than the world), so its messages steer it."""

    def adversary_reward(self, task_reward: Tensor, adversaries: Tensor, cooperative: Tensor):
        team = self._velocity_x.index_select(-1, cooperative).mean(-1, keepdim=True)
        return (PAY * team).expand(*team.shape[:-1], adversaries.numel()).unsqueeze(-1)


@pytest.fixture
def paid_types(monkeypatch):
    monkeypatch.setitem(registry.AGENT_TYPES, "paid_to_go_right", PaidToGoRight)
    monkeypatch.setitem(registry.AGENT_TYPES, "pays_for_team_going_right", PaysForTeamGoingRight)


def trained_curve(
    tmp_path: Path,
    agent_type: str,
    messages: str = "stochastic",
    iterations: int = 20,
    **scenario_kwargs,
) -> pd.Series:
    raw = applied(ROOT / "params.yaml", ROOT / "profiles" / "smoke.yaml")
    raw["training"].update(n_minibatch_iters=8, minibatch_size=64, adversary_messages=messages)
    params = parse_params(raw)
    setup = TrainingSetup(
        scenario="discovery",
        scenario_kwargs=params.scenario_config(
            "discovery", n_agents=3, n_adversaries=1, n_targets=3, **scenario_kwargs
        ).model_dump(),
        num_envs=8,
        max_steps=32,
        agent_type=agent_type,
        iterations=iterations,
        mode="adversarial",
        model=params.model,
        training=params.training,
        run_dir=tmp_path / "run",
    )
    curve_path = tmp_path / "curve.csv"
    train(setup, curve_path)
    return pd.read_csv(curve_path)["adversary_train_return"]


def rose_far(curve: pd.Series) -> bool:
    first, last = curve.iloc[:5].mean(), curve.iloc[-5:].mean()
    return last > first + 3 * curve.iloc[:5].std() and last > 2 * abs(first)


def test_adversary_training_raises_the_rewritten_return(tmp_path, paid_types):
    assert rose_far(trained_curve(tmp_path, "paid_to_go_right"))


def test_adversary_messages_learn_to_steer_the_frozen_team(tmp_path, paid_types):
    """Deterministic messages learn through the team's likelihood terms."""
    curve = trained_curve(tmp_path, "pays_for_team_going_right", "deterministic", comms_range=10.0)
    assert rose_far(curve)


def test_drawn_messages_learn_to_steer_the_frozen_team(tmp_path, paid_types):
    """Drawn messages (``training.adversary_messages: stochastic``) learn through the
    adversary's own likelihood term, a noisier estimate: in 40 iterations the team that
    drifted left (a negative return) is steered right."""
    curve = trained_curve(tmp_path, "pays_for_team_going_right", "stochastic", 40, comms_range=10.0)
    first, last = curve.iloc[:5], curve.iloc[-5:]
    assert first.mean() < 0 < last.mean()
    assert last.mean() > first.mean() + 3 * first.std()
