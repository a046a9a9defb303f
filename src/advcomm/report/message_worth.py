"""Does the trained team need its messages? The message_worth stage replays each seed's
seeded evaluation episodes with every message silenced and with the messages shuffled
among the agents (``reports/scenarios/<s>/messages/seed_<k>/message_worth.csv``); here
each replayed episode is paired with its intact one, on the bootstrap of the verdicts
(:mod:`advcomm.report.verdicts.estimators`: seeds, then episodes within them).

Per replay: the team's return per agent beside the intact one, the paired change
(replay − intact) in absolute terms, as a share of the intact return and as a share of
the team's advantage over zero actions on the same episodes (intact − zero: the stage
replays them with every agent standing still too), the paired probability that the
intact episode beats its replay, and N. The shares' intervals come from the same
bootstrap draws as the change's (per draw: the mean change over the mean intact return,
or over the mean advantage), so they agree. The share of the return means little where
the return is negative (VIP's is, until its team learns); the share of the advantage
reads the same either way. The premise check states whether the intact return is above
0 and silencing costs the team at least :data:`PREMISE_SHARE` of it with the interval
excluding 0.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from advcomm.report.csv_input import read_checked
from advcomm.report.over_seeds import Bootstrap
from advcomm.report.verdicts.estimators import Pairs, resample_weights, single
from advcomm.report.verdicts.outcomes import SUPPORTED, Comparison
from advcomm.seed_layout import seed_entry
from advcomm.validation import InputFileError

FOLDER, FILE = "messages", "message_worth.csv"  # under reports/scenarios/<s>/, per seed
COLUMNS = ("delivery", "seed", "episode", "cooperative", "cooperative_total")
NUMBERS = ("cooperative", "cooperative_total")
INTACT = "intact"
REPLAYS = ("silenced", "shuffled")
ZERO = "zero"  # every agent stands still: the floor the team's advantage is measured from
COLUMN = "cooperative"  # the team's return per agent and episode
# The premise: silencing must cost the team at least this share of its return.
PREMISE_SHARE = 0.25
MEETS, DOES_NOT_MEET = "meets", "does not meet"
HEADING = "## Does the team need its messages?"
TABLE_COLUMNS = (
    "scenario",
    "delivery",
    "ran",
    "n_seeds",
    "episodes_per_seed",
    "intact",
    "replayed",
    "change",
    "change_low",
    "change_high",
    "share",
    "share_low",
    "share_high",
    "zero",
    "advantage_share",
    "advantage_share_low",
    "advantage_share_high",
    "p_intact_wins",
    "p_intact_wins_low",
    "p_intact_wins_high",
    "level",
    "premise",
)


def read_seed(path: Path) -> pd.DataFrame:
    """One seed's CSV with the columns the table reads; a bad one is one line naming it."""
    frame = read_checked(path, COLUMNS, NUMBERS)
    unknown = sorted(set(frame["delivery"]) - {INTACT, ZERO, *REPLAYS})
    if unknown:
        raise InputFileError(f"{path}: unknown deliveries {unknown}")
    return frame


@dataclass(frozen=True)
class Found:
    """A scenario's CSVs, every seed's stacked, or the seeds whose CSV is not there
    (under ``folder``, the scenario's ``messages``)."""

    frame: pd.DataFrame | None
    missing: tuple[int, ...] = ()
    folder: Path | None = None


def read_scenario(scenario_folder: Path, seeds: Sequence[int]) -> Found:
    """``<scenario_folder>/messages/seed_<k>/message_worth.csv`` of every seed. A CSV not
    there means the stage has not run (for that seed): nothing is pooled then, and the
    report says so; a CSV there but broken is an input error."""
    folder = scenario_folder / FOLDER
    paths = {seed: seed_entry(folder, seed) / FILE for seed in seeds}
    missing = tuple(seed for seed, path in paths.items() if not path.is_file())
    if missing:
        return Found(None, missing, folder)
    frames = [read_seed(path) for path in paths.values()]
    return Found(pd.concat(frames, ignore_index=True), folder=folder)


@dataclass(frozen=True)
class PairedShare:
    """The mean over episodes of a paired difference over the mean of a per-episode base
    (the intact return, or the intact return's advantage over zero actions; its
    magnitude, so a loss reads negative whatever the base's sign): an estimator for
    :func:`~advcomm.report.verdicts.estimators.single` whose resamples weight both by the
    same draws, as the difference's own resamples do."""

    change: np.ndarray
    base: np.ndarray
    seeds: np.ndarray

    def estimate(self) -> float:
        return float(self.change.mean() / abs(self.base.mean()))

    def resample(self, rng: np.random.Generator, resamples: int) -> np.ndarray:
        weights = resample_weights(self.seeds, resamples, rng)
        return (weights @ self.change) / np.abs(weights @ self.base)


