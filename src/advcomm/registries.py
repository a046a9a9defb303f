"""Name -> class registries for scenarios, agent types, detectors and defences, resolved
lazily.

Entries are ``"module:attribute"`` strings until first looked up, so that listing or
checking names (params validation, table and report stages) imports neither torch nor
VMAS nor PyGOD. An extension adds one entry, a class or a ``"module:attribute"`` string:
``DETECTORS["norm"] = NormDetector``; params validation then accepts the name. Or it adds
one module and no entry: a name that is not registered is looked for as a plug-in, the
module ``<package>.<name>`` defining the registry's attribute (``advcomm.scenarios.<name>``
with a ``Scenario`` class, ``advcomm.detection.<name>`` with ``Detector``,
``advcomm.agents.<name>`` with ``Agent``, ``advcomm.defences.<name>`` with ``Defence``):
validation checks that the file exists, and it is imported the first time the name is
looked up.
"""

from __future__ import annotations

import importlib
import importlib.util
from collections.abc import Iterator, Mapping, MutableMapping
from pathlib import Path
from typing import Any


class LazyRegistry(MutableMapping[str, Any]):
    """A mapping whose string values are import paths, imported on first lookup; a name
    it lacks is looked for as the plug-in module ``<package>.<name>`` defining
    ``attribute``."""

    def __init__(self, kind: str, entries: Mapping[str, Any], package: str, attribute: str) -> None:
        self.kind = kind
        self._entries: dict[str, Any] = dict(entries)
        self.package = package
        self.attribute = attribute

    def _plugin_file(self, name: str) -> bool:
        """Whether ``<package>/<name>.py`` exists; a file check that imports nothing, so
        that validating a name loads no plug-in."""
        if not name.isidentifier():
            return False
        spec = importlib.util.find_spec(self.package)
        folders = spec.submodule_search_locations if spec else None
        return any((Path(folder) / f"{name}.py").is_file() for folder in folders or ())

    def _plugin(self, name: str) -> Any:
        """The plug-in module's own ``attribute``, registered under ``name``."""
        module = f"{self.package}.{name}"
        entry = getattr(importlib.import_module(module), self.attribute, None)
        if getattr(entry, "__module__", None) != module:  # absent, or imported from elsewhere
            raise KeyError(f"{module} defines no {self.attribute} of its own")
        self._entries[name] = entry
        return entry

    def __contains__(self, name: object) -> bool:
        return isinstance(name, str) and (name in self._entries or self._plugin_file(name))

    def __getitem__(self, name: str) -> Any:
        if name not in self:
            raise KeyError(name)
        if name not in self._entries:
            return self._plugin(name)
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
        if name not in self:
            raise ValueError(f"unknown {self.kind} {name!r}; known: {', '.join(sorted(self))}")
        return self[name]


SCENARIOS = LazyRegistry(
    "scenario",
    {
        "discovery": "advcomm.scenarios.discovery:Scenario",
        "vip": "advcomm.scenarios.vip:Scenario",
    },
    package="advcomm.scenarios",
    attribute="Scenario",
)

# Each built-in scenario's card (its Config and names) in a module free of torch and VMAS,
# for the stages that only validate params or name rows (advcomm.scenarios.cards).
SCENARIO_CARDS = LazyRegistry(
    "scenario card",
    {
        "discovery": "advcomm.scenarios.cards.discovery:Card",
        "vip": "advcomm.scenarios.cards.vip:Card",
    },
    package="advcomm.scenarios.cards",
    attribute="Card",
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
    package="advcomm.agents",
    attribute="Agent",
)

DETECTORS = LazyRegistry(
    "detector",
    {
        "dominant": "advcomm.detection.dominant:DominantDetector",
        "anomalydae": "advcomm.detection.anomalydae:AnomalyDAEDetector",
        "cola": "advcomm.detection.cola:CoLADetector",
        "ocgnn": "advcomm.detection.ocgnn:OCGNNDetector",
        "zscore": "advcomm.detection.zscore:ZScoreDetector",
    },
    package="advcomm.detection",
    attribute="Detector",
)

DEFENCES = LazyRegistry(
    "defence",
    {
        "none": "advcomm.defences.none:NoDefence",
        "filter": "advcomm.defences.filter:ScoreFilter",
        "filter_robust": "advcomm.defences.filter:RobustScoreFilter",
        "oracle": "advcomm.defences.oracle:Oracle",
        "median_aggregation": "advcomm.defences.median_aggregation:MedianAggregation",
        "ablation_ensemble": "advcomm.defences.ablation_ensemble:AblationEnsemble",
    },
    package="advcomm.defences",
    attribute="Defence",
)
