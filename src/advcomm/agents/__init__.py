"""Agent types (thesis 5.2) as TorchRL Transforms on the environment."""

from advcomm.agents.base import AgentType, agent_indices
from advcomm.agents.faulty import Faulty
from advcomm.agents.registry import AGENT_TYPES, make_agent_transform
from advcomm.agents.rewards import Cooperative, Disruptive, Malicious, SelfInterested

__all__ = [
    "AGENT_TYPES",
    "AgentType",
    "Cooperative",
    "Disruptive",
    "Faulty",
    "Malicious",
    "SelfInterested",
    "agent_indices",
    "make_agent_transform",
]
