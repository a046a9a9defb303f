"""Name -> scenario class, so params and CLIs can refer to scenarios by name."""

from vmas.simulator.scenario import BaseScenario

from advcomm.scenarios import discovery, vip

SCENARIOS: dict[str, type[BaseScenario]] = {
    "discovery": discovery.Scenario,
    "vip": vip.Scenario,
}


def scenario_class(name: str) -> type[BaseScenario]:
    """Look a scenario up by name; an unknown name lists the known ones."""
    try:
        return SCENARIOS[name]
    except KeyError:
        raise ValueError(
            f"unknown scenario {name!r}; known scenarios: {', '.join(sorted(SCENARIOS))}"
        ) from None
