"""What each defence recovers: paired changes against no defence, the share of the
oracle's gain, the sentence naming the best defence, and the inputs' errors."""

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from advcomm.params import DefencesParams
from advcomm.report import verdicts
from advcomm.report.defences import read_scenario, scenarios_defences
from advcomm.report.defences_figure import figure_name, plot_defences
from advcomm.report.defences_text import (
    HEADING,
    TABLE_COLUMNS,
    best_line,
    defences_markdown,
    defences_table,
)
from advcomm.report.document import agreement_table, report_markdown
from advcomm.report.over_seeds import Bootstrap
from advcomm.validation import InputFileError

SEEDS = (0, 1)
EPISODES = 6
BOOTSTRAP = Bootstrap(resamples=400, seed=0)
PARAMS = DefencesParams(
    run=["none", "filter", "oracle", "median_aggregation", "ablation_ensemble"],
    ablation_ensemble={"k": 3, "samples": 7},
)
ROOT = Path(__file__).resolve().parents[2]
ATTACKS = (("none", 0), ("malicious", 1), ("malicious", 2))
# defence -> its constant change of the team's return on each attack of ATTACKS
TEAM_SHIFTS = {
    "none": (0.0, 0.0, 0.0),
    "filter": (-0.5, 1.0, 0.5),
    "oracle": (0.0, 4.0, 2.0),
    "median_aggregation": (-1.0, 3.0, 0.2),
    "ablation_ensemble": (-2.0, 2.0, 0.1),
}
ADVERSARY_SHIFT = {"none": 0.0, "filter": -1.0}  # others: -0.5


def seed_rows(defence: str, seed: int, shifts=TEAM_SHIFTS, attacks=ATTACKS) -> pd.DataFrame:
    """One seed's CSV as the stage writes it: the team's return under no defence varies
    by episode; each defence moves it by its constant shift on every episode."""
    frames = []
    for (attack, adversaries), shift in zip(attacks, shifts[defence], strict=True):
        team = 10.0 + seed - 3 * adversaries + np.arange(EPISODES) + shift
        adversary = 2.0 + np.arange(EPISODES) + ADVERSARY_SHIFT.get(defence, -0.5)
        frames.append(
            pd.DataFrame(
                {
                    "attack": attack,
                    "adversaries": adversaries,
                    "defence": defence,
                    "seed": seed,
                    "episode": np.arange(EPISODES),
                    "cooperative": team,
                    "cooperative_total": 3 * team,
                    "adversarial": adversary if adversaries else np.nan,
                }
            )
        )
    return pd.concat(frames, ignore_index=True)


def write_scenario(
    root: Path, scenario: str = "discovery", shifts=TEAM_SHIFTS, attacks=ATTACKS
) -> Path:
    for defence in shifts:
        for seed in SEEDS:
            path = root / scenario / "defences" / defence / f"seed_{seed}.csv"
            path.parent.mkdir(parents=True, exist_ok=True)
            seed_rows(defence, seed, shifts, attacks).to_csv(path, index=False)
    return root / scenario / "defences"


def found_for(root: Path, titles=None, shifts=TEAM_SHIFTS, adaptive=None):
    titles = titles or {"discovery": "Discovery"}
    return scenarios_defences(root, titles, SEEDS, list(shifts), BOOTSTRAP, adaptive)


def by_name(attack):
    return {d.defence: d for d in attack.defended}


def test_a_constant_paired_change_is_that_change_with_a_zero_width_interval(tmp_path):
    write_scenario(tmp_path)
    (found,) = found_for(tmp_path)
    assert [(a.attack, a.adversaries) for a in found.attacks] == list(ATTACKS)
    quiet, single, _ = found.attacks
    filtered = by_name(single)["filter"]
    assert filtered.change.estimate == pytest.approx(1.0)
    assert filtered.change.low == pytest.approx(1.0) and filtered.change.high == pytest.approx(1.0)
    assert filtered.improvement.estimate == 1.0
    assert filtered.adversary.estimate == pytest.approx(-1.0)
    # the team's return: 10 + seed − 3 + mean episode (2.5) + 1, over seeds 0 and 1
    assert filtered.team.estimate == pytest.approx(11.0)
    assert single.baseline.estimate == pytest.approx(10.0)
    assert (single.n_seeds, single.episodes) == (len(SEEDS), (EPISODES, EPISODES))
    price = by_name(quiet)["median_aggregation"]
    assert price.change.estimate == pytest.approx(-1.0) and price.change.high < 0
    assert price.improvement.estimate == 0.0
    assert price.adversary is None


