"""The report: ours beside the thesis's, in thesis order, and verdicts that follow the numbers."""

import numpy as np
import pandas as pd
import pytest

from advcomm.report import verdicts
from advcomm.report.document import (
    agreement_counts,
    agreement_markdown,
    agreement_table,
    report_markdown,
    timing_lines,
)
from advcomm.report.over_seeds import Bootstrap
from advcomm.report.tables import load_ours, side_by_side, to_markdown

REFERENCE = pd.DataFrame(
    [
        ("6.1", "Cooperative messages", "Auto-correlation", 0.93, 0.08),
        ("6.1", "Cooperative messages", "Entropy", 0.01, 0.01),
        ("6.1", "Faulty messages", "Auto-correlation", 0.47, 0.04),
        ("6.1", "Faulty messages", "Entropy", 0.50, 0.04),
    ],
    columns=["table", "row", "column", "mean", "std"],
)


def seed_cells(coop_ac, coop_en, faulty_ac, faulty_en, seed=0, std=0.1) -> pd.DataFrame:
    """One seed's cells of Table 6.1, as the report reads them from a stage's CSV."""
    return pd.DataFrame(
        [
            ("6.1", seed, "Faulty messages", "Entropy", faulty_en, std),
            ("6.1", seed, "Faulty messages", "Auto-correlation", faulty_ac, std),
            ("6.1", seed, "Cooperative messages", "Entropy", coop_en, std),
            ("6.1", seed, "Cooperative messages", "Auto-correlation", coop_ac, std),
        ],
        columns=["table", "seed", "row", "column", "mean", "std"],
    )


def stats_table(*values) -> pd.DataFrame:
    return load_ours(seed_cells(*values), Bootstrap())


def test_side_by_side_keeps_thesis_order_and_both_values():
    merged = side_by_side(stats_table(0.9, 0.05, 0.1, 0.6), REFERENCE, "6.1")
    assert list(merged.row) == ["Cooperative messages"] * 2 + ["Faulty messages"] * 2
    assert list(merged.column) == ["Auto-correlation", "Entropy"] * 2
    assert merged.iloc[0].mean_ours == 0.9 and merged.iloc[0].mean_thesis == 0.93


def test_a_cell_over_seeds_is_their_mean_with_an_interval_and_n():
    cells = pd.concat(
        [seed_cells(0.9, 0.05, 0.1, 0.6, seed=0, std=0.1), seed_cells(0.7, 0.05, 0.3, 0.6, 1, 0.3)]
    )
    merged = side_by_side(load_ours(cells, Bootstrap()), REFERENCE, "6.1").set_index(
        ["row", "column"]
    )
    coop = merged.loc[("Cooperative messages", "Auto-correlation")]
    assert coop.mean_ours == pytest.approx(0.8) and coop.n_seeds == 2
    assert 0.7 <= coop.low_ours < 0.8 < coop.high_ours <= 0.9
    assert coop.std_ours == pytest.approx(0.2)  # the mean within-seed spread
    entropy = merged.loc[("Cooperative messages", "Entropy")]
    assert entropy.low_ours == entropy.high_ours == pytest.approx(0.05)  # seeds agree
    text = to_markdown(merged.reset_index(), "6.1")
    assert "| Cooperative messages | 0.8 [" in text and "] (2) | 0.93 ± 0.08 |" in text


def test_cells_the_thesis_lacks_come_last():
    extra = pd.DataFrame(
        [("6.1", 0, "Extra messages", "Entropy", 0.3, 0.1)],
        columns=["table", "seed", "row", "column", "mean", "std"],
    )
    ours = load_ours(pd.concat([seed_cells(0.9, 0.05, 0.1, 0.6), extra]), Bootstrap())
    merged = side_by_side(ours, REFERENCE, "6.1")
    assert merged.iloc[-1].row == "Extra messages" and pd.isna(merged.iloc[-1].mean_thesis)


def test_markdown_labels_ours_and_the_thesis():
    text = to_markdown(side_by_side(stats_table(0.9, 0.05, 0.1, 0.6), REFERENCE, "6.1"), "6.1")
    assert "Auto-correlation — ours" in text and "Auto-correlation — thesis" in text
    assert "| Faulty messages | 0.1 [0.1, 0.1] (1) | 0.47 ± 0.04 |" in text
    assert "(N seeds)" in text


THESIS_VERDICTS = pd.DataFrame(
    {
        "scenario": ["discovery"],
        "hypothesis": ["H3"],
        "outcome": ["contradicted"],
        "evidence": ["x"],
    }
)


def test_agreement_compares_outcomes_and_marks_what_the_thesis_lacks(tmp_path):
    supported = verdicts.Verdict(
        "H3", "c", "r", (verdicts.Comparison("AUC", 0.9, 0.85, 0.95, ">", 0.5, 0.95),)
    )
    missing = verdicts.Verdict(
        "H7", "c", "r", (verdicts.Comparison("AUC", 0.4, 0.35, 0.45, ">", 0.5, 0.95),)
    )
    thesis = THESIS_VERDICTS.assign(outcome=["supported"])
    table = agreement_table({"Discovery": [supported, missing]}, thesis, {"discovery": "Discovery"})
    assert table.agree.tolist() == [True, None]  # nothing to agree with
    assert table.thesis.tolist() == ["supported", "not in the thesis"]
    assert table.ours.tolist() == ["supported", "contradicted"]
    assert "1 of 1 verdicts agree with the thesis." in agreement_markdown(table)
    written = tmp_path / "verdicts.csv"
    table.to_csv(written, index=False)
    assert agreement_counts(table) == agreement_counts(pd.read_csv(written)) == (1, 1)


