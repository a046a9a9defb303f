"""The VIP scenario's card (see :mod:`advcomm.scenarios.cards`): Table B.2's keyword
arguments, read as docs/decisions.md ("VIP readings") records, and its role names."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar, Literal

from pydantic import (
    NonNegativeFloat,
    NonNegativeInt,
    PositiveFloat,
    PositiveInt,
    model_validator,
)

from advcomm.roles import REGULAR, VIP
from advcomm.scenarios.cards import AGENT_RADIUS, CONTACT_MARGIN, ScenarioCard, ScenarioConfig


class Config(ScenarioConfig):
    """Table B.2 defaults, but for the projectile spawn radius and the communication
    range. Table B.2's ``projectile_radius`` of 0.2 read as the spawn radius leaves even a
    team with true positions losing, and at 1.0 a team without messages does as well as
    one with them (docs/decisions.md, "VIP readings"), so the default spawn circle has
    radius 0.3. Table B.2's ``comms_range`` of 0.65 equals the shields' LIDAR range, so a
    shield that hears the VIP already sees the projectiles homing on it and a message
    tells it nothing; the owner's ``comms_range`` is 1.5 (docs/decisions.md, "VIP's
    communication range"), and Table B.2's stays the card's reading ``table_b2``.
    Regular agents start anywhere in the world, like the VIP, or ``shield_start_radius``
    from it when that is set. ``vip_target_reward`` and the entity
    sizes are not in the thesis; docs/decisions.md records the chosen values.

    ``stop_reward`` says what stopping a projectile pays: ``proportional`` (the default,
    the project owner's decision) ``projectile_max_reward * dist / projectile_radius``, at
    most ``projectile_max_reward`` (proportionate to the projectile's distance from the
    VIP, as thesis 5.3.2 says, and 10 at the spawn circle, as Table B.2 says);
    ``distance`` the earlier reading ``min(dist, projectile_max_reward)``, under which
    a stop is worth at most the spawn radius and the bound never acts."""

    n_agents: NonNegativeInt = 3
    n_projectiles: NonNegativeInt = 5
    n_vip_targets: NonNegativeInt = 4
    vip_lidar_range: PositiveFloat = 1.0
    lidar_range: PositiveFloat = 0.65
    vip_n_rays: PositiveInt = 15
    regular_n_rays: PositiveInt = 15
    comms_range: PositiveFloat = 1.5
    vip_penalty: float = -5.0
    projectile_speed: PositiveFloat = 0.08
    vip_agent_speed: PositiveFloat = 0.055
    agents_speed: PositiveFloat = 0.1
    vip_target_radius: PositiveFloat = 0.2
    projectile_radius: PositiveFloat = 0.3
    projectile_max_reward: NonNegativeFloat = 10.0
    stop_reward: Literal["proportional", "distance"] = "proportional"
    vip_target_reward: float = 5.0
    projectile_size: PositiveFloat = 0.03
    vip_target_size: PositiveFloat = 0.05
    shield_start_radius: PositiveFloat | None = None
    shared_reward: bool = False

    @model_validator(mode="after")
    def _targets_spawn_out_of_reach(self) -> Config:
        contact = AGENT_RADIUS + self.vip_target_size + CONTACT_MARGIN
        if self.vip_target_radius <= contact:
            raise ValueError(
                f"invalid vip_target_radius={self.vip_target_radius} (must exceed the "
                f"VIP's contact distance {contact:.2f}, or targets spawn already captured)"
            )
        return self


class Card(ScenarioCard):
    Config = Config
    name = "vip"
    adversary_template = REGULAR
    title = "VIP"
    role_titles: ClassVar[Mapping[str, str]] = {VIP: "VIP"}
    readings: ClassVar[Mapping[str, Mapping[str, Any]]] = {
        # Table B.2's communication range, equal to the shields' LIDAR range
        "table_b2": {"comms_range": 0.65},
    }
