"""REPORT.md: the tables side by side, the figures, the verdicts and the provenance."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from advcomm.report.verdicts import Bootstrap, Learning, Verdict

HYPOTHESES = {
    "H1": "6.1 (Discovery) and 6.8 (VIP)",
    "H2": "6.2 and 6.9",
    "H3": "6.3 and 6.10 (and detection_rates.csv)",
    "H4": "6.4 and 6.11",
    "H5": "6.5, 6.6 and 6.12",
    "H6": "6.7 and 6.13 (and multi_adversary_rates.csv)",
}


def report_markdown(
    tables: Mapping[str, str],
    figures: Sequence[str],
    verdicts: Mapping[str, Sequence[Verdict]],
    bootstrap: Bootstrap,
    learning: Mapping[str, Sequence[Learning]],
    provenance: Mapping[str, str],
    stage_times: Mapping[str, float],
) -> str:
    lines = [
        "# advcomm report",
        "",
        "Every number under *ours* was computed by this run of the pipeline; every number "
        "under *thesis* is copied from the thesis (reference/thesis_tables.csv) for "
        "comparison. Verdicts are computed from our numbers only.",
        "",
        "## Provenance",
        "",
        *[f"- {key}: `{value}`" for key, value in provenance.items()],
        "",
        "Wall time of each stage, from its newest MLflow run:",
        "",
        *[f"- {stage}: {seconds:.1f} s" for stage, seconds in stage_times.items()],
        "",
        "## Hypotheses",
        "",
        f"Each comparison is a {bootstrap.level:.0%} percentile bootstrap interval over "
        f"episodes ({bootstrap.resamples} resamples, seed {bootstrap.seed}; seeds, then "
        "episodes within them, are drawn with replacement, and each group of a difference "
        "is resampled on its own). It *supports* its claim when the interval lies on the "
        "claimed side of the boundary, *contradicts* it when the interval lies wholly on "
        "the other side, and is *inconclusive* when the interval holds the boundary. A "
        "verdict is supported if all its comparisons are, contradicted if any is, and "
        "inconclusive otherwise.",
        "",
    ]
    for scenario, found in verdicts.items():
        lines += [f"### {scenario}", "", *[v.markdown() for v in found], ""]
    lines += [
        "Tables per hypothesis: " + "; ".join(f"{h}: {t}" for h, t in HYPOTHESES.items()) + ".",
        "",
    ]
    lines += learning_markdown(learning)
    lines += ["## Tables", ""]
    for markdown in tables.values():
        lines += [markdown, ""]
    lines += ["## Figures", ""]
    lines += [f"![Figure {f}](figures/figure_{f}.png)" for f in figures]
    return "\n".join(lines) + "\n"


def learning_markdown(learning: Mapping[str, Sequence[Learning]]) -> list[str]:
    """Did each adversary learn: its training curve's first and last iterations."""
    lines = [
        "## Do the adversaries learn?",
        "",
        "Per adversary type, the mean of its training curve's last 10 iterations against "
        "its first 10 (first and last thirds under 20 iterations): it *rose* when the "
        "difference exceeds two standard errors of the difference of the two means.",
        "",
    ]
    for scenario, results in learning.items():
        lines += [
            f"### {scenario}",
            "",
            "| type | column | iterations | window | first | last | difference | SE | outcome |",
            "|---|---|---|---|---|---|---|---|---|",
        ]
        lines += [
            f"| {r.agent_type} | {r.column} | {r.iterations} | {r.window} | "
            f"{r.first_mean:.4g} | {r.last_mean:.4g} | {r.difference:.4g} | {r.se:.3g} | "
            f"{r.outcome} |"
            for r in results
        ]
        lines.append("")
    return lines
