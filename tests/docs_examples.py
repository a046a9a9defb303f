"""The code blocks of docs/extending.md, for the tests that run them.

A Python block whose first line is a path comment (``# src/advcomm/<package>/<name>.py``)
is a whole plug-in module, written to that path; the other Python blocks use what the
page defines. The YAML block is the new scenario's ``params.yaml`` section.
"""

from __future__ import annotations

import re
from pathlib import Path

import yaml

DOC = Path(__file__).resolve().parents[1] / "docs" / "extending.md"
MODULE_PATH = re.compile(r"# (src/advcomm/\w+/\w+\.py)\n")


def blocks(language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", DOC.read_text(), flags=re.S)


def module_blocks() -> dict[str, str]:
    """Repository path -> the module's code, for every plug-in module on the page."""
    found = {}
    for block in blocks("python"):
        path = MODULE_PATH.match(block)
        if path:
            found[path.group(1)] = block
    return found


def usage_blocks() -> list[str]:
    return [block for block in blocks("python") if not MODULE_PATH.match(block)]


def params_section() -> dict:
    """The page's ``params.yaml`` section (the YAML block)."""
    (block,) = blocks("yaml")
    return yaml.safe_load(block)
