"""Per hypothesis, the comparisons the thesis makes, tested on our per-episode numbers.

Every comparison is a percentile bootstrap interval (95%, 2000 resamples, seeded) of a
difference of means, of a paired per-episode difference, or of an AUC, with three
outcomes: *supported* (the interval lies on the claimed side of its boundary),
*contradicted* (it lies wholly on the other side) and *inconclusive* (it holds the
boundary). A verdict made of several comparisons is supported if all are, contradicted if
any is, inconclusive otherwise. Each verdict states its rule, its intervals and its
outcome, so a reader can check it and a changed number changes the verdict (tested).
docs/decisions.md ("Verdicts") says why each rule is so.

One module per family of chapter 6: :mod:`.messages` (H1, H2), :mod:`.detection` (H3),
:mod:`.filtering` (H4-H6) and :mod:`.learning` (did each adversary learn), on the
bootstrap of :mod:`.estimators` and the outcomes of :mod:`.outcomes`.
"""

from advcomm.report.over_seeds import Bootstrap
from advcomm.report.verdicts.detection import CHANCE_AUC, POOLED, TEAM_ROLE, PooledAUC, h3
from advcomm.report.verdicts.estimators import (
    PAIR_KEYS,
    EpisodeMean,
    Estimator,
    Pairs,
    compare,
    difference,
    resample_weights,
    single,
)
from advcomm.report.verdicts.filtering import NON_INFERIORITY_SD, WITH, WITHOUT, h4, h5, h6
from advcomm.report.verdicts.learning import (
    LEARNING_COLUMNS,
    LEARNING_WINDOW,
    Learning,
    learning,
    learning_table,
    training_curve_path,
)
from advcomm.report.verdicts.messages import FAULTY_ROW, OTHER_ROWS, STATISTICS, h1, h2
from advcomm.report.verdicts.outcomes import (
    CONTRADICTED,
    INCONCLUSIVE,
    SUPPORTED,
    Comparison,
    Verdict,
    combine,
    either,
)

__all__ = [
    "CHANCE_AUC",
    "CONTRADICTED",
    "FAULTY_ROW",
    "INCONCLUSIVE",
    "LEARNING_COLUMNS",
    "LEARNING_WINDOW",
    "NON_INFERIORITY_SD",
    "OTHER_ROWS",
    "PAIR_KEYS",
    "POOLED",
    "STATISTICS",
    "SUPPORTED",
    "TEAM_ROLE",
    "WITH",
    "WITHOUT",
    "Bootstrap",
    "Comparison",
    "EpisodeMean",
    "Estimator",
    "Learning",
    "Pairs",
    "PooledAUC",
    "Verdict",
    "combine",
    "compare",
    "difference",
    "either",
    "h1",
    "h2",
    "h3",
    "h4",
    "h5",
    "h6",
    "learning",
    "learning_table",
    "resample_weights",
    "single",
    "training_curve_path",
]