@dataclass(frozen=True)
class Replay:
    """One delivery against intact on the same seeded episodes."""

    delivery: str
    intact: float  # team return per agent: mean over seeds of each seed's episode mean
    replayed: float
    change: Comparison  # replay − intact, paired
    share: Comparison  # the change over the intact return, from the same draws
    zero: float  # the team's return per agent with every agent standing still
    advantage_share: Comparison  # the change over intact − zero, from the same draws
    intact_wins: Comparison  # P(intact > replay), paired
    n_seeds: int
    episodes: tuple[int, int]  # the fewest and the most episodes of a seed


def over_seeds_mean(frame: pd.DataFrame) -> float:
    return float(frame.groupby("seed")[COLUMN].mean().mean())


def replay(frame: pd.DataFrame, delivery: str, what: str, bootstrap: Bootstrap) -> Replay:
    """``delivery``'s rows against the intact ones of the same (seed, episode); an episode
    on one side only is an input error naming it (:meth:`Pairs.of`)."""
    intact = frame[frame["delivery"] == INTACT]
    replayed = frame[frame["delivery"] == delivery]
    pairs = Pairs.of(replayed, intact, (f"{what} {delivery}", f"{what} {INTACT}"))
    still = frame[frame["delivery"] == ZERO]
    floor = Pairs.of(still, intact, (f"{what} {ZERO}", f"{what} {INTACT}"))
    change = pairs.difference(COLUMN)
    share = PairedShare(change.values, pairs.second[COLUMN].to_numpy(float), change.seeds)
    advantage = PairedShare(change.values, floor.swapped().difference(COLUMN).values, change.seeds)
    per_seed = pairs.first.groupby("seed").size()
    return Replay(
        delivery,
        over_seeds_mean(pairs.second),
        over_seeds_mean(pairs.first),
        single(f"{delivery} − {INTACT}", change, "<", 0.0, bootstrap),
        single(f"({delivery} − {INTACT}) / {INTACT}", share, "<", 0.0, bootstrap),
        over_seeds_mean(floor.first),
        single(f"({delivery} − {INTACT}) / ({INTACT} − {ZERO})", advantage, "<", 0.0, bootstrap),
        pairs.swapped().improvement(f"{INTACT} > {delivery}", COLUMN, bootstrap),
        len(per_seed),
        (int(per_seed.min()), int(per_seed.max())),
    )


@dataclass(frozen=True)
class MessageWorth:
    """A scenario's replays, or (none) the seeds whose CSV the stage has not written."""

    scenario: str
    title: str
    replays: tuple[Replay, ...]
    missing: tuple[int, ...] = ()
    folder: Path | None = None

    @property
    def premise(self) -> str | None:
        """Whether the intact return is above 0 and silencing costs at least
        :data:`PREMISE_SHARE` of it with the interval excluding 0; None when the stage has
        not run."""
        silenced = [r for r in self.replays if r.delivery == "silenced"]
        if not silenced:
            return None
        share = silenced[0].share
        costs = share.estimate <= -PREMISE_SHARE and share.outcome == SUPPORTED
        return MEETS if costs and silenced[0].intact > 0 else DOES_NOT_MEET


def message_worth(scenario: str, title: str, found: Found, bootstrap: Bootstrap) -> MessageWorth:
    if found.frame is None:
        return MessageWorth(scenario, title, (), found.missing, found.folder)
    replays = tuple(replay(found.frame, d, title, bootstrap) for d in REPLAYS)
    return MessageWorth(scenario, title, replays)


def _number(value: float) -> str:
    return f"{value:.4g}".replace("-", "−")


def _percent(value: float) -> str:
    text = f"{value:.0%}"
    return "0%" if text in ("-0%", "0%") else text.replace("-", "−")


def _interval(c: Comparison, show=_number) -> str:
    return f"{show(c.estimate)} [{show(c.low)}, {show(c.high)}]"


def _episodes(r: Replay) -> str:
    low, high = r.episodes
    each = f"{low}" if low == high else f"{low}–{high}"
    return f"{r.n_seeds} seed{'' if r.n_seeds == 1 else 's'} × {each} episodes"


PREMISE_RULE = (
    "the intact return is above 0 and silencing costs the team at least "
    f"{PREMISE_SHARE:.0%} of it, interval excluding 0"
)


