"""Which defence helps the team, and how much of the oracle's gain does it recover? The
defences stage plays every attack's seeded evaluation episodes once per defence
(``reports/scenarios/<s>/defences/<defence>/seed_<k>.csv``); here each defence's episode
is paired with the same episode under no defence, on the bootstrap of the verdicts
(:mod:`advcomm.report.verdicts.estimators`: seeds, then episodes within them).

Per attack and defence: the team's return per agent with its interval, the paired change
(defence − none), the paired probability that the defence's episode beats its partner,
the paired change of the adversary's return, and, where the oracle ran and gained, the
share of its gain the defence recovers, per draw the mean change over the oracle's from
the same draws. The attack ``none`` (no adversary) gives the price of robustness. Each
attacker trained against a defence is also set against the malicious agent it was trained
from, under that defence (:class:`Adaptation`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np
import pandas as pd

from advcomm.adaptive import ADAPTIVE_AGENT_TYPE
from advcomm.evaluation.defence_rows import COLUMNS
from advcomm.report.csv_input import read_checked
from advcomm.report.over_seeds import Bootstrap
from advcomm.report.verdicts.estimators import (
    EpisodeMean,
    Pairs,
    episode_mean,
    resample_weights,
    single,
)
from advcomm.report.verdicts.outcomes import Comparison
from advcomm.seed_layout import seed_entry
from advcomm.validation import InputFileError

FOLDER = "defences"  # under reports/scenarios/<s>/, one folder per defence
NUMBERS = ("adversaries", "seed", "episode", "cooperative", "cooperative_total")
BASELINE, CEILING = "none", "oracle"  # the defence every other is paired with; the best one
NO_ATTACK = "none"  # the team alone: what each defence costs it
COLUMN, ADVERSARY = "cooperative", "adversarial"


def played(frame: pd.DataFrame, attack: str, adversaries: int) -> pd.DataFrame:
    """A defence's episodes of one attack with ``adversaries`` of its agents."""
    return frame[(frame["attack"] == attack) & (frame["adversaries"] == adversaries)]


def read_seed(path: Path, defence: str, seed: int) -> pd.DataFrame:
    """One seed's CSV of one defence; rows of another defence or seed, none at all, or an
    attacked episode without the adversary's return are one line naming the file."""
    frame = read_checked(path, COLUMNS, NUMBERS)
    if frame.empty:
        raise InputFileError(f"{path}: no episodes")
    if set(frame["defence"]) != {defence} or set(frame["seed"]) != {seed}:
        raise InputFileError(f"{path}: rows of another defence or seed than {defence}, {seed}")
    attacked = frame.loc[frame["adversaries"] > 0, ADVERSARY]
    if not np.isfinite(pd.to_numeric(attacked, errors="coerce").to_numpy(float)).all():
        raise InputFileError(f"{path}: attacked episodes without a finite {ADVERSARY} return")
    return frame


def read_scenario(
    scenario_folder: Path, defences: Sequence[str], seeds: Sequence[int]
) -> dict[str, pd.DataFrame] | None:
    """Defence -> every seed's episodes, stacked; None when the stage has not run for the
    scenario (no ``defences`` folder), while a folder missing a seed's CSV is an error."""
    folder = scenario_folder / FOLDER
    if not folder.is_dir():
        return None
    return {
        defence: pd.concat(
            [
                read_seed(seed_entry(folder / defence, seed, ".csv"), defence, seed)
                for seed in seeds
            ],
            ignore_index=True,
        )
        for defence in defences
    }


@dataclass(frozen=True)
class GainShare:
    """The mean over episodes of a defence's paired change over the mean of the oracle's
    (same episodes, same order): an estimator for :func:`single` whose resamples weight
    both by the same draws."""

    change: np.ndarray
    ceiling: np.ndarray
    seeds: np.ndarray

    def estimate(self) -> float:
        return float(self.change.mean() / self.ceiling.mean())

    def resample(self, rng: np.random.Generator, resamples: int) -> np.ndarray:
        weights = resample_weights(self.seeds, resamples, rng)
        with np.errstate(divide="ignore", invalid="ignore"):
            draws = (weights @ self.change) / (weights @ self.ceiling)
        return draws[np.isfinite(draws)]  # a draw where the oracle's mean change is 0 has none


@dataclass(frozen=True)
class Defended:
    """One defence against no defence on one attack's seeded episodes."""

    defence: str
    team: Comparison  # the team's return per agent under the defence, with its interval
    change: Comparison  # defence − none on the team's return, paired
    improvement: Comparison  # P(defence > none in the same episode)
    adversary: Comparison | None  # defence − none on the adversary's return (if any)
    share: Comparison | None  # of the oracle's gain (when it ran and gained; not its own)


