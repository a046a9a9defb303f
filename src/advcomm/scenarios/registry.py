"""Scenario names, so params and CLIs can refer to scenarios by name (lazily resolved:
the entries live in :mod:`advcomm.registries`)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from advcomm.registries import SCENARIO_CARDS, SCENARIOS

if TYPE_CHECKING:
    from vmas.simulator.scenario import BaseScenario

    from advcomm.scenarios.cards import ScenarioCard


def scenario_class(name: str) -> type[BaseScenario]:
    """Look a scenario up by name; an unknown name lists the known ones."""
    return SCENARIOS.require(name)


def scenario_card(name: str) -> type[ScenarioCard]:
    """The config model and names of scenario ``name``, without importing VMAS where it has
    a card of its own (the built-in ones; an extension that replaces one of those replaces
    its card too); otherwise the scenario class, its own card."""
    if name in SCENARIO_CARDS:
        return SCENARIO_CARDS[name]
    return SCENARIOS.require(name)