def test_the_oracle_share_is_the_ratio_of_constant_changes(tmp_path):
    write_scenario(tmp_path)
    (found,) = found_for(tmp_path)
    _, single, double = found.attacks
    median = by_name(single)["median_aggregation"].share
    assert median.estimate == pytest.approx(0.75)
    assert (median.low, median.high) == (pytest.approx(0.75), pytest.approx(0.75))
    assert by_name(double)["filter"].share.estimate == pytest.approx(0.25)
    assert by_name(single)["oracle"].share is None  # not its own share
    quiet = found.attacks[0]
    assert all(d.share is None for d in quiet.defended)  # the oracle gains nothing there


def test_the_share_comes_from_the_same_draws_as_the_changes(tmp_path):
    """Noisy changes: the share's estimate is the defence's change over the oracle's."""
    write_scenario(tmp_path)
    rng = np.random.default_rng(3)
    for defence in ("filter", "oracle"):
        for seed in SEEDS:
            path = tmp_path / "discovery" / "defences" / defence / f"seed_{seed}.csv"
            frame = pd.read_csv(path)
            frame["cooperative"] += rng.normal(0, 0.3, len(frame))
            frame.to_csv(path, index=False)
    (found,) = found_for(tmp_path)
    d = by_name(found.attacks[1])
    share = d["filter"].share
    assert share.estimate == pytest.approx(
        d["filter"].change.estimate / d["oracle"].change.estimate
    )
    assert share.low < share.estimate < share.high


def test_the_sentence_names_the_defence_recovering_most_of_the_oracle_gain(tmp_path):
    write_scenario(tmp_path)
    (found,) = found_for(tmp_path)
    _, single, double = found.attacks
    assert best_line("Discovery", single) == (
        "Discovery, malicious ×1: median_aggregation recovers 75% of the oracle's gain [75%, 75%]."
    )
    assert best_line("Discovery", double).startswith("Discovery, malicious ×2: filter recovers 25%")
    text = defences_markdown([found], PARAMS, BOOTSTRAP)
    assert text.startswith(HEADING)
    assert "- Discovery, malicious ×1: median_aggregation recovers 75%" in text
    assert "| malicious ×2 † | 2 × 6 |" in text
    assert "k = 3 of the messages it hears" in text and "over 7 subsets" in text
    assert "most subsets to hold no adversary" in text
    assert "| no adversary (price of robustness) | 2 × 6 |" in text
    assert "![Defences, Discovery](figures/defences_discovery.png)" in text


def test_an_oracle_that_gains_nothing_leaves_nothing_to_recover(tmp_path):
    shifts = {**TEAM_SHIFTS, "oracle": (0.0, 0.0, 2.0)}
    write_scenario(tmp_path, shifts=shifts)
    (found,) = found_for(tmp_path, shifts=shifts)
    single = found.attacks[1]
    assert all(d.share is None for d in single.defended)
    assert best_line("Discovery", single) == (
        "Discovery, malicious ×1: the oracle's gain is not clear of 0 (+0 [+0, +0]): "
        "nothing to recover."
    )


def test_the_flat_table_holds_one_row_per_attack_and_defence(tmp_path):
    write_scenario(tmp_path)
    table = defences_table(found_for(tmp_path))
    assert list(table.columns) == list(TABLE_COLUMNS)
    assert len(table) == len(ATTACKS) * (len(TEAM_SHIFTS) - 1)
    row = table[(table.attack == "malicious") & (table.adversaries == 1)]
    row = row.set_index("defence")
    assert row.loc["median_aggregation", "oracle_share"] == pytest.approx(0.75)
    assert row.loc["filter", "change_low"] == pytest.approx(1.0)
    assert row.loc["filter", "team_none"] == pytest.approx(10.0)
    assert np.isnan(row.loc["oracle", "oracle_share"])


