"""Name -> agent type, so params and CLIs pick an agent type by name.

A new type is one ``AgentType`` subclass plus one entry here.
"""

from __future__ import annotations

from collections.abc import Sequence

from advcomm.agents.base import AgentType, agent_indices
from advcomm.agents.faulty import Faulty
from advcomm.agents.rewards import (
    Cooperative,
    Disruptive,
    Malicious,
    Omniscient,
    SelfInterested,
)
from advcomm.scenarios.base import CommsScenario

AGENT_TYPES: dict[str, type[AgentType]] = {
    "cooperative": Cooperative,
    "faulty": Faulty,
    "self_interested": SelfInterested,
    "disruptive": Disruptive,
    "malicious": Malicious,
    "omniscient": Omniscient,
}


def make_agent_transform(
    name: str, roles: Sequence[str], scenario: CommsScenario | None = None, **params
) -> AgentType:
    """The transform of agent type ``name``, acting on the ``'adversary'`` agents of ``roles``.

    ``params`` go to the type's constructor (e.g. ``fault_prob``, ``seed`` for faulty), after
    what the type takes from ``scenario`` (e.g. the faulty sensor's range).
    """
    try:
        agent_type = AGENT_TYPES[name]
    except KeyError:
        raise ValueError(
            f"unknown agent type {name!r}; known: {', '.join(sorted(AGENT_TYPES))}"
        ) from None
    cooperative, adversaries = agent_indices(roles)
    if scenario is not None and adversaries:
        params = {**agent_type.params_from_scenario(scenario), **params}
    return agent_type(adversaries=adversaries, cooperative=cooperative, **params)
