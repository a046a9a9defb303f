"""The committed CPU run (docs/results/cpu/): what a checkout with no results can show.

A fresh checkout has no ``reports/``, and rebuilding one table on the thesis profile trains
for days on a CPU; `make table-6.N`, `make figure-6.N` and `make reproduce` point at this
run instead, labelled with the commit and profile its RUN.md records (never hard-coded, so
a remade run relabels itself).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from readme_results import ResultsError, run_facts

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "docs" / "results" / "cpu"
PROFILE = re.compile(r"on `(profiles/[^`]+)`\s+merged onto")


@dataclass(frozen=True)
class CommittedRun:
    """The facts of RUN.md that a reader needs to judge what they are looking at."""

    folder: Path
    commit: str
    profile: str
    wall: str

    def label(self) -> str:
        return f"the committed CPU run (commit {self.commit}, profile {self.profile})"

    def faster_target(self) -> str:
        """`make reproduce-cpu`, with the wall time its committed run measured."""
        return (
            f"make reproduce-cpu, the whole DAG on {self.profile}: {self.wall} measured "
            f"({shown(self.folder / 'RUN.md')})"
        )


def shown(path: Path) -> Path:
    """``path`` as a reader in the checkout types it."""
    return path.relative_to(ROOT) if path.is_relative_to(ROOT) else path


def committed_run(folder: Path = RESULTS) -> CommittedRun:
    """Read RUN.md; a missing file or field is a ``ResultsError``."""
    try:
        text = (folder / "RUN.md").read_text()
    except FileNotFoundError as missing:
        raise ResultsError(f"{missing.filename} is missing") from None
    facts = run_facts(text)
    profile = PROFILE.search(text)
    if profile is None:
        raise ResultsError(f"{folder / 'RUN.md'} names no profile ({PROFILE.pattern!r})")
    return CommittedRun(folder, facts["commit"], profile.group(1), facts["wall"])