# defence -> team shifts on ATTACKS whose worst cases fall under different attacks: the
# filter's under malicious ×1 (10 − 4), the others' under malicious ×2
WORST_SHIFTS = {
    "none": (0.0, 0.0, 0.0),
    "filter": (0.0, -4.0, 0.5),
    "oracle": (0.0, 4.0, 2.0),
    "median_aggregation": (0.0, 3.0, 1.5),
}


def test_each_defences_worst_case_is_its_lowest_return_over_the_attacks(tmp_path):
    write_scenario(tmp_path, shifts=WORST_SHIFTS)
    (found,) = found_for(tmp_path, shifts=WORST_SHIFTS)
    cases = {c.defence: c for c in found.worst}

    assert list(cases) == list(WORST_SHIFTS)
    assert (cases["none"].attack.label, cases["none"].change) == ("malicious ×2", None)
    assert cases["none"].team.estimate == pytest.approx(7.0)
    assert cases["filter"].attack.label == "malicious ×1"
    assert cases["filter"].team.estimate == pytest.approx(6.0)
    assert cases["filter"].change.estimate == pytest.approx(-4.0)
    assert cases["median_aggregation"].attack.label == "malicious ×2"
    assert cases["median_aggregation"].change.estimate == pytest.approx(1.5)


def test_the_highest_worst_case_is_named_without_the_oracle(tmp_path):
    write_scenario(tmp_path, shifts=WORST_SHIFTS)
    (found,) = found_for(tmp_path, shifts=WORST_SHIFTS)
    text = defences_markdown([found], PARAMS, BOOTSTRAP)

    best = r"- Discovery, worst case over the attacks: median_aggregation has the highest, "
    assert re.search(best + r"8\.5 \[[\d.]+, [\d.]+\] under malicious ×2\.", text)
    row = next(line for line in text.splitlines() if line.startswith("| worst case | |"))
    none, filtered = [cell.strip() for cell in row.strip("|").split("|")][2:4]
    assert re.fullmatch(r"7 \[[\d.]+, [\d.]+\]<br>under malicious ×2", none)
    assert filtered == "6: −4 [−4, −4]<br>under malicious ×1"


def test_where_every_defence_does_worse_than_none_at_worst_the_line_says_so(tmp_path):
    shifts = {**WORST_SHIFTS, "median_aggregation": (0.0, -3.0, -1.5)}
    write_scenario(tmp_path, shifts=shifts)
    (found,) = found_for(tmp_path, shifts=shifts)
    text = defences_markdown([found], PARAMS, BOOTSTRAP)

    line = "- Discovery, worst case over the attacks: no deployable defence's worst case is "
    line += "above none's, "
    assert re.search(line + r"7 \[[\d.]+, [\d.]+\] under malicious ×2\.", text)


def test_the_flat_table_marks_each_defences_worst_case_row(tmp_path):
    write_scenario(tmp_path, shifts=WORST_SHIFTS)
    table = defences_table(found_for(tmp_path, shifts=WORST_SHIFTS))
    marked = table[table.worst_case.astype(bool)].set_index("defence")

    assert sorted(marked.index) == ["filter", "median_aggregation", "oracle"]
    assert marked.loc["filter", "adversaries"] == 1
    assert marked.loc["median_aggregation", "adversaries"] == 2


