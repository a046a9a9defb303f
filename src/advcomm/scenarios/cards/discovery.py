"""Discovery's card (see :mod:`advcomm.scenarios.cards`): Table B.1's keyword arguments."""

from __future__ import annotations

from pydantic import PositiveFloat, PositiveInt, model_validator

from advcomm.scenarios.cards import ScenarioCard, ScenarioConfig


class Config(ScenarioConfig):
    """Table B.1 defaults; ``covering_range`` is VMAS Discovery's own default."""

    n_agents: PositiveInt = 5
    n_targets: PositiveInt = 10
    agents_per_target: PositiveInt = 2
    lidar_range: PositiveFloat = 0.35
    n_lidar_rays: PositiveInt = 15
    comms_range: PositiveFloat = 0.35
    covering_range: PositiveFloat = 0.25
    covering_rew_coeff: float = 10.0
    shared_reward: bool = False

    @model_validator(mode="after")
    def _enough_agents(self) -> Config:
        total = self.n_agents + self.n_adversaries
        if self.agents_per_target > total:
            raise ValueError(
                f"invalid agents_per_target={self.agents_per_target} "
                f"(more than the {total} agents in the scenario)"
            )
        return self


class Card(ScenarioCard):
    Config = Config
    name = "discovery"
