"""Per hypothesis, the comparisons the thesis makes, tested on our per-episode numbers.

Every comparison is a percentile bootstrap interval (95%, 2000 resamples, seeded) of a
difference of means or of an AUC, with three outcomes: *supported* (the interval lies on
the claimed side of its boundary), *contradicted* (it lies wholly on the other side) and
*inconclusive* (it holds the boundary). A verdict made of several comparisons is
supported if all are, contradicted if any is, inconclusive otherwise. Each verdict states
its rule, its intervals and its outcome, so a reader can check it and a changed number
changes the verdict (tested). docs/decisions.md ("Verdicts") says why each rule is so.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

import numpy as np
import pandas as pd

from advcomm.evaluation.roles import TYPE_LABELS
from advcomm.evaluation.tables import MULTI_RUN
from advcomm.report.over_seeds import Bootstrap, probability_of_improvement
from advcomm.validation import InputFileError

SUPPORTED, CONTRADICTED, INCONCLUSIVE = "supported", "contradicted", "inconclusive"
# "Not lower" allows a drop of less than this many standard deviations of the team's
# per-episode reward without filtering (a non-inferiority margin; docs/decisions.md).
NON_INFERIORITY_SD = 0.5
CHANCE_AUC = 0.5
STATISTICS = ("autocorrelation", "entropy")
FAULTY_ROW = "Faulty messages"
OTHER_ROWS = ("Self-interested messages", "Disruptive messages", "Malicious messages")
WITH, WITHOUT = "With filtering", "Without filtering"
SHORT = {WITH: "w/ filter", WITHOUT: "w/o filter"}


def resample_weights(seeds: np.ndarray, resamples: int, rng: np.random.Generator) -> np.ndarray:
    """``[resamples, episodes]``: how often each episode appears in each resample.

    Seeds are drawn with replacement first, then episodes within each drawn seed, so the
    episodes of several training seeds pool without being taken as independent; with one
    seed this is the plain bootstrap over episodes.
    """
    labels, index = np.unique(seeds, return_inverse=True)
    members = [np.flatnonzero(index == k) for k in range(len(labels))]
    chosen = rng.integers(0, len(labels), size=(resamples, len(labels)))
    weights = np.zeros((resamples, len(seeds)))
    for slot in range(len(labels)):
        for k, episodes in enumerate(members):
            rows = np.flatnonzero(chosen[:, slot] == k)
            picks = rng.choice(episodes, size=(len(rows), len(episodes)))
            np.add.at(weights, (rows[:, None], picks), 1)
    return weights


class Estimator(Protocol):
    @property
    def seeds(self) -> np.ndarray:
        """The training seed of each episode."""

    def estimate(self) -> float:
        """The value on the data as observed."""

    def resample(self, rng: np.random.Generator, resamples: int) -> np.ndarray:
        """The value on each of ``resamples`` bootstrap resamples of the episodes."""


@dataclass(frozen=True)
class EpisodeMean:
    """The mean over episodes of one value per episode (a statistic, a reward)."""

    values: np.ndarray
    seeds: np.ndarray

    def estimate(self) -> float:
        return float(self.values.mean())

    def resample(self, rng: np.random.Generator, resamples: int) -> np.ndarray:
        weights = resample_weights(self.seeds, resamples, rng)
        return weights @ self.values / weights.sum(axis=1)


@dataclass(frozen=True)
class PooledAUC:
    """The agent-level AUC over every window of the resampled episodes, from per-episode
    pair counts (:func:`advcomm.evaluation.detection.auc_pairs`): exact, and fast enough
    for thousands of resamples. Pairs across two seeds are not counted (each seed's
    windows are ranked among themselves)."""

    seeds: np.ndarray  # [E]
    pairs: np.ndarray  # [E, E]: correctly ranked (adversary of i, team of j) pairs
    possible: np.ndarray  # [E, E]: adversary windows of i times team windows of j

    @classmethod
    def of(cls, counts: pd.DataFrame, pairs: pd.DataFrame) -> PooledAUC:
        counts = counts.sort_values(["seed", "episode"])
        position = {key: i for i, key in enumerate(zip(counts.seed, counts.episode, strict=True))}
        matrix = np.zeros((len(position), len(position)))
        try:
            rows, cols = (
                [position[key] for key in zip(pairs.seed, pairs[column], strict=True)]
                for column in ("episode_adversary", "episode_team")
            )
        except KeyError as err:
            raise InputFileError(f"AUC pair counts name an episode with no counts: {err}") from None
        matrix[rows, cols] = pairs["pairs"].to_numpy(float)
        seeds = counts.seed.to_numpy()
        same_seed = seeds[:, None] == seeds[None, :]
        windows = np.outer(counts.adversary_windows, counts.team_windows)
        return cls(seeds, matrix, windows * same_seed)

    def _auc(self, weights: np.ndarray) -> np.ndarray:
        correct = np.einsum("bi,ij,bj->b", weights, self.pairs, weights)
        return correct / np.einsum("bi,ij,bj->b", weights, self.possible, weights)

    def estimate(self) -> float:
        return float(self._auc(np.ones((1, len(self.seeds))))[0])

    def resample(self, rng: np.random.Generator, resamples: int) -> np.ndarray:
        return self._auc(resample_weights(self.seeds, resamples, rng))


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


def compare(
    label: str,
    parts: Mapping[str, Estimator],
    statistic: Callable[..., np.ndarray],
    claim: str,
    boundary: float,
    bootstrap: Bootstrap,
) -> Comparison:
    """``statistic`` (keywords: ``parts``' names) with its bootstrap interval; each part
    is resampled on its own, in the order given, from one generator seeded afresh."""
    rng = np.random.default_rng(bootstrap.seed)
    draws = {name: part.resample(rng, bootstrap.resamples) for name, part in parts.items()}
    tail = 50 * (1 - bootstrap.level)
    low, high = np.percentile(statistic(**draws), [tail, 100 - tail])
    estimate = statistic(**{name: part.estimate() for name, part in parts.items()})
    fewest_seeds = min(len(np.unique(part.seeds)) for part in parts.values())
    return Comparison(
        label,
        float(estimate),
        float(low),
        float(high),
        claim,
        boundary,
        bootstrap.level,
        fewest_seeds,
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


def difference(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a - b


def _mean(frame: pd.DataFrame, column: str, what: str) -> EpisodeMean:
    if frame.empty:
        raise InputFileError(f"no per-episode values for {what}")
    return EpisodeMean(frame[column].to_numpy(float), frame["seed"].to_numpy())


def _row(stats: pd.DataFrame, row: str, column: str) -> EpisodeMean:
    return _mean(stats[stats.row == row], column, f"{row!r} ({column})")


def _short(row: str) -> str:
    return row.removesuffix(" messages")


def h1(stats: pd.DataFrame, team_rows: Sequence[str], bootstrap: Bootstrap) -> Verdict:
    """Faulty messages: lower autocorrelation and higher entropy than every team row."""
    comparisons = tuple(
        compare(
            f"{column}, Faulty − {_short(row)}",
            {"a": _row(stats, FAULTY_ROW, column), "b": _row(stats, row, column)},
            difference,
            claim,
            0.0,
            bootstrap,
        )
        for row in team_rows
        for column, claim in zip(STATISTICS, ("<", ">"), strict=True)
    )
    return Verdict(
        "H1",
        "faulty messages are not temporally coherent",
        "for every team row, faulty − team is below 0 for autocorrelation and above 0 for "
        "entropy (differences of per-episode means, each group resampled on its own).",
        comparisons,
    )


def h2(stats: pd.DataFrame, team_row: str, bootstrap: Bootstrap) -> Verdict:
    """Each other type's statistics differ from the team's, and by less than faulty's."""
    comparisons = []
    for row in (r for r in OTHER_ROWS if r in set(stats.row)):
        kind = _short(row)
        for column in STATISTICS:
            parts = {
                "team": _row(stats, team_row, column),
                "kind": _row(stats, row, column),
                "faulty": _row(stats, FAULTY_ROW, column),
            }
            comparisons.append(
                compare(
                    f"{column}, {kind} − team",
                    {"a": parts["kind"], "b": parts["team"]},
                    difference,
                    "≠",
                    0.0,
                    bootstrap,
                )
            )
            comparisons.append(
                compare(
                    f"{column}, |Faulty − team| − |{kind} − team|",
                    parts,
                    lambda team, kind, faulty: np.abs(faulty - team) - np.abs(kind - team),
                    ">",
                    0.0,
                    bootstrap,
                )
            )
    return Verdict(
        "H2",
        "other non-cooperative messages are coherent but measurably different",
        "for self-interested, disruptive and malicious messages, both statistics' "
        f"difference from the team ({team_row}) has an interval excluding 0 "
        "(a difference cannot be contradicted without an equivalence margin, so one "
        "holding 0 is inconclusive), and |faulty − team| − |type − team| is above 0.",
        tuple(comparisons),
    )


def h3(
    counts: pd.DataFrame, pairs: pd.DataFrame, rates: pd.DataFrame, bootstrap: Bootstrap
) -> Verdict:
    """The temporal detector's agent-level AUC is above chance for every type."""

    def auc(agent_type: str, detector: str) -> PooledAUC:
        def pick(frame: pd.DataFrame) -> pd.DataFrame:
            return frame[(frame.agent_type == agent_type) & (frame.detector == detector)]

        if pick(counts).empty:
            raise InputFileError(f"no AUC counts for {agent_type} ({detector})")
        return PooledAUC.of(pick(counts), pick(pairs))

    comparisons, aside, notes = [], [], []
    for agent_type in counts[counts.detector == "temporal"].agent_type.unique():
        label = TYPE_LABELS.get(agent_type, agent_type)
        temporal = auc(agent_type, "temporal")
        comparisons.append(
            compare(f"{label}: AUC", {"auc": temporal}, lambda auc: auc, ">", CHANCE_AUC, bootstrap)
        )
        if ((counts.agent_type == agent_type) & (counts.detector == "spatial_w1")).any():
            aside.append(
                compare(
                    f"{label}: AUC temporal − spatial-only (W=1)",
                    {"a": temporal, "b": auc(agent_type, "spatial_w1")},
                    difference,
                    ">",
                    0.0,
                    bootstrap,
                )
            )
        rule = rates[
            (rates.agent_type == agent_type)
            & (rates.detector == "temporal")
            & (rates["rule"] == "mean_std")
        ]
        notes += [
            f"{label}: the thesis rule flags TPR {r.tpr:.2f} vs FPR {r.fpr:.2f} of windows."
            for r in rule.itertuples()
        ]
    return Verdict(
        "H3",
        "temporal-graph anomaly scores separate adversaries",
        "for every type, the temporal detector's agent-level AUC (|score − step mean|, "
        f"adversary vs team windows) has an interval above {CHANCE_AUC}; the AUC is "
        "recomputed on every resample of episodes. The temporal vs W=1 comparison and "
        "the rule's TPR/FPR are reported beside it, not part of the outcome.",
        tuple(comparisons),
        tuple(aside),
        tuple(notes),
    )


def improvement(
    label: str, better: pd.DataFrame, worse: pd.DataFrame, column: str, bootstrap: Bootstrap
) -> Comparison:
    """P(an episode of ``better`` beats one of ``worse`` on ``column``), stratified by
    seed (:func:`advcomm.report.over_seeds.probability_of_improvement`), claim > 0.5."""
    seeds = sorted(set(better.seed))
    if seeds != sorted(set(worse.seed)):
        raise InputFileError(f"{label}: the two sides come from different seeds")

    def by_seed(frame: pd.DataFrame) -> list[np.ndarray]:
        return [frame[frame.seed == seed][column].to_numpy(float) for seed in seeds]

    p = probability_of_improvement(by_seed(better), by_seed(worse), bootstrap)
    return Comparison(f"P({label})", p.estimate, p.low, p.high, ">", 0.5, p.level, p.n_seeds)


@dataclass(frozen=True)
class FilterEffect:
    """With the filter vs without: the adversary's reward lower, the team's not lower and
    higher, and the probabilities of improvement of both."""

    adversary_lower: Comparison
    team_not_lower: Comparison
    team_higher: Comparison
    improvements: tuple[Comparison, Comparison]


def _filter_effect(label: str, frame: pd.DataFrame, bootstrap: Bootstrap) -> FilterEffect:
    on, off = frame[frame.filtering == WITH], frame[frame.filtering == WITHOUT]
    parts = {
        side: {
            "a": _mean(on, side, f"{label} with filtering ({side})"),
            "b": _mean(off, side, f"{label} without filtering ({side})"),
        }
        for side in ("adversarial", "cooperative")
    }
    margin = NON_INFERIORITY_SD * float(off.cooperative.std(ddof=1))
    adversary = compare(
        f"{label}: adversary reward, with − without filter",
        parts["adversarial"],
        difference,
        "<",
        0.0,
        bootstrap,
    )
    team = f"{label}: team reward, with − without filter"
    improvements = (
        improvement(
            f"{label}: adversary reward without filter > with", off, on, "adversarial", bootstrap
        ),
        improvement(
            f"{label}: team reward with filter > without", on, off, "cooperative", bootstrap
        ),
    )
    return FilterEffect(
        adversary,
        compare(team, parts["cooperative"], difference, ">", -margin, bootstrap),
        compare(team, parts["cooperative"], difference, ">", 0.0, bootstrap),
        improvements,
    )


NOT_LOWER_RULE = (
    "the team's reward is *not lower* when the interval of with − without lies above "
    f"−{NON_INFERIORITY_SD} standard deviations of its per-episode reward without "
    "filtering (a non-inferiority margin), and lower when it lies wholly below it"
)


def h4(returns: pd.DataFrame, bootstrap: Bootstrap) -> Verdict:
    """With filtering, every type's adversary earns less and the team not less."""
    comparisons, aside, notes = [], [], []
    for run in returns.run.unique():
        label = TYPE_LABELS.get(run, run)
        effect = _filter_effect(label, returns[returns.run == run], bootstrap)
        comparisons += [effect.adversary_lower, effect.team_not_lower]
        aside += [effect.team_higher, *effect.improvements]
        notes.append(
            f"{label}, the thesis's lenient reading (adversary lower OR team higher): "
            f"{either([effect.adversary_lower.outcome, effect.team_higher.outcome])}."
        )
    return Verdict(
        "H4",
        "filtering by score reduces the adversaries' impact",
        "for every type, with − without filtering is below 0 for the adversary's reward, "
        f"and {NOT_LOWER_RULE}. The lenient reading and the probabilities of improvement "
        "are shown beside it.",
        tuple(comparisons),
        tuple(aside),
        tuple(notes),
    )


def h5(stats: pd.DataFrame, returns: pd.DataFrame, team_row: str, bootstrap: Bootstrap) -> Verdict:
    """The omniscient adversary's messages are closer to the team's than the malicious
    one's, and under the filter it earns more than the malicious one but less than the
    malicious one without the filter."""
    comparisons = [
        compare(
            f"{column}, |Malicious − team| − |Omniscient − team|",
            {
                "team": _row(stats, team_row, column),
                "omniscient": _row(stats, "Omniscient messages", column),
                "malicious": _row(stats, "Malicious messages", column),
            },
            lambda team, omniscient, malicious: (
                np.abs(malicious - team) - np.abs(omniscient - team)
            ),
            ">",
            0.0,
            bootstrap,
        )
        for column in STATISTICS
    ]

    def episodes(run: str, side: str) -> pd.DataFrame:
        return returns[(returns.run == run) & (returns.filtering == side)]

    def reward(run: str, side: str) -> EpisodeMean:
        return _mean(episodes(run, side), "adversarial", f"{run} {side.lower()}")

    aside = []
    for (run_a, side_a), (run_b, side_b) in (
        (("omniscient", WITH), ("malicious", WITH)),
        (("malicious", WITHOUT), ("omniscient", WITH)),
    ):
        a, b = f"{run_a.capitalize()} {SHORT[side_a]}", f"{run_b.capitalize()} {SHORT[side_b]}"
        comparisons.append(
            compare(
                f"adversary reward, {a} − {b}",
                {"a": reward(run_a, side_a), "b": reward(run_b, side_b)},
                difference,
                ">",
                0.0,
                bootstrap,
            )
        )
        aside.append(
            improvement(
                f"adversary reward, {a} > {b}",
                episodes(run_a, side_a),
                episodes(run_b, side_b),
                "adversarial",
                bootstrap,
            )
        )
    return Verdict(
        "H5",
        "an adversary that knows the filter adapts but stays limited",
        "for both statistics, the omniscient messages' distance from the team's "
        f"({team_row}) is smaller than the malicious ones' (interval of "
        "the gap above 0), and the adversary's reward orders malicious w/ filter < "
        "omniscient w/ filter < malicious w/o filter (both differences above 0). The "
        "probabilities of improvement are shown beside it.",
        tuple(comparisons),
        tuple(aside),
    )


def h6(
    returns: pd.DataFrame, multi_rates: pd.DataFrame, n_cooperative: int, bootstrap: Bootstrap
) -> Verdict:
    """At every number of adversaries, filtering lowers theirs and not the team's reward."""
    multi = returns[returns.run == MULTI_RUN]
    comparisons, aside = [], []
    for k in sorted(multi.adversaries.unique()):
        effect = _filter_effect(f"{k} adversaries", multi[multi.adversaries == k], bootstrap)
        comparisons += [effect.adversary_lower, effect.team_not_lower]
        aside += effect.improvements
    thesis_rule = multi_rates[multi_rates["rule"] == "mean_std"]
    notes = tuple(
        f"{r.adversaries} adversaries{' (majority)' if r.adversaries > n_cooperative else ''}: "
        f"the thesis rule flags TPR {r.tpr:.2f} vs FPR {r.fpr:.2f}."
        for r in thesis_rule.itertuples()
    )
    return Verdict(
        "H6",
        "filtering works even when adversaries dominate",
        "at every number of adversaries k, with − without filtering is below 0 for the "
        f"adversaries' reward, and {NOT_LOWER_RULE}. The probabilities of improvement "
        "and TPR/FPR are reported beside it.",
        tuple(comparisons),
        tuple(aside),
        notes,
    )


def training_curve_path(data_root: Path, scenario: str, agent_type: str, seed: int) -> Path:
    """The curve a training stage writes for a seed (``cooperative``: the team's)."""
    folder = "coop" if agent_type == "cooperative" else f"adv/{agent_type}"
    return data_root / scenario / folder / f"seed_{seed}" / "curve.csv"


# The adversary's training (rewritten) return first; the task return if a curve lacks it.
LEARNING_COLUMNS = ("adversary_train_return", "adversary_task_return")
LEARNING_WINDOW = 10


@dataclass(frozen=True)
class Learning:
    """Did an adversary's training curve rise: last window's mean above the first's by
    more than two standard errors of the difference?"""

    agent_type: str
    seed: int
    column: str
    iterations: int
    window: int
    first_mean: float
    last_mean: float
    se: float

    @property
    def difference(self) -> float:
        return self.last_mean - self.first_mean

    @property
    def outcome(self) -> str:
        if self.window < 2:
            return "too short to test"
        return "rose" if self.difference > 2 * self.se else "did not rise"


def learning(
    agent_type: str, curve: pd.DataFrame, seed: int, columns: Sequence[str] = LEARNING_COLUMNS
) -> Learning:
    """The first and last ``LEARNING_WINDOW`` iterations, or thirds under twice that, of the
    first of ``columns`` the curve has (the team's curve is read with its own column)."""
    column = next((c for c in columns if c in curve.columns), None)
    if column is None:
        raise InputFileError(f"{agent_type} curve has none of the columns {tuple(columns)}")
    values = curve[column].dropna().to_numpy(float)
    n = len(values)
    window = LEARNING_WINDOW if n >= 2 * LEARNING_WINDOW else n // 3
    if window < 2:
        nan = float("nan")
        return Learning(agent_type, seed, column, n, window, nan, nan, nan)
    first, last = values[:window], values[-window:]
    se = float(np.sqrt(first.var(ddof=1) / window + last.var(ddof=1) / window))
    return Learning(
        agent_type, seed, column, n, window, float(first.mean()), float(last.mean()), se
    )


def learning_table(results: Sequence[Learning]) -> pd.DataFrame:
    return pd.DataFrame(
        [
            {
                "agent_type": r.agent_type,
                "seed": r.seed,
                "column": r.column,
                "iterations": r.iterations,
                "window": r.window,
                "first_mean": r.first_mean,
                "last_mean": r.last_mean,
                "difference": r.difference,
                "se_difference": r.se,
                "outcome": r.outcome,
            }
            for r in results
        ]
    )