# The filter's adaptive attacker (the omniscient agent) and median aggregation's beside
# the malicious agent they start from; the ensemble's attacker was not played.
ADAPTIVE_ATTACKS = (*ATTACKS[:2], ("omniscient", 1), ("adaptive_median_aggregation", 1))
ADAPTIVE_SHIFTS = {
    "none": (0.0, 0.0, 0.0, 0.0),
    "filter": (0.0, 1.0, 3.0, 0.5),  # the omniscient agent hurts the filtered team 2 less
    "oracle": (0.0, 4.0, 4.0, 4.0),
    "median_aggregation": (0.0, 3.0, 0.2, 0.5),  # its own attacker hurts it 2.5 more
    "ablation_ensemble": (0.0, 2.0, 2.0, 2.0),
}
ADAPTIVE = {
    "filter": "omniscient",
    "median_aggregation": "adaptive_median_aggregation",
    "ablation_ensemble": "adaptive_ablation_ensemble",
}


def adaptive_found(root: Path):
    write_scenario(root, shifts=ADAPTIVE_SHIFTS, attacks=ADAPTIVE_ATTACKS)
    return found_for(root, shifts=ADAPTIVE_SHIFTS, adaptive=ADAPTIVE)


def test_adaptation_is_the_adaptive_attacker_against_its_start_under_its_defence(tmp_path):
    (found,) = adaptive_found(tmp_path)
    bought = {a.defence: a for a in found.adaptations}

    assert sorted(bought) == ["filter", "median_aggregation"]  # the ensemble's did not play
    assert bought["filter"].attack == "omniscient"
    median = bought["median_aggregation"].change
    assert (median.estimate, median.low, median.high) == pytest.approx((-2.5, -2.5, -2.5))
    assert bought["filter"].change.estimate == pytest.approx(2.0)


def test_the_adaptation_row_and_columns_hold_it_for_adaptive_rows_only(tmp_path):
    found = adaptive_found(tmp_path)
    text = defences_markdown(found, PARAMS, BOOTSTRAP)
    row = next(line for line in text.splitlines() if line.startswith("| adaptation ("))
    cells = [cell.strip() for cell in row.strip("|").split("|")][2:]
    # none, filter, oracle, median_aggregation, ablation_ensemble
    assert cells == ["—", "+2 [+2, +2]", "—", "−2.5 [−2.5, −2.5]", "—"]

    table = defences_table(found)
    adaptive = table[table.adaptive.astype(bool)].set_index("defence")
    assert adaptive.loc["median_aggregation", "adaptation_high"] == pytest.approx(-2.5)
    assert np.isnan(table.loc[~table.adaptive.astype(bool), "adaptation"]).all()


def test_a_missing_seed_file_is_an_error_naming_it(tmp_path):
    folder = write_scenario(tmp_path)
    gone = folder / "filter" / "seed_1.csv"
    gone.unlink()
    with pytest.raises(InputFileError, match=str(gone)):
        read_scenario(tmp_path / "discovery", list(TEAM_SHIFTS), SEEDS)


def test_a_missing_column_is_an_error_naming_the_file(tmp_path):
    folder = write_scenario(tmp_path)
    path = folder / "oracle" / "seed_0.csv"
    pd.read_csv(path).drop(columns="adversarial").to_csv(path, index=False)
    with pytest.raises(InputFileError, match=rf"{path}: missing columns \['adversarial'\]"):
        read_scenario(tmp_path / "discovery", list(TEAM_SHIFTS), SEEDS)


def test_a_bad_file_ends_the_stage_with_one_line_and_exit_2(tmp_path):
    folder = write_scenario(tmp_path)
    path = folder / "filter" / "seed_0.csv"
    pd.read_csv(path).drop(columns="episode").to_csv(path, index=False)
    script = (
        "from pathlib import Path\n"
        "from advcomm.cli import run\n"
        "from advcomm.report.defences import scenarios_defences\n"
        "from advcomm.report.over_seeds import Bootstrap\n"
        f"run(lambda: scenarios_defences(Path({str(tmp_path)!r}), {{'discovery': 'Discovery'}}, "
        f"{list(SEEDS)}, {list(TEAM_SHIFTS)}, Bootstrap()))\n"
    )
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert result.returncode == 2, result.stderr
    assert result.stderr.strip().splitlines() == [f"error: {path}: missing columns ['episode']"]