@dataclass(frozen=True)
class Attack:
    attack: str
    adversaries: int
    baseline: Comparison  # the team's return under no defence
    defended: tuple[Defended, ...]
    n_seeds: int
    episodes: tuple[int, int]  # the fewest and the most episodes of a seed

    @property
    def label(self) -> str:
        return "no adversary" if self.attack == NO_ATTACK else f"{self.attack} ×{self.adversaries}"

    @property
    def oracle(self) -> Defended | None:
        return next((d for d in self.defended if d.defence == CEILING), None)


@dataclass(frozen=True)
class WorstCase:
    """A defence's lowest team return over every attack (not the no-adversary row, which
    is its price of robustness), the attack that gives it, and there its paired change
    against none (None for none itself): what a user can count on whatever attacks."""

    defence: str
    attack: Attack
    team: Comparison
    change: Comparison | None


def worst_cases(attacks: Sequence[Attack]) -> tuple[WorstCase, ...]:
    """None's worst case, then each defence's, in the table's column order; none without
    an attack."""
    attacked = [a for a in attacks if a.adversaries > 0]
    if not attacked:
        return ()
    lowest = min(attacked, key=lambda a: a.baseline.estimate)
    found = [WorstCase(BASELINE, lowest, lowest.baseline, None)]
    for column, _ in enumerate(attacked[0].defended):
        attack = min(attacked, key=lambda a: a.defended[column].team.estimate)
        own = attack.defended[column]
        found.append(WorstCase(own.defence, attack, own.team, own.change))
    return tuple(found)


# what is said where no deployable defence's worst case is above the baseline's
NOTHING_ABOVE_BASELINE = f"no deployable defence's worst case is above {BASELINE}'s"


def best_worst_case(cases: Sequence[WorstCase]) -> WorstCase | None:
    """The deployable defence (none among them, the oracle not) whose worst case is the
    highest."""
    deployable = [c for c in cases if c.defence != CEILING]
    return max(deployable, key=lambda c: c.team.estimate) if deployable else None


@dataclass(frozen=True)
class Adaptation:
    """What training against a defence bought its attacker: under that defence, the
    team's return against the adaptive attacker less that against the malicious agent it
    was trained from, on the same episodes. Below 0: it learned to hurt the defended team
    more. The rise test reads its training curve, which starts where the malicious agent
    stopped; this compares the two policies themselves on the deployed defence."""

    defence: str
    attack: str
    change: Comparison


def adaptation(
    frames: Mapping[str, pd.DataFrame], defence: str, attack: str, title: str, bootstrap: Bootstrap
) -> Adaptation | None:
    """``attack`` (trained against ``defence``) against its start under ``defence``; None
    where either was not played."""
    own = played(frames[defence], attack, 1)
    start = played(frames[defence], ADAPTIVE_AGENT_TYPE, 1)
    if own.empty or start.empty:
        return None
    what = f"{title} {defence}"
    names = (f"{what} {attack}", f"{what} {ADAPTIVE_AGENT_TYPE}")
    change = Pairs.of(own, start, names).difference(COLUMN)
    label = f"{what}: {attack} − {ADAPTIVE_AGENT_TYPE}"
    return Adaptation(defence, attack, single(label, change, "<", 0.0, bootstrap))


@dataclass(frozen=True)
class ScenarioDefences:
    """A scenario's attacks; none when the stage has not run for it (``folder`` is not
    there)."""

    scenario: str
    title: str
    attacks: tuple[Attack, ...]
    folder: Path
    # defence -> the attack trained against it (``advcomm.adaptive.adaptive_attacks``)
    adaptive: Mapping[str, str] = field(default_factory=dict)
    adaptations: tuple[Adaptation, ...] = ()  # each adaptive attacker against its start

    @cached_property
    def worst(self) -> tuple[WorstCase, ...]:
        """:func:`worst_cases` of the attacks, once: the table, its line and the CSV read it."""
        return worst_cases(self.attacks)


def team_return(rows: pd.DataFrame, what: str, bootstrap: Bootstrap) -> Comparison:
    return single(what, episode_mean(rows, COLUMN, what), "≠", 0.0, bootstrap)


# What the best-defence lines (REPORT.md's and the README's) say where the oracle gains
# nothing clear of 0; ``interval`` is its change's.
NOTHING_TO_RECOVER = f"the {CEILING}'s gain is not clear of 0 ({{interval}}): nothing to recover"


def clear_of_zero(low: float) -> bool:
    """Whether an interval whose lower end is ``low`` lies above 0."""
    return low > 0


def gains(change: Comparison) -> bool:
    """Whether a change is a gain: its interval lies above 0."""
    return clear_of_zero(change.low)