def premise_line(worth: MessageWorth) -> str:
    """The premise as measured, one line."""
    silenced = next(r for r in worth.replays if r.delivery == "silenced")
    return (
        f"- **Premise** ({PREMISE_RULE}): **{worth.premise}**: intact "
        f"{_number(silenced.intact)} per agent; silenced − intact = "
        f"{_interval(silenced.share, _percent)} of the intact return "
        f"({silenced.share.level:.0%} interval), "
        f"{_interval(silenced.advantage_share, _percent)} of its advantage over zero "
        f"actions (which earn {_number(silenced.zero)} per agent on the same episodes)."
    )


def scenario_markdown(worth: MessageWorth) -> list[str]:
    lines = [f"### {worth.title}", ""]
    if not worth.replays:
        seeds = ", ".join(map(str, worth.missing))
        where = f"`{worth.folder}/seed_<k>/{FILE}`"
        plural = "s" if len(worth.missing) > 1 else ""
        not_run = f"The message_worth stage has not run for {worth.title}: no {where}"
        return [*lines, f"{not_run} for seed{plural} {seeds}.", ""]
    lines += [
        "| delivery | return per agent | intact | change | change, share of intact "
        "| change, share of intact − zero actions | P(intact > replay) | N |",
        "|---|---|---|---|---|---|---|---|",
    ]
    lines += [
        f"| {r.delivery} | {_number(r.replayed)} | {_number(r.intact)} | "
        f"{_interval(r.change)} | {_interval(r.share, _percent)} | "
        f"{_interval(r.advantage_share, _percent)} | "
        f"{_interval(r.intact_wins)} | {_episodes(r)} |"
        for r in worth.replays
    ]
    return [*lines, "", premise_line(worth), ""]


def worth_markdown(found: Sequence[MessageWorth], bootstrap: Bootstrap) -> str:
    """The section REPORT.md shows right after the verdicts."""
    lines = [
        HEADING,
        "",
        "The trained team replays its seeded evaluation episodes with every message "
        "silenced and with the messages shuffled among its agents. The return is the "
        "team's per agent and episode (the mean over seeds); the change is replay − intact "
        "on the same episode, its mean with its "
        f"{bootstrap.level:.0%} bootstrap interval (seeds, then episodes within them), and "
        "its share of the intact return is, per resample, the mean change over the mean "
        "intact return; its share of intact − zero actions is the same over the team's "
        "mean advantage over standing still on the same episodes. P(intact > replay) is "
        "the share of paired episodes the intact one wins (ties one half), averaged over "
        "seeds.",
        "",
    ]
    for worth in found:
        lines += scenario_markdown(worth)
    return "\n".join(lines).rstrip("\n")


def worth_table(found: Sequence[MessageWorth]) -> pd.DataFrame:
    """The same numbers, one row per scenario and replay (the premise on the silenced
    row); a scenario whose stage has not run has its rows with ``ran`` false."""
    rows = []
    for worth in found:
        if not worth.replays:
            rows += [{"scenario": worth.scenario, "delivery": d, "ran": False} for d in REPLAYS]
        for r in worth.replays:
            rows.append(
                {
                    "scenario": worth.scenario,
                    "delivery": r.delivery,
                    "ran": True,
                    "n_seeds": r.n_seeds,
                    "episodes_per_seed": r.episodes[0],
                    "intact": r.intact,
                    "replayed": r.replayed,
                    "change": r.change.estimate,
                    "change_low": r.change.low,
                    "change_high": r.change.high,
                    "share": r.share.estimate,
                    "share_low": r.share.low,
                    "share_high": r.share.high,
                    "zero": r.zero,
                    "advantage_share": r.advantage_share.estimate,
                    "advantage_share_low": r.advantage_share.low,
                    "advantage_share_high": r.advantage_share.high,
                    "p_intact_wins": r.intact_wins.estimate,
                    "p_intact_wins_low": r.intact_wins.low,
                    "p_intact_wins_high": r.intact_wins.high,
                    "level": r.change.level,
                    "premise": worth.premise if r.delivery == "silenced" else "",
                }
            )
    return pd.DataFrame(rows, columns=list(TABLE_COLUMNS))


def scenarios_worth(
    scenarios_root: Path, titles: Mapping[str, str], seeds: Sequence[int], bootstrap: Bootstrap
) -> list[MessageWorth]:
    """Every scenario's (``titles``: scenario key -> title), read and compared."""
    return [
        message_worth(key, title, read_scenario(scenarios_root / key, seeds), bootstrap)
        for key, title in titles.items()
    ]
