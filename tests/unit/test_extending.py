"""The examples of docs/extending.md run as written (each block in a fresh namespace)."""

import re
from pathlib import Path

import pytest

from advcomm.agents import AGENT_TYPES
from advcomm.detection import DETECTORS
from advcomm.scenarios import SCENARIOS

DOC = Path(__file__).resolve().parents[2] / "docs" / "extending.md"
BLOCKS = re.findall(r"```python\n(.*?)```", DOC.read_text(), flags=re.S)


@pytest.fixture(autouse=True)
def clean_registries():
    saved = [dict(r) for r in (AGENT_TYPES, DETECTORS, SCENARIOS)]
    yield
    for registry, before in zip((AGENT_TYPES, DETECTORS, SCENARIOS), saved, strict=True):
        registry.clear()
        registry.update(before)


def test_the_page_has_one_example_per_extension():
    assert len(BLOCKS) == 3


@pytest.mark.parametrize("block", BLOCKS, ids=["agent_type", "detector", "scenario"])
def test_example_runs(block):
    exec(compile(block, str(DOC), "exec"), {"__name__": "extending_example"})