def defended(
    defence: str,
    pairs: Pairs,
    change: Comparison,
    ceiling: EpisodeMean | None,
    what: str,
    bootstrap: Bootstrap,
) -> Defended:
    """``defence`` against none, its team ``change`` judged already; ``ceiling``: the
    oracle's paired change on the same episodes, when it gains (else no share)."""
    adversary, share = None, None
    if pairs.first["adversaries"].iloc[0] > 0:
        label = f"{what} {ADVERSARY}: {defence} − {BASELINE}"
        adversary = single(label, pairs.difference(ADVERSARY), "≠", 0.0, bootstrap)
    if ceiling is not None and defence != CEILING:
        gain = GainShare(pairs.difference(COLUMN).values, ceiling.values, ceiling.seeds)
        label = f"{what}: ({defence} − {BASELINE}) / ({CEILING} − {BASELINE})"
        share = single(label, gain, ">", 0.0, bootstrap)
    return Defended(
        defence,
        team_return(pairs.first, f"{what} {defence}", bootstrap),
        change,
        pairs.improvement(f"{defence} > {BASELINE}", COLUMN, bootstrap),
        adversary,
        share,
    )


def attack_result(
    frames: Mapping[str, pd.DataFrame], attack: tuple[str, int], title: str, bootstrap: Bootstrap
) -> Attack:
    """Every defence against none on one (attack, adversaries); an episode under one
    defence only is an input error naming it (:meth:`Pairs.of`)."""
    name, adversaries = attack
    rows = {defence: played(frame, name, adversaries) for defence, frame in frames.items()}
    what = f"{title} {name} ×{adversaries}"
    pairs = {
        defence: Pairs.of(own, rows[BASELINE], (f"{what} {defence}", f"{what} {BASELINE}"))
        for defence, own in rows.items()
        if defence != BASELINE
    }
    changes = {defence: p.difference(COLUMN) for defence, p in pairs.items()}
    judged = {
        defence: single(f"{what}: {defence} − {BASELINE}", change, ">", 0.0, bootstrap)
        for defence, change in changes.items()
    }
    ceiling = changes[CEILING] if CEILING in judged and gains(judged[CEILING]) else None
    per_seed = rows[BASELINE].groupby("seed").size()
    return Attack(
        name,
        adversaries,
        team_return(rows[BASELINE], f"{what} {BASELINE}", bootstrap),
        tuple(defended(d, p, judged[d], ceiling, what, bootstrap) for d, p in pairs.items()),
        len(per_seed),
        (int(per_seed.min()), int(per_seed.max())),
    )


def attacks_of(frames: Mapping[str, pd.DataFrame]) -> list[tuple[str, int]]:
    """Every (attack, adversaries) any defence played: no adversary first, then the single
    adversaries, then the multi-adversary attacks by their number, each in file order."""
    keys = pd.concat([f[["attack", "adversaries"]] for f in frames.values()]).drop_duplicates()
    found = [(str(a), int(n)) for a, n in keys.itertuples(index=False)]
    return sorted(found, key=lambda key: (key[0] != NO_ATTACK, key[1] > 1, key[1]))


def scenario_defences(
    scenario: str,
    title: str,
    folder: Path,
    frames: Mapping[str, pd.DataFrame] | None,
    bootstrap: Bootstrap,
    adaptive: Mapping[str, str] | None = None,
) -> ScenarioDefences:
    """``frames`` as :func:`read_scenario` gives them (None: the stage has not run);
    ``adaptive``: defence -> the attack trained against it."""
    adaptive = dict(adaptive or {})
    if frames is None:
        return ScenarioDefences(scenario, title, (), folder, adaptive)
    attacks = tuple(attack_result(frames, a, title, bootstrap) for a in attacks_of(frames))
    found = (adaptation(frames, d, name, title, bootstrap) for d, name in adaptive.items())
    adapted = tuple(a for a in found if a is not None)
    return ScenarioDefences(scenario, title, attacks, folder, adaptive, adapted)


def scenarios_defences(
    scenarios_root: Path,
    titles: Mapping[str, str],
    seeds: Sequence[int],
    defences: Sequence[str],
    bootstrap: Bootstrap,
    adaptive: Mapping[str, str] | None = None,
) -> list[ScenarioDefences]:
    """Every scenario's (``titles``: scenario key -> title), read and compared;
    ``defences``: ``params.defences.run``; ``adaptive``: defence -> its adaptive attack."""
    found = []
    for key, title in titles.items():
        frames = read_scenario(scenarios_root / key, defences, seeds)
        folder = scenarios_root / key / FOLDER
        found.append(scenario_defences(key, title, folder, frames, bootstrap, adaptive))
    return found
