"""Name -> agent type, so params and CLIs pick an agent type by name.

A new type is one ``AgentType`` subclass plus one entry in :data:`AGENT_TYPES`
(:mod:`advcomm.registries`).
"""

from __future__ import annotations

from collections.abc import Sequence

from advcomm.agents.base import AgentType, agent_indices
from advcomm.registries import AGENT_TYPES
from advcomm.scenarios.base import CommsScenario


def make_agent_transform(
    name: str, roles: Sequence[str], scenario: CommsScenario | None = None, **params
) -> AgentType:
    """The transform of agent type ``name``, acting on the ``'adversary'`` agents of ``roles``.

    ``params`` go to the type's constructor (e.g. ``fault_prob``, ``seed`` for faulty), after
    what the type takes from ``scenario`` (e.g. the faulty sensor's range).
    """
    agent_type = AGENT_TYPES.require(name)
    cooperative, adversaries = agent_indices(roles)
    if scenario is not None and adversaries:
        params = {**agent_type.params_from_scenario(scenario), **params}
    return agent_type(adversaries=adversaries, cooperative=cooperative, **params)
