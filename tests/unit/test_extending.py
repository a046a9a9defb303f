"""The examples of docs/extending.md run as written: each plug-in module block is put
where its path comment says (in a temporary folder on its package's path, so the registry
finds it by name), then each usage block runs in a fresh namespace."""

import importlib
import sys
from pathlib import Path

import pytest

from advcomm.agents import AGENT_TYPES
from advcomm.detection import DETECTORS
from advcomm.params import ScenarioParams
from advcomm.registries import DEFENCES
from advcomm.scenarios import SCENARIOS
from docs_examples import module_blocks, params_section, usage_blocks


@pytest.fixture(autouse=True)
def clean_registries():
    saved = [dict(r) for r in (AGENT_TYPES, DETECTORS, SCENARIOS, DEFENCES)]
    yield
    for registry, before in zip((AGENT_TYPES, DETECTORS, SCENARIOS, DEFENCES), saved, strict=True):
        registry.clear()
        registry.update(before)


@pytest.fixture
def plugin_modules(tmp_path):
    """The page's modules on their packages' paths, as if added to src/advcomm/."""
    added = []
    for path, code in module_blocks().items():
        relative = Path(path).relative_to("src")
        package = importlib.import_module(".".join(relative.parent.parts))
        folder = tmp_path / relative.parent
        folder.mkdir(parents=True, exist_ok=True)
        (folder / relative.name).write_text(code)
        package.__path__.append(str(folder))
        added.append((package, str(folder), ".".join(relative.with_suffix("").parts)))
    yield
    for package, folder, module in added:
        package.__path__.remove(folder)
        sys.modules.pop(module, None)


def test_the_page_has_a_module_per_plugin_and_the_scenarios_params():
    assert sorted(module_blocks()) == [
        "src/advcomm/defences/norm_clip.py",
        "src/advcomm/detection/norm.py",
        "src/advcomm/scenarios/rendezvous.py",
    ]
    assert len(usage_blocks()) == 4  # agent type, detector, scenario, defence
    (name, section), *_ = params_section()["scenarios"].items()
    assert name == "rendezvous"
    ScenarioParams.model_validate(section)


@pytest.mark.parametrize("index", range(4), ids=["agent_type", "detector", "scenario", "defence"])
def test_example_runs(plugin_modules, index):
    block = usage_blocks()[index]
    exec(compile(block, "docs/extending.md", "exec"), {"__name__": "extending_example"})
