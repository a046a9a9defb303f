"""tools/readme_results.py: the README's summary of the CPU run is generated, never stale."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[2]
TOOL = ROOT / "tools" / "readme_results.py"
sys.path.insert(0, str(TOOL.parent))

import readme_results  # noqa: E402

RUN_MD = """# How these results were made

- command: `make reproduce-cpu` (`tools/reproduce_cpu.sh`): `dvc repro` of the whole DAG
  on `profiles/cpu.yaml` merged onto `params.yaml`, seeds [0, 1, 2],
  3 at a time
- source commit: 0123456789abcdef0123456789abcdef01234567 (a subject)
- finished: 2026-12-19 09:00 UTC
- wall time: 612 min 5 s for `dvc repro` in 4 sitting(s)
"""


def tool(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, str(TOOL), *args], capture_output=True, text=True, timeout=120
    )


def make_results(folder: Path) -> Path:
    """Three seeds: VIP's malicious curve rose in two, its H4 contradicts the thesis, its
    team's return went from −1 to 2 (seed 0), 1 to 4 (seed 1) and 3 to 6 (seed 2) in 25
    iterations."""
    for seed in range(3):
        coop = folder / "curves" / "vip" / "coop" / f"seed_{seed}"
        coop.mkdir(parents=True)
        returns = [2 * seed - 1.0] * 10 + [99.0] * 5 + [2 * seed + 2.0] * 10
        pd.DataFrame({"iteration": range(1, 26), "cooperative_return": returns}).to_csv(
            coop / "curve.csv", index=False
        )
    tables = folder / "tables"
    tables.mkdir(parents=True)
    (folder / "RUN.md").write_text(RUN_MD)
    pd.DataFrame(
        {
            "scenario": ["vip", "vip"],
            "hypothesis": ["H1", "H4"],
            "ours": ["supported", "inconclusive"],
            "thesis": ["supported", "contradicted"],
            "agree": [True, False],
            "thesis_evidence": ["", ""],
        }
    ).to_csv(tables / "verdicts.csv", index=False)
    pd.DataFrame(
        {"agent_type": ["malicious"] * 3, "seed": [0, 1, 2], "outcome": ["rose", "rose", "x"]}
    ).to_csv(tables / "learning_vip.csv", index=False)
    pd.DataFrame(
        {
            "scenario": ["vip", "vip"],
            "delivery": ["silenced", "shuffled"],
            "ran": [True, True],
            "intact": [40.0, 40.0],
            "share": [-0.5, -0.1],
            "share_low": [-0.6, -0.2],
            "share_high": [-0.4, 0.0],
            "premise": ["meets", ""],
        }
    ).to_csv(tables / "message_worth.csv", index=False)
    return folder


def readme_with_block(path: Path, inside: str = "stale") -> Path:
    path.write_text(f"# Title\n\n{readme_results.BEGIN}\n{inside}\n{readme_results.END}\nend\n")
    return path


def test_the_committed_readme_quotes_the_committed_results():
    result = tool("--check")
    assert result.returncode == 0, result.stderr


def test_the_block_states_the_run_its_seeds_verdicts_and_learning(tmp_path):
    block = readme_results.results_block(make_results(tmp_path / "cpu"))
    assert "commit `0123456`, finished 2026-12-19 09:00 UTC, **612 min 5 s**" in block
    assert "in 4 sitting(s), seeds 0, 1, 2 (N = 3)" in block
    assert "| VIP, ours | supported | inconclusive |" in block
    assert "| VIP, thesis | supported | contradicted |" in block
    assert (
        "- VIP: the team earns 40.0 per agent; silenced, −50% [−60%, −40%] of that: it "
        "**meets** the premise" in block
    )
    assert "1 of 2 verdicts agree" in block
    assert "- VIP: malicious 2/3" in block
    assert "- VIP (25 iterations): seed 0 −1.0 → 2.0, seed 1 1.0 → 4.0, seed 2 3.0 → 6.0" in block


def test_check_fails_on_a_stale_readme_and_writing_fixes_it(tmp_path):
    results = make_results(tmp_path / "cpu")
    readme = readme_with_block(tmp_path / "README.md")
    args = ("--results", str(results), "--readme", str(readme))
    stale = tool("--check", *args)
    assert stale.returncode == 1 and "does not match" in stale.stderr
    assert tool(*args).returncode == 0
    assert tool("--check", *args).returncode == 0
    text = readme.read_text()
    assert text.startswith("# Title\n") and text.endswith("end\n") and "N = 3" in text


@pytest.mark.parametrize(
    ("missing", "named"),
    [
        ("RUN.md", "RUN.md"),
        ("tables/verdicts.csv", "verdicts.csv"),
        ("tables/learning_vip.csv", "learning_<scenario>.csv"),
        ("curves/vip/coop/seed_1/curve.csv", "seed_1/curve.csv"),
    ],
)
def test_a_missing_results_file_is_named_with_exit_2(tmp_path, missing, named):
    results = make_results(tmp_path / "cpu")
    (results / missing).unlink()
    readme = readme_with_block(tmp_path / "README.md")
    result = tool("--results", str(results), "--readme", str(readme))
    assert result.returncode == 2
    assert named in result.stderr and len(result.stderr.splitlines()) == 1
    assert "stale" in readme.read_text()


@pytest.mark.parametrize(
    ("broken", "message"),
    [
        (lambda r: (r / "tables" / "verdicts.csv").write_text(""), "verdicts.csv is not a CSV"),
        (lambda r: (r / "tables" / "learning_vip.csv").write_text("seed\n0\n"), "column"),
        (
            lambda r: (r / "tables" / "learning_mars.csv").write_text(
                "agent_type,outcome\nx,rose\n"
            ),
            "'mars'",
        ),
        (lambda r: (r / "RUN.md").write_text("# no fields\n"), "source commit"),
        (
            lambda r: (r / "RUN.md").write_text(RUN_MD.replace("seeds [0, 1, 2]", "seeds")),
            "seeds",
        ),
        (
            lambda r: (r / "curves/vip/coop/seed_2/curve.csv").write_text("iteration\n1\n"),
            "column",
        ),
        (
            lambda r: (r / "curves/vip/coop/seed_2/curve.csv").write_text(
                "cooperative_return\n1\n2\n"
            ),
            "vip seed 2: the team's curve is too short",
        ),
        (
            lambda r: (r / "curves/vip/coop/seed_2/curve.csv").write_text(
                "cooperative_return\n" + "1\n" * 30
            ),
            "vip: the seeds' team curves differ in length [25, 30]",
        ),
    ],
    ids=[
        "empty table",
        "missing column",
        "unknown scenario",
        "RUN.md without fields",
        "RUN.md without seeds",
        "team curve without its column",
        "team curve too short",
        "team curves of different lengths",
    ],
)
def test_broken_results_get_one_line_and_exit_2(tmp_path, broken, message):
    results = make_results(tmp_path / "cpu")
    broken(results)
    result = tool("--results", str(results), "--readme", str(readme_with_block(tmp_path / "R")))
    assert result.returncode == 2, result.stderr
    assert message in result.stderr and len(result.stderr.splitlines()) == 1


def test_a_missing_readme_is_named_with_exit_2(tmp_path):
    results = make_results(tmp_path / "cpu")
    result = tool("--check", "--results", str(results), "--readme", str(tmp_path / "nope.md"))
    assert result.returncode == 2 and "nope.md is missing" in result.stderr


def test_the_sitting_count_is_read_from_the_wall_time_line_only():
    run_md = RUN_MD.replace("(a subject)", "(resume in 9 sittings)")
    assert readme_results.run_facts(run_md)["sittings"] == "4"
    with pytest.raises(readme_results.ResultsError, match="sitting"):
        readme_results.run_facts(RUN_MD.replace(" in 4 sitting(s)", ""))


@pytest.mark.parametrize(
    "text",
    [
        "# no markers\n",
        f"{readme_results.BEGIN}\n{readme_results.BEGIN}\n{readme_results.END}\n",
        f"{readme_results.END}\n{readme_results.BEGIN}\n",
    ],
    ids=["no markers", "two begins", "end before begin"],
)
def test_a_readme_without_exactly_one_block_is_refused(tmp_path, text):
    readme = tmp_path / "README.md"
    readme.write_text(text)
    result = tool("--results", str(make_results(tmp_path / "cpu")), "--readme", str(readme))
    assert result.returncode == 2 and "exactly one cpu-results block" in result.stderr
    assert readme.read_text() == text


def defence_row(attack: str, k: int, defence: str, **numbers: float) -> dict:
    row = {"scenario": "vip", "attack": attack, "adversaries": k, "defence": defence}
    row["ran"] = True
    for name in ("change", "oracle_share"):
        value, low, high = numbers.get(name, (float("nan"),) * 3)
        row |= {name: value, f"{name}_low": low, f"{name}_high": high}
    return row


def test_the_block_names_the_defence_that_recovers_most_of_the_oracles_gain(tmp_path):
    results = make_results(tmp_path / "cpu")
    pd.DataFrame(
        [
            defence_row("none", 0, "oracle", change=(0.0, 0.0, 0.0)),
            defence_row("malicious", 1, "oracle", change=(10.0, 4.0, 16.0)),
            defence_row("malicious", 1, "filter", oracle_share=(0.2, 0.1, 0.3)),
            defence_row("malicious", 1, "median_aggregation", oracle_share=(0.62, 0.31, 0.9)),
            defence_row("faulty", 1, "oracle", change=(1.0, -2.0, 4.0)),
            defence_row("faulty", 1, "filter"),
        ]
    ).to_csv(results / "tables" / "defences.csv", index=False)
    block = readme_results.results_block(results)
    assert (
        "- VIP, malicious ×1: `median_aggregation` recovers 62% [31%, 90%] of the oracle's gain"
        in block
    )
    quiet = "- VIP, faulty ×1: the oracle's gain is not clear of 0 (−2.0, 4.0): nothing to recover"
    assert quiet in block
    assert "none ×0" not in block


def worst_case_block(root: Path, rows: list[tuple]) -> str:
    """The README block of a run whose defences.csv holds these (attack, adversaries,
    defence, team under none, team under the defence, its worst case?) rows."""
    results = make_results(root / "cpu")
    pd.DataFrame(
        [
            {**defence_row(a, k, d), "team_none": none, "team": team, "worst_case": worst}
            for a, k, d, none, team, worst in rows
        ]
    ).to_csv(results / "tables" / "defences.csv", index=False)
    return readme_results.results_block(results)


def test_the_block_names_the_defence_with_the_highest_worst_case(tmp_path):
    rows = [
        ("faulty", 1, "filter", 9.0, 8.0, False),
        ("faulty", 1, "oracle", 9.0, 12.0, False),
        ("malicious", 1, "filter", 5.0, 7.5, True),
        ("malicious", 1, "oracle", 5.0, 11.0, True),
        ("malicious", 2, "filter", 6.0, 8.5, False),
        ("malicious", 2, "oracle", 6.0, 10.0, False),
        ("faulty", 1, "median_aggregation", 9.0, 4.0, True),
        ("malicious", 1, "median_aggregation", 5.0, 6.0, False),
        ("malicious", 2, "median_aggregation", 6.0, 7.0, False),
    ]
    block = worst_case_block(tmp_path, rows)
    assert "- VIP: `filter`, 7.5 per agent at worst, under malicious ×1" in block
    assert "`oracle`" not in block.split("highest worst case")[1]


def test_a_scenario_where_no_defence_beats_none_at_worst_says_so(tmp_path):
    rows = [
        ("faulty", 1, "filter", 9.0, 3.0, True),
        ("faulty", 1, "oracle", 9.0, 12.0, True),
        ("malicious", 1, "filter", 10.0, 4.0, False),
        ("malicious", 1, "oracle", 10.0, 12.5, False),
    ]
    block = worst_case_block(tmp_path, rows)
    assert (
        "- VIP: no deployable defence's worst case is above none's, 9.0 per agent at worst, "
        "under faulty ×1"
    ) in block


def test_a_run_before_the_worst_case_row_says_so(tmp_path):
    results = make_results(tmp_path / "cpu")
    pd.DataFrame([defence_row("malicious", 1, "filter")]).to_csv(
        results / "tables" / "defences.csv", index=False
    )
    block = readme_results.results_block(results)
    assert "predates the Defences table's worst-case row" in block


def test_a_run_before_the_defences_stage_says_so(tmp_path):
    block = readme_results.results_block(make_results(tmp_path / "cpu"))
    assert "predates the `defences` stage" in block


def test_the_block_gives_each_defence_against_its_own_adaptive_attacker(tmp_path):
    results = make_results(tmp_path / "cpu")
    rows = [  # trained against, deployed, team, change and its ends
        ("filter", "none", 3.0, None, None, None),
        ("filter", "filter", 4.5, 1.5, 0.5, 2.5),
        ("filter", "median_aggregation", 2.0, -1.0, -2.0, 0.0),
        ("median_aggregation", "filter", 6.0, 0.2, -0.1, 0.4),
        ("median_aggregation", "median_aggregation", 1.25, -2.5, -3.5, -1.5),
    ]
    pd.DataFrame(
        [
            {
                "scenario": "vip",
                "trained_against": target,
                "deployed": deployed,
                "own": target == deployed,
                "team": team,
                "change": change,
                "change_low": low,
                "change_high": high,
            }
            for target, deployed, team, change, low, high in rows
        ]
    ).to_csv(results / "tables" / "adaptive_transfer.csv", index=False)
    block = readme_results.results_block(results)
    line = (
        "- VIP: `filter` 4.5 (1.5 [0.5, 2.5] against none); "
        "`median_aggregation` 1.2 (−2.5 [−3.5, −1.5] against none)"
    )
    assert line in block


def test_a_run_before_the_adaptive_attackers_says_so(tmp_path):
    block = readme_results.results_block(make_results(tmp_path / "cpu"))
    assert "- The committed run predates the adaptive attackers." in block
