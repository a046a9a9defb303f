"""What is known of a scenario without building it: its keyword arguments and its names.

Params validation, the statistics and the report need a scenario's ``Config`` and how
tables name it and its roles, not its VMAS world. A card holds just that, in a module
that imports neither torch nor VMAS, so those stages start at once; the scenario class
inherits its card. A scenario without a card of its own (a plug-in) is its own card.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

from pydantic import BaseModel, ConfigDict, NonNegativeInt, PositiveFloat

from advcomm.roles import COOPERATIVE

AGENT_RADIUS = 0.05
# Entities are "in contact" within the sum of their radii plus this margin: VMAS's
# collision force keeps colliding bodies near that distance, never inside it.
CONTACT_MARGIN = 0.01


class ScenarioConfig(BaseModel):
    """Keyword arguments every scenario takes. Unknown keys are errors, not ignored."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    n_adversaries: NonNegativeInt = 0
    comms_range: PositiveFloat
    world_semidim: PositiveFloat = 1.0
    min_dist_between_entities: PositiveFloat = 0.2


class ScenarioCard:
    """A scenario's config model and names."""

    Config: ClassVar[type[ScenarioConfig]]
    name: ClassVar[str]
    # The team role whose body, sensors and (at the start of adversary training) policy
    # an adversary takes over: it passes for one of them.
    adversary_template: ClassVar[str] = COOPERATIVE
    # How reports name the scenario and its team roles ("<role title> messages" rows).
    title: ClassVar[str | None] = None
    role_titles: ClassVar[Mapping[str, str]] = {}
    # Named readings of the card's rules: task values that replace params' ``task`` when
    # ``scenarios.<s>.reading`` names one (another paper's table, say), so a reading the
    # defaults depart from stays one word away and is run, tested and measured as it is.
    readings: ClassVar[Mapping[str, Mapping[str, Any]]] = {}

    @classmethod
    def display_title(cls) -> str:
        return cls.title or cls.name.replace("_", " ").title()

    @classmethod
    def role_title(cls, role: str) -> str:
        return cls.role_titles.get(role, role.replace("_", " ").capitalize())
