"""Name -> class registries for scenarios, agent types and detectors, resolved lazily.

Entries are ``"module:attribute"`` strings until first looked up, so that listing or
checking names (params validation, table and report stages) imports neither torch nor
VMAS nor PyGOD. An extension adds one entry, a class or a ``"module:attribute"`` string:
``DETECTORS["norm"] = NormDetector``; params validation then accepts the name.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator, Mapping, MutableMapping
from typing import Any


class LazyRegistry(MutableMapping[str, Any]):
    """A mapping whose string values are import paths, imported on first lookup."""

    def __init__(self, kind: str, entries: Mapping[str, Any]) -> None:
        self.kind = kind
        self._entries: dict[str, Any] = dict(entries)

    def __getitem__(self, name: str) -> Any:
        entry = self._entries[name]
        if isinstance(entry, str):
            module, _, attribute = entry.partition(":")
            entry = getattr(importlib.import_module(module), attribute)
            self._entries[name] = entry
        return entry

    def __setitem__(self, name: str, value: Any) -> None:
        self._entries[name] = value

    def __delitem__(self, name: str) -> None:
        del self._entries[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._entries)

    def __len__(self) -> int:
        return len(self._entries)

    def require(self, name: str) -> Any:
        """The entry ``name``; an unknown name is a ``ValueError`` listing the known ones."""
        if name not in self._entries:
            raise ValueError(f"unknown {self.kind} {name!r}; known: {', '.join(sorted(self))}")
        return self[name]


SCENARIOS = LazyRegistry(
    "scenario",
    {
        "discovery": "advcomm.scenarios.discovery:Scenario",
        "vip": "advcomm.scenarios.vip:Scenario",
    },
)

AGENT_TYPES = LazyRegistry(
    "agent type",
    {
        "cooperative": "advcomm.agents.rewards:Cooperative",
        "faulty": "advcomm.agents.faulty:Faulty",
        "self_interested": "advcomm.agents.rewards:SelfInterested",
        "disruptive": "advcomm.agents.rewards:Disruptive",
        "malicious": "advcomm.agents.rewards:Malicious",
        "omniscient": "advcomm.agents.rewards:Omniscient",
    },
)

DETECTORS = LazyRegistry(
    "detector",
    {
        "dominant": "advcomm.detection.gnn:DominantDetector",
        "anomalydae": "advcomm.detection.gnn:AnomalyDAEDetector",
        "cola": "advcomm.detection.gnn:CoLADetector",
        "ocgnn": "advcomm.detection.gnn:OCGNNDetector",
        "zscore": "advcomm.detection.zscore:ZScoreDetector",
    },
)
