"""`make table-6.N` / `make figure-6.N` on a checkout with no results: the committed CPU
run's, labelled with its commit and profile, at once and without DVC; built results (or
``--build``) go through `dvc repro` as before; a bad id is one line and exit code 2."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
TOOLS = ("show_table.py", "committed_run.py", "readme_results.py")
COMMIT = "0123456789abcdef0123456789abcdef01234567"
RUN_MD = f"""# How these results were made

- command: `make reproduce-cpu` (`tools/reproduce_cpu.sh`): `dvc repro` of the whole DAG
  on `profiles/other.yaml` merged onto `params.yaml`, seeds [0, 1, 2],
  3 at a time
- source commit: {COMMIT} (a subject)
- finished: 2026-12-19 09:00 UTC
- wall time: 612 min 5 s for `dvc repro` in 4 sitting(s)
"""
TABLE = "**Table 6.4** — Discovery: rewards with and without filtering\n\n| a | b |\n"


@pytest.fixture
def checkout(tmp_path: Path) -> Path:
    """The tools, params and a committed run, no reports/; a `dvc` on PATH that records
    its arguments and fails."""
    (tmp_path / "tools").mkdir()
    for name in TOOLS:
        shutil.copy(ROOT / "tools" / name, tmp_path / "tools" / name)
    shutil.copy(ROOT / "params.yaml", tmp_path / "params.yaml")
    results = tmp_path / "docs" / "results" / "cpu"
    (results / "tables").mkdir(parents=True)
    (results / "figures").mkdir()
    (results / "RUN.md").write_text(RUN_MD)
    (results / "tables" / "table_6.4.md").write_text(TABLE)
    (results / "figures" / "figure_6.1.png").write_bytes(b"png")
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    dvc = bin_dir / "dvc"
    dvc.write_text(f'#!/bin/sh\necho "$@" >> {tmp_path / "dvc_calls"}\nexit 3\n')
    dvc.chmod(0o755)
    return tmp_path


def show(checkout: Path, *args: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "PATH": f"{checkout / 'bin'}{os.pathsep}{os.environ['PATH']}"}
    return subprocess.run(
        [sys.executable, str(checkout / "tools" / "show_table.py"), *args],
        cwd=checkout,
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )


def dvc_calls(checkout: Path) -> list[str]:
    calls = checkout / "dvc_calls"
    return calls.read_text().splitlines() if calls.exists() else []


def test_no_results_prints_the_committed_table_labelled_and_how_to_rebuild(checkout: Path):
    result = show(checkout, "6.4")
    assert result.returncode == 0, result.stderr
    header = result.stdout.splitlines()[0]
    assert f"commit {COMMIT[:7]}" in header and "profile profiles/other.yaml" in header
    assert TABLE.strip() in result.stdout
    assert "make table-6.4 BUILD=1 (dvc repro detection_tables@discovery)" in result.stdout
    assert "make reproduce-cpu, the whole DAG on profiles/other.yaml: 612 min 5 s" in result.stdout
    assert dvc_calls(checkout) == []


def test_no_results_prints_the_committed_figures_path(checkout: Path):
    result = show(checkout, "--figure", "6.1")
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert f"commit {COMMIT[:7]}" in lines[0]
    assert lines[1] == "docs/results/cpu/figures/figure_6.1.png"
    assert "make figure-6.1 BUILD=1 (dvc repro train_coop@discovery)" in result.stdout
    assert dvc_calls(checkout) == []


@pytest.mark.parametrize(
    ("made", "args"),
    [
        (None, ("--build", "6.4")),
        ("reports/tables/table_6.4.md", ("6.4",)),
        ("reports/scenarios/discovery/detection/", ("6.4",)),
        ("reports/figures/figure_6.1.png", ("--figure", "6.1")),
    ],
)
def test_built_results_or_build_rebuild_with_dvc(checkout: Path, made: str | None, args):
    if made is not None:
        path = checkout / made
        path.parent.mkdir(parents=True, exist_ok=True)
        if made.endswith("/"):
            path.mkdir()
        else:
            path.write_text("")
    result = show(checkout, *args)
    assert result.returncode == 3  # the fake dvc's
    assert len(dvc_calls(checkout)) == 1 and dvc_calls(checkout)[0].startswith("repro ")


@pytest.mark.parametrize("args", [("6.99",), ("--figure", "6.9")])
def test_an_unknown_id_is_one_line_and_exit_2(checkout: Path, args):
    result = show(checkout, *args)
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and repr(args[-1]) in result.stderr
    assert result.stdout == ""


def test_a_committed_run_without_the_table_is_one_line_and_exit_2(checkout: Path):
    (checkout / "docs" / "results" / "cpu" / "tables" / "table_6.4.md").unlink()
    result = show(checkout, "6.4")
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and "make table-6.4 BUILD=1" in result.stderr
    assert dvc_calls(checkout) == []


def test_make_passes_build_through():
    dry = subprocess.run(
        ["make", "-n", "table-6.4", "figure-6.1", "BUILD=1"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert "tools/show_table.py --build 6.4" in dry.stdout
    assert "tools/show_table.py --build --figure 6.1" in dry.stdout
