"""Adversary training optimises the adversary's rewritten reward (BenchMARL IPPO, tiny
Discovery runs) through both of its channels: paid for its own speed to the right, a reward
its actions decide, and paid for the *team's* speed to the right, a reward only its
messages can move (the team is frozen), its training return rises far above its start
within 20 iterations."""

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


def trained_curve(tmp_path: Path, agent_type: str, **scenario_kwargs) -> pd.Series:
    raw = applied(ROOT / "params.yaml", ROOT / "profiles" / "smoke.yaml")
    raw["training"].update(n_minibatch_iters=8, minibatch_size=64)
    params = parse_params(raw)
    setup = TrainingSetup(
        scenario="discovery",
        scenario_kwargs=params.scenario_config(
            "discovery", n_agents=3, n_adversaries=1, n_targets=3, **scenario_kwargs
        ).model_dump(),
        num_envs=8,
        max_steps=32,
        agent_type=agent_type,
        iterations=20,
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
    assert rose_far(trained_curve(tmp_path, "pays_for_team_going_right", comms_range=10.0))
