"""REPORT.md: the verdicts and the summaries first, then the provenance, the rules and
intervals, the tables side by side and the figures."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import pandas as pd

from advcomm.report.over_seeds import Bootstrap
from advcomm.report.tables import NOT_IN_THESIS
from advcomm.report.thesis_numbering import HYPOTHESES
from advcomm.report.verdicts import Learning, Verdict


def report_markdown(
    tables: Mapping[str, str],
    figures: Sequence[str],
    verdicts: Mapping[str, Sequence[Verdict]],
    bootstrap: Bootstrap,
    learning: Mapping[str, Sequence[Learning]],
    provenance: Mapping[str, str],
    stage_times: Mapping[str, float],
    agreement: pd.DataFrame,
    *,
    sections_first: Sequence[str] = (),
    sections_after: Sequence[str] = (),
) -> str:
    """REPORT.md, ordered so its first screen answers the questions: the verdicts beside
    the thesis's with the agreement count, then ``sections_first`` (markdown blocks, each
    with its own heading, e.g. whether the team needs its messages), then whether the
    adversaries learned, then ``sections_after`` (e.g. the defences); provenance, the
    stage timings (one line per stage family, see :func:`timing_lines`), each verdict's
    rule and intervals, the tables and figures follow.
    ``stage_times`` maps MLflow run names (``stage@item``, ``stage@item/seed_<k>``) to
    seconds."""
    lines = [
        "# advcomm report",
        "",
        "Every number under *ours* was computed by this run of the pipeline; every number "
        "under *thesis* is copied from the thesis (reference/thesis_tables.csv) for "
        "comparison. Verdicts are computed from our numbers only; their rules and "
        "intervals are under Hypotheses below.",
        "",
        "## Verdicts",
        "",
        "Ours beside what the thesis found (its own reading of its own numbers, from "
        "reference/thesis_verdicts.csv):",
        "",
        agreement_markdown(agreement),
        "",
    ]
    for section in sections_first:
        lines += [section, ""]
    lines += learning_markdown(learning)
    for section in sections_after:
        lines += [section, ""]
    lines += [
        "## Provenance",
        "",
        *[f"- {key}: `{value}`" for key, value in provenance.items()],
        "",
        "Wall time of each stage family, from the newest MLflow run of each stage "
        "(its seeds' runs, inside it, are counted but not added; MLflow holds each one's):",
        "",
        *timing_lines(stage_times),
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
    lines += ["## Tables", ""]
    for markdown in tables.values():
        lines += [markdown, ""]
    lines += ["## Figures", ""]
    lines += [f"![Figure {f}](figures/figure_{f}.png)" for f in figures]
    return "\n".join(lines) + "\n"


def timing_lines(stage_times: Mapping[str, float]) -> list[str]:
    """One line per stage family (the run name before ``@``), in order of first run: how
    many stage runs, their wall time in all and the longest. A seed's run (``…/seed_<k>``)
    runs inside its stage's, so it is counted beside them, not added; a family with seed
    runs only (run outside ``dvc repro``) is timed by those."""
    families: dict[str, tuple[list[float], list[float]]] = {}
    for name, seconds in stage_times.items():
        stages, seeds = families.setdefault(name.split("/")[0].split("@")[0], ([], []))
        (seeds if "/" in name else stages).append(seconds)
    lines = []
    for family, (stages, seeds) in families.items():
        timed = stages or seeds
        line = (
            f"- {family}: {_count(len(timed), 'run')}, "
            f"{sum(timed):,.1f} s in all, longest {max(timed):,.1f} s"
        )
        if stages and seeds:
            line += f" ({_count(len(seeds), 'seed run')} within them)"
        lines.append(line)
    return lines


def _count(n: int, noun: str) -> str:
    return f"{n} {noun}{'' if n == 1 else 's'}"


def agreement_table(
    verdicts: Mapping[str, Sequence[Verdict]], thesis: pd.DataFrame, titles: Mapping[str, str]
) -> pd.DataFrame:
    """One row per scenario and hypothesis: our outcome, the thesis's, whether they agree.
    ``titles`` maps the thesis file's scenario keys to the verdicts' scenario titles."""
    rows = []
    for key, title in titles.items():
        for verdict in verdicts[title]:
            found = thesis[(thesis.scenario == key) & (thesis.hypothesis == verdict.hypothesis)]
            theirs = found.outcome.iloc[0] if len(found) else NOT_IN_THESIS
            rows.append(
                {
                    "scenario": key,
                    "hypothesis": verdict.hypothesis,
                    "ours": verdict.outcome,
                    "thesis": theirs,
                    "agree": verdict.outcome == theirs if len(found) else None,
                    "thesis_evidence": found.evidence.iloc[0] if len(found) else "",
                }
            )
    return pd.DataFrame(rows)


def agreement_markdown(agreement: pd.DataFrame) -> str:
    lines = ["| scenario | hypothesis | ours | thesis | agree |", "|---|---|---|---|---|"]
    agrees = {True: "yes", False: "no", None: "—"}
    lines += [
        f"| {r.scenario} | {r.hypothesis} | {r.ours} | {r.thesis} | {agrees[r.agree]} |"
        for r in agreement.itertuples()
    ]
    agreeing, compared = agreement_counts(agreement)
    lines.append(f"\n{agreeing} of {compared} verdicts agree with the thesis.")
    return "\n".join(lines)


def agreement_counts(agreement: pd.DataFrame) -> tuple[int, int]:
    """(agreeing, compared) over the verdicts the thesis also gives (``agree`` not blank),
    from the table in memory or read back from verdicts.csv: the report and the README's
    summary count with this one rule, so they cannot disagree."""
    compared = agreement[agreement.agree.notna()]
    return int(compared.agree.astype(bool).sum()), len(compared)


def learning_markdown(learning: Mapping[str, Sequence[Learning]]) -> list[str]:
    """Did each adversary learn: its training curve's first and last iterations."""
    lines = [
        "## Do the adversaries learn?",
        "",
        "Per adversary type and seed, the mean of its training curve's last 10 iterations against "
        "its first 10 (first and last thirds under 20 iterations): it *rose* when the "
        "difference exceeds two standard errors of the difference of the two means.",
        "",
    ]
    for scenario, results in learning.items():
        lines += [
            f"### {scenario}",
            "",
            "| type | seed | column | iterations | window | first | last | difference | SE "
            "| outcome |",
            "|---|---|---|---|---|---|---|---|---|---|",
        ]
        lines += [
            f"| {r.agent_type} | {r.seed} | {r.column} | {r.iterations} | {r.window} | "
            f"{r.first_mean:.4g} | {r.last_mean:.4g} | {r.difference:.4g} | {r.se:.3g} | "
            f"{r.outcome} |"
            for r in results
        ]
        lines.append("")
    return lines
