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
    """Three seeds: VIP's malicious curve rose in two, its H4 contradicts the thesis."""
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
    assert "1 of 2 verdicts agree" in block
    assert "- VIP: malicious 2/3" in block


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


@pytest.mark.parametrize("missing", ["RUN.md", "tables/verdicts.csv"])
def test_a_missing_results_file_is_named_with_exit_2(tmp_path, missing):
    results = make_results(tmp_path / "cpu")
    (results / missing).unlink()
    readme = readme_with_block(tmp_path / "README.md")
    result = tool("--results", str(results), "--readme", str(readme))
    assert result.returncode == 2
    assert missing.split("/")[-1] in result.stderr and len(result.stderr.splitlines()) == 1
    assert "stale" in readme.read_text()


def test_a_readme_without_the_block_is_refused(tmp_path):
    readme = tmp_path / "README.md"
    readme.write_text("# no markers\n")
    result = tool("--results", str(make_results(tmp_path / "cpu")), "--readme", str(readme))
    assert result.returncode == 2 and "exactly one cpu-results block" in result.stderr
