"""VMAS scenarios with communicating teams and optional adversarial agents.

Each scenario is one file defining ``Scenario`` (a ``vmas.simulator.scenario.BaseScenario``)
and its ``Config`` (a pydantic model of the scenario's keyword arguments).
"""

from advcomm.scenarios.registry import SCENARIOS, scenario_card, scenario_class

__all__ = ["SCENARIOS", "scenario_card", "scenario_class"]
