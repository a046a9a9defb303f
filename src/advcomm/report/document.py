"""REPORT.md: the tables side by side, the figures, the verdicts and the provenance."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from advcomm.report.verdicts import Verdict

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
    ]
    for scenario, found in verdicts.items():
        lines += [f"### {scenario}", "", *[v.markdown() for v in found], ""]
    lines += [
        "Tables per hypothesis: " + "; ".join(f"{h}: {t}" for h, t in HYPOTHESES.items()) + ".",
        "",
    ]
    lines += ["## Tables", ""]
    for markdown in tables.values():
        lines += [markdown, ""]
    lines += ["## Figures", ""]
    lines += [f"![Figure {f}](figures/figure_{f}.png)" for f in figures]
    return "\n".join(lines) + "\n"