def test_the_report_stage_reads_writes_and_places_it():
    source = (ROOT / "stages" / "report.py").read_text()
    call = source[source.index("scenarios_defences(") :].split(")\n")[0]
    assert "params.defences.run" in call and "adaptive_attacks(params)" in call
    assert '"defences.csv"' in source and "plot_defences(" in source
    assert "transfer_table(defences).to_csv(" in source
    assert "sections_after=[defences_markdown(defences, params.defences, bootstrap)]" in source


def test_an_episode_under_one_defence_only_is_the_pairing_error(tmp_path):
    folder = write_scenario(tmp_path)
    path = folder / "filter" / "seed_0.csv"
    frame = pd.read_csv(path)
    frame.drop(frame[(frame.adversaries == 1) & (frame.episode == 4)].index).to_csv(
        path, index=False
    )
    with pytest.raises(InputFileError, match=r"seed 0, episode 4 is in .* but not in"):
        found_for(tmp_path)


def test_a_scenario_without_a_defences_folder_is_reported_as_not_run(tmp_path):
    write_scenario(tmp_path)
    titles = {"discovery": "Discovery", "vip": "VIP"}
    ran, not_run = found_for(tmp_path, titles)
    assert ran.attacks and not not_run.attacks
    text = defences_markdown([ran, not_run], PARAMS, BOOTSTRAP)
    assert f"Defences were not run for VIP: no `{tmp_path / 'vip' / 'defences'}`." in text
    table = defences_table([ran, not_run])
    assert table[table.scenario == "vip"].ran.tolist() == [False]
    assert table.adversaries.dtype == "Int64" and table.adversaries.max() == 2


def test_the_figure_is_written(tmp_path):
    write_scenario(tmp_path)
    (found,) = found_for(tmp_path)
    out = tmp_path / "figures" / figure_name("discovery")
    plot_defences(found, out)
    assert out.name == "defences_discovery.png"
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_figure_plots_each_defences_paired_change_against_none_and_fits(tmp_path, monkeypatch):
    from advcomm.report import plots

    drawn = []
    save = plots._save

    def keep(fig, out):
        save(fig, out)
        ax = fig.axes[0]
        points = {bars.get_label(): bars.lines[0].get_ydata() for bars in ax.containers}
        drawn.append((plots.text_fits(fig), points))

    monkeypatch.setattr(plots, "_save", keep)
    write_scenario(tmp_path)
    (found,) = found_for(tmp_path)
    plot_defences(found, tmp_path / "figure.png")
    ((fits, points),) = drawn
    assert fits
    for defended in found.attacks[0].defended:
        plotted = [series[0] for label, series in points.items() if label == defended.defence]
        assert plotted == [pytest.approx(defended.change.estimate)], defended.defence
    assert "none" not in points


def test_the_section_comes_after_the_learning_summary_and_before_provenance(tmp_path):
    write_scenario(tmp_path)
    comparison = verdicts.Comparison("AUC", 0.9, 0.85, 0.95, ">", 0.5, 0.95)
    verdict = verdicts.Verdict("H3", "scores separate", "AUC above 0.5.", (comparison,))
    thesis = pd.DataFrame(
        {
            "scenario": ["discovery"],
            "hypothesis": ["H3"],
            "outcome": ["supported"],
            "evidence": [""],
        }
    )
    text = report_markdown(
        {"6.1": "**Table 6.1**\n"},
        ["6.1"],
        {"Discovery": [verdict]},
        BOOTSTRAP,
        {"Discovery": []},
        {"git commit": "abc"},
        {},
        agreement_table({"Discovery": [verdict]}, thesis, {"discovery": "Discovery"}),
        sections_first=["## Does the team need its messages?"],
        sections_after=[defences_markdown(found_for(tmp_path), PARAMS, BOOTSTRAP)],
    )
    order = [
        "## Verdicts",
        "1 of 1 verdicts agree",
        "## Does the team need its messages?",
        "## Do the adversaries learn?",
        HEADING,
        "## Provenance",
    ]
    assert [text.index(marker) for marker in order] == sorted(text.index(m) for m in order)
