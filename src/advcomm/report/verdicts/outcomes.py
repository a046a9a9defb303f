"""A comparison's outcome and a verdict's: three outcomes, and how several combine."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

SUPPORTED, CONTRADICTED, INCONCLUSIVE = "supported", "contradicted", "inconclusive"


@dataclass(frozen=True)
class Comparison:
    """A bootstrap interval and the side of ``boundary`` the claim puts it on: ``"<"``,
    ``">"``, or ``"≠"`` (a difference; never contradicted, as no equivalence margin is
    given). ``n_seeds``: how many training seeds its episodes pool (the fewest of its
    parts'), stated beside the interval (None where the label says it)."""

    label: str
    estimate: float
    low: float
    high: float
    claim: str
    boundary: float
    level: float
    n_seeds: int | None = None

    @property
    def outcome(self) -> str:
        above, below = self.low > self.boundary, self.high < self.boundary
        if self.claim == ">":
            return SUPPORTED if above else CONTRADICTED if below else INCONCLUSIVE
        if self.claim == "<":
            return SUPPORTED if below else CONTRADICTED if above else INCONCLUSIVE
        return SUPPORTED if above or below else INCONCLUSIVE

    def markdown(self) -> str:
        seeds = "" if self.n_seeds is None else f" (N = {self.n_seeds} seed(s))"
        return (
            f"{self.label} = {self.estimate:.4g}, {self.level:.0%} interval "
            f"[{self.low:.4g}, {self.high:.4g}]{seeds}, claim {self.claim} "
            f"{self.boundary:.4g}: {self.outcome}"
        )


def combine(outcomes: Iterable[str]) -> str:
    """All supported: supported; any contradicted: contradicted; else inconclusive."""
    found = list(outcomes)
    if CONTRADICTED in found:
        return CONTRADICTED
    return SUPPORTED if found and all(o == SUPPORTED for o in found) else INCONCLUSIVE


def either(outcomes: Iterable[str]) -> str:
    """An OR of claims: any supported: supported; all contradicted: contradicted."""
    found = list(outcomes)
    if SUPPORTED in found:
        return SUPPORTED
    return CONTRADICTED if found and all(o == CONTRADICTED for o in found) else INCONCLUSIVE


@dataclass(frozen=True)
class Verdict:
    hypothesis: str
    claim: str
    rule: str
    comparisons: tuple[Comparison, ...]
    aside: tuple[Comparison, ...] = field(default=())  # reported, not part of the outcome
    notes: tuple[str, ...] = field(default=())

    @property
    def outcome(self) -> str:
        return combine(c.outcome for c in self.comparisons)

    def markdown(self) -> str:
        lines = [
            f"- **{self.hypothesis}** ({self.claim}): **{self.outcome}**",
            f"  - Rule: {self.rule}",
        ]
        lines += [f"  - {c.markdown()}" for c in self.comparisons]
        if not self.comparisons:
            lines.append("  - No comparison could be made: the inputs hold none of its rows.")
        lines += [f"  - Beside the verdict: {c.markdown()}" for c in self.aside]
        lines += [f"  - {note}" for note in self.notes]
        return "\n".join(lines)