def test_report_states_the_bootstrap_every_verdict_and_whether_adversaries_learned():
    comparison = verdicts.Comparison("AUC", 0.9, 0.85, 0.95, ">", 0.5, 0.95)
    verdict = verdicts.Verdict("H3", "scores separate", "AUC above 0.5.", (comparison,))
    rising = pd.DataFrame({"adversary_train_return": np.arange(30.0)})
    learned = verdicts.learning("malicious", rising, 0)
    text = report_markdown(
        {"6.1": "**Table 6.1**\n"},
        ["6.1"],
        {"Discovery": [verdict]},
        verdicts.Bootstrap(resamples=2000, seed=3),
        {"Discovery": [learned]},
        {"git commit": "abc"},
        {"report": 1.0},
        agreement_table({"Discovery": [verdict]}, THESIS_VERDICTS, {"discovery": "Discovery"}),
    )
    assert "| discovery | H3 | supported | contradicted | no |" in text
    assert "0 of 1 verdicts agree with the thesis." in text
    assert "95% percentile bootstrap interval over episodes (2000 resamples, seed 3" in text
    assert "- **H3** (scores separate): **supported**\n  - Rule: AUC above 0.5." in text
    assert "AUC = 0.9, 95% interval [0.85, 0.95], claim > 0.5: supported" in text
    assert "## Do the adversaries learn?" in text
    assert "| malicious | 0 | adversary_train_return | 30 | 10 | 4.5 | 24.5 | 20 |" in text
    assert (
        text.index("## Do the adversaries") < text.index("## Hypotheses") < text.index("## Tables")
    )


def one_verdict_report(**extra) -> str:
    """A report of one verdict and two stages' runs (one with its seeds)."""
    comparison = verdicts.Comparison("AUC", 0.9, 0.85, 0.95, ">", 0.5, 0.95)
    verdict = verdicts.Verdict("H3", "scores separate", "AUC above 0.5.", (comparison,))
    learned = verdicts.learning(
        "malicious", pd.DataFrame({"adversary_train_return": [1.0] * 30}), 0
    )
    return report_markdown(
        {"6.1": "**Table 6.1**\n"},
        ["6.1"],
        {"Discovery": [verdict]},
        verdicts.Bootstrap(),
        {"Discovery": [learned]},
        {"git commit": "abc"},
        {"train_coop@discovery": 10.0, "train_coop@discovery/seed_0": 9.0},
        agreement_table({"Discovery": [verdict]}, THESIS_VERDICTS, {"discovery": "Discovery"}),
        **extra,
    )


def test_the_report_opens_on_the_verdicts_and_what_comes_first_before_provenance():
    messages = "## Does the team need its messages?\n\n| scenario | ... |"
    text = one_verdict_report(sections_first=[messages])
    head = text.splitlines()[:20]  # one screen
    assert head[0] == "# advcomm report"
    assert "| discovery | H3 | supported | contradicted | no |" in head
    assert "0 of 1 verdicts agree with the thesis." in head
    order = [
        "## Verdicts",
        "0 of 1 verdicts agree",
        "## Does the team need its messages?",
        "## Do the adversaries learn?",
        "## Provenance",
        "## Hypotheses",
        "## Tables",
    ]
    assert [text.index(marker) for marker in order] == sorted(text.index(m) for m in order)
    without = one_verdict_report()
    top = without[: without.index("## Provenance")]
    assert "messages?" not in top and "\n\n\n" not in top  # no placeholder, no gap


def test_the_timings_are_one_line_per_stage_family_with_its_count_and_sum():
    times = {
        "random_baseline@discovery": 3.0,
        "train_adversary@discovery-faulty": 500.0,
        "train_adversary@discovery-faulty/seed_0": 480.0,
        "train_adversary@discovery-faulty/seed_1": 490.0,
        "train_adversary@vip-faulty": 1200.5,
        "train_adversary@vip-faulty/seed_0": 1100.0,
        "train_coop/seed_0": 7.0,  # a seed's run outside dvc repro: no stage run to count
        "train_coop/seed_1": 8.0,
        "report": 1.0,
    }
    assert timing_lines(times) == [
        "- random_baseline: 1 run, 3.0 s in all, longest 3.0 s",
        "- train_adversary: 2 runs, 1,700.5 s in all, longest 1,200.5 s (3 seed runs within them)",
        "- train_coop: 2 runs, 15.0 s in all, longest 8.0 s",
        "- report: 1 run, 1.0 s in all, longest 1.0 s",
    ]
    text = one_verdict_report()
    assert "- train_coop: 1 run, 10.0 s in all, longest 10.0 s (1 seed run within them)" in text
    assert "seed_0" not in text  # per-seed lines stay in MLflow
