"""The report: ours beside the thesis's, in thesis order, and verdicts that follow the numbers."""

import pandas as pd
import pytest

from advcomm.report import verdicts
from advcomm.report.tables import side_by_side, to_markdown

REFERENCE = pd.DataFrame(
    [
        ("6.1", "Cooperative messages", "Auto-correlation", 0.93, 0.08),
        ("6.1", "Cooperative messages", "Entropy", 0.01, 0.01),
        ("6.1", "Faulty messages", "Auto-correlation", 0.47, 0.04),
        ("6.1", "Faulty messages", "Entropy", 0.50, 0.04),
    ],
    columns=["table", "row", "column", "mean", "std"],
)


def stats_table(coop_ac, coop_en, faulty_ac, faulty_en) -> pd.DataFrame:
    return pd.DataFrame(
        [
            ("6.1", "Faulty messages", "Entropy", faulty_en, 0.1),
            ("6.1", "Faulty messages", "Auto-correlation", faulty_ac, 0.1),
            ("6.1", "Cooperative messages", "Entropy", coop_en, 0.1),
            ("6.1", "Cooperative messages", "Auto-correlation", coop_ac, 0.1),
        ],
        columns=["table", "row", "column", "mean", "std"],
    )


def test_side_by_side_keeps_thesis_order_and_both_values():
    merged = side_by_side(stats_table(0.9, 0.05, 0.1, 0.6), REFERENCE, "6.1")
    assert list(merged.row) == ["Cooperative messages"] * 2 + ["Faulty messages"] * 2
    assert list(merged.column) == ["Auto-correlation", "Entropy"] * 2
    assert merged.iloc[0].mean_ours == 0.9 and merged.iloc[0].mean_thesis == 0.93


def test_cells_the_thesis_lacks_come_last():
    ours = pd.concat(
        [
            stats_table(0.9, 0.05, 0.1, 0.6),
            pd.DataFrame(
                [("6.1", "Extra messages", "Entropy", 0.3, 0.1)],
                columns=["table", "row", "column", "mean", "std"],
            ),
        ]
    )
    merged = side_by_side(ours, REFERENCE, "6.1")
    assert merged.iloc[-1].row == "Extra messages" and pd.isna(merged.iloc[-1].mean_thesis)


def test_markdown_labels_ours_and_the_thesis():
    text = to_markdown(side_by_side(stats_table(0.9, 0.05, 0.1, 0.6), REFERENCE, "6.1"), "6.1")
    assert "Auto-correlation — ours" in text and "Auto-correlation — thesis" in text
    assert "| Faulty messages | 0.1 ± 0.1 | 0.47 ± 0.04 |" in text


@pytest.mark.parametrize(
    ("faulty_ac", "faulty_en", "supported"),
    [(0.1, 0.6, True), (0.95, 0.6, False), (0.1, 0.01, False)],
)
def test_h1_verdict_follows_the_numbers(faulty_ac, faulty_en, supported):
    verdict = verdicts.h1(stats_table(0.9, 0.05, faulty_ac, faulty_en), ["Cooperative messages"])
    assert verdict.supported is supported
    assert f"faulty {faulty_ac:.3f}" in verdict.evidence


def filtering(adv_on, adv_off, coop_on, coop_off) -> pd.DataFrame:
    cells = {
        "Adversarial reward / With filtering": adv_on,
        "Adversarial reward / Without filtering": adv_off,
        "Cooperative reward / With filtering": coop_on,
        "Cooperative reward / Without filtering": coop_off,
    }
    return pd.DataFrame(
        [("6.4", "Faulty", c, v, 0.0) for c, v in cells.items()],
        columns=["table", "row", "column", "mean", "std"],
    )


def test_h4_verdict_follows_the_numbers():
    assert verdicts.h4(filtering(1.0, 2.0, 5.0, 5.0)).supported
    assert not verdicts.h4(filtering(2.0, 1.0, 4.0, 5.0)).supported


def test_h6_verdict_flags_the_majority_breakdown():
    rates = pd.DataFrame(
        {
            "adversaries": [3, 6],
            "rule": ["mean_std"] * 2,
            "tpr": [0.8, 0.2],
            "fpr": [0.1, 0.5],
            "auc": [0.9, 0.4],
        }
    )
    verdict = verdicts.h6(rates, n_cooperative=5)
    assert not verdict.supported and "6 adversaries (majority)" in verdict.evidence
    assert verdicts.h6(rates.iloc[:1], n_cooperative=5).supported
