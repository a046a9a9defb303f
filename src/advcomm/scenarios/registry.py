"""Scenario names, so params and CLIs can refer to scenarios by name (lazily resolved:
the entries live in :mod:`advcomm.registries`)."""

from vmas.simulator.scenario import BaseScenario

from advcomm.registries import SCENARIOS


def scenario_class(name: str) -> type[BaseScenario]:
    """Look a scenario up by name; an unknown name lists the known ones."""
    return SCENARIOS.require(name)
