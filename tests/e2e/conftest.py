"""What the end-to-end tests share: a throw-away copy of this checkout to run DVC in."""

import subprocess
from collections.abc import Callable
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def scratch_copy() -> Callable[[Path, dict], Path]:
    """``make(dest, env)``: this checkout with its uncommitted edits, at ``dest``, with the
    smoke profile applied to its params (``tools/scratch_copy.sh``)."""

    def make(dest: Path, env: dict) -> Path:
        script = str(ROOT / "tools" / "scratch_copy.sh")
        subprocess.run([script, str(dest), "profiles/smoke.yaml"], check=True, env=env, timeout=300)
        return dest

    return make
