"""H3 (thesis 6.3, Tables 6.3/6.10): the temporal detector's scores separate adversaries.

The AUC is recomputed on every resample of episodes from the detection tables' pair
counts. In a team of several roles (VIP) the adversary is ranked against the cooperative
agents of the role it impersonates: the VIP's own distance from the step mean otherwise
outranks the adversary's and hides it. The pooled reading, against every team agent, is
reported beside it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from advcomm.evaluation.roles import type_label
from advcomm.evaluation.tables import POOLED, TEAM_ROLE
from advcomm.report.over_seeds import Bootstrap
from advcomm.report.verdicts.estimators import compare, difference, resample_weights, single
from advcomm.report.verdicts.outcomes import Verdict
from advcomm.validation import InputFileError

CHANCE_AUC = 0.5
# Whose windows the team side counts (TEAM_ROLE, POOLED): the detection tables' contract,
# defined where they are written; counts written before the column existed are POOLED.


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


def _with_readings(frame: pd.DataFrame) -> pd.DataFrame:
    return frame if TEAM_ROLE in frame.columns else frame.assign(**{TEAM_ROLE: POOLED})


@dataclass(frozen=True)
class AUCCounts:
    """The detection tables' AUC counts and pairs, by type, detector and team reading."""

    counts: pd.DataFrame
    pairs: pd.DataFrame

    @classmethod
    def of(cls, counts: pd.DataFrame, pairs: pd.DataFrame) -> AUCCounts:
        return cls(_with_readings(counts), _with_readings(pairs))

    def _rows(
        self, frame: pd.DataFrame, agent_type: str, detector: str, reading: str | None = None
    ) -> pd.DataFrame:
        """``frame``'s rows of one type and detector, of one team reading if given."""
        found = frame[(frame.agent_type == agent_type) & (frame.detector == detector)]
        return found if reading is None else found[found[TEAM_ROLE] == reading]

    def readings(self, agent_type: str, detector: str) -> set[str]:
        return set(self._rows(self.counts, agent_type, detector)[TEAM_ROLE])

    def has(self, agent_type: str, detector: str, reading: str) -> bool:
        return reading in self.readings(agent_type, detector)

    def auc(self, agent_type: str, detector: str, reading: str) -> PooledAUC:
        if not self.has(agent_type, detector, reading):
            raise InputFileError(f"no AUC counts for {agent_type} ({detector}, {reading})")
        return PooledAUC.of(
            self._rows(self.counts, agent_type, detector, reading),
            self._rows(self.pairs, agent_type, detector, reading),
        )

    def own_role(self, agent_type: str, several_roles: bool) -> str | None:
        """The role the type's adversary is read against, None where the team has one
        role (the pooled reading is then the own-role one)."""
        roles = sorted(self.readings(agent_type, "temporal") - {POOLED})
        if len(roles) > 1:
            raise InputFileError(
                f"the {agent_type} AUC counts have own-role rows for {roles}: expected only "
                "the role its adversary impersonates"
            )
        if several_roles and not roles:
            raise InputFileError(
                f"the {agent_type} AUC counts have no own-role rows (a {TEAM_ROLE!r} column "
                "naming the role the adversary impersonates), which a team of several roles "
                "needs: re-run detection_tables"
            )
        return roles[0] if roles else None


def h3(
    counts: pd.DataFrame,
    pairs: pd.DataFrame,
    rates: pd.DataFrame,
    bootstrap: Bootstrap,
    several_roles: bool = False,
) -> Verdict:
    """The temporal detector's agent-level AUC is above chance for every type, read
    against the adversary's own role where the team has several."""
    found = AUCCounts.of(counts, pairs)
    comparisons, aside, notes = [], [], []
    for agent_type in counts[counts.detector == "temporal"].agent_type.unique():
        label = type_label(agent_type)
        own = found.own_role(agent_type, several_roles)
        reading = POOLED if own is None else own
        temporal = found.auc(agent_type, "temporal", reading)
        against = "" if own is None else f" against the {own} agents"
        comparisons.append(single(f"{label}: AUC{against}", temporal, ">", CHANCE_AUC, bootstrap))
        if own is not None:
            aside.append(
                single(
                    f"{label}: AUC against every team agent (pooled)",
                    found.auc(agent_type, "temporal", POOLED),
                    ">",
                    CHANCE_AUC,
                    bootstrap,
                )
            )
        if found.has(agent_type, "spatial_w1", reading):
            aside.append(
                compare(
                    f"{label}: AUC{against} temporal − spatial-only (W=1)",
                    {"a": temporal, "b": found.auc(agent_type, "spatial_w1", reading)},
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
            f"{label}, seed {r.seed}: the thesis rule flags TPR {r.tpr:.2f} vs FPR "
            f"{r.fpr:.2f} of windows."
            for r in rule.itertuples()
        ]
    return Verdict(
        "H3",
        "temporal-graph anomaly scores separate adversaries",
        "for every type, the temporal detector's agent-level AUC (|score − step mean|, "
        f"adversary vs team windows) has an interval above {CHANCE_AUC}; the AUC is "
        "recomputed on every resample of episodes. In a team of several roles the "
        "adversary is ranked against the cooperative agents of the role it impersonates "
        "(the step mean taken over that role and the adversary), and the pooled AUC "
        "against every team agent is shown beside it. The temporal vs W=1 comparison and "
        "the rule's TPR/FPR are reported beside it, not part of the outcome.",
        tuple(comparisons),
        tuple(aside),
        tuple(notes),
    )
