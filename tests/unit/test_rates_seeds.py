"""Every TPR/FPR line of the report names its seed: the rates CSVs carry
the seed, and the report, which pools them over seeds, writes one line per seed."""

import re

import numpy as np
import pandas as pd
import pytest

from advcomm.evaluation.detection import detection_rates
from advcomm.evaluation.tables import (
    MULTI_RUN,
    auc_tables,
    episode_returns_table,
    multi_adversary_rates,
    rates_table,
)
from advcomm.report import verdicts

SEEDS = (0, 3)
SILENCED = {"with_filtering": {"silenced_fraction": {"cooperative": 0.1, "adversarial": 0.5}}}


def seed_frames(seed: int, rng: np.random.Generator) -> dict[str, pd.DataFrame]:
    """One seed's rates, AUC counts and multi-adversary returns, from the producers."""
    scores = rng.standard_normal((4, 12, 3)).astype(np.float32)
    rates = detection_rates(scores, ["cooperative", "cooperative", "faulty"], 1.0, "mean_std")
    scored = {"faulty": {"detectors": {"temporal": {"window": 4, "rates": {"mean_std": rates}}}}}
    counts, pairs = auc_tables(scored, seed)
    episodes = {
        key: {"episodes": list(rng.normal(size=4))}
        for key in ("cooperative", "adversarial", "cooperative_total")
    }
    sides = {side: {"seed": seed, **episodes} for side in ("with_filtering", "without_filtering")}
    return {
        "rates": rates_table(scored, {"faulty": SILENCED}, seed),
        "counts": counts,
        "pairs": pairs,
        "multi_rates": multi_adversary_rates({3: {"team_size": 4, "rates": {"x": rates}}}, seed),
        "returns": episode_returns_table({(MULTI_RUN, 3): sides}),
    }


@pytest.fixture
def pooled() -> dict[str, pd.DataFrame]:
    """Every seed's frames stacked, as the report reads them."""
    rng = np.random.default_rng(5)
    frames = [seed_frames(seed, rng) for seed in SEEDS]
    return {name: pd.concat([f[name] for f in frames], ignore_index=True) for name in frames[0]}


def test_the_rates_csvs_carry_the_seed(pooled):
    assert list(pooled["rates"].seed) == list(SEEDS)
    assert list(pooled["multi_rates"].seed) == list(SEEDS)


def test_every_tpr_fpr_line_names_its_seed(pooled):
    bootstrap = verdicts.Bootstrap(resamples=200)
    multi_rates = pooled["multi_rates"].assign(rule="mean_std")
    found = [
        verdicts.h3(pooled["counts"], pooled["pairs"], pooled["rates"], bootstrap),
        verdicts.h6(pooled["returns"], multi_rates, 4, bootstrap),
    ]
    lines = [
        line for v in found for line in v.markdown().splitlines() if re.search(r"TPR \d", line)
    ]
    assert len(lines) == 2 * len(SEEDS)  # one per seed, for H3's type and H6's k
    for line, seed in zip(lines, SEEDS * 2, strict=True):
        assert re.search(rf"\bseed {seed}\b", line), line
