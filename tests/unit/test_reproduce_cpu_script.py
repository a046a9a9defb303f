"""tools/reproduce_cpu.sh: a killed run goes on, and its wall time sums every sitting.

A stand-in ``dvc`` on PATH plays the DAG (it writes a report), so the script's own logic
(resume, the sittings' bookkeeping, RUN.md) runs for real in seconds.
"""

from __future__ import annotations

import os
import re
import stat
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[2] / "tools" / "reproduce_cpu.sh"
sys.path.insert(0, str(SCRIPT.parent))

import readme_results  # noqa: E402


def run_script(tmp_path: Path, *args: str) -> subprocess.CompletedProcess:
    fake_bin = tmp_path / "bin"
    fake_bin.mkdir(exist_ok=True)
    dvc = fake_bin / "dvc"
    dvc.write_text("#!/usr/bin/env bash\nmkdir -p reports && echo report > reports/REPORT.md\n")
    dvc.chmod(dvc.stat().st_mode | stat.S_IEXEC)
    env = {
        **os.environ,
        "PATH": f"{fake_bin}:{Path(sys.executable).parent}:{os.environ['PATH']}",
        "REPRODUCE_CPU_OUT": str(tmp_path / "results"),
    }
    return subprocess.run(
        ["bash", str(SCRIPT), *args], env=env, capture_output=True, text=True, timeout=60
    )


def make_run(dest: Path) -> str:
    """A copy that a killed sitting left: a git repository with params and a data folder."""
    dest.mkdir()
    (dest / "params.yaml").write_text("seeds: [0, 1, 2]\nparallel: {workers: 2}\n")
    (dest / "data" / "vip" / "coop").mkdir(parents=True)
    (dest / "data" / "vip" / "coop" / "curve.csv").write_text("iteration\n1\n")
    git = ["git", "-C", str(dest), "-c", "user.name=t", "-c", "user.email=t@localhost"]
    subprocess.run(["git", "init", "-q", str(dest)], check=True)
    subprocess.run([*git, "add", "-A"], check=True)
    subprocess.run([*git, "commit", "-qm", "run"], check=True)
    return subprocess.run(
        [*git, "rev-parse", "HEAD"], check=True, capture_output=True, text=True
    ).stdout.strip()


def test_resume_sums_the_sittings_of_the_copys_commit(tmp_path: Path) -> None:
    dest = tmp_path / "cpu-run"
    commit = make_run(dest)
    sittings = dest / ".dvc" / "tmp" / "reproduce-wall"
    sittings.mkdir(parents=True)
    (sittings / "1000").write_text(f"{commit} 1000 1600\n")  # killed after 10 min
    (sittings / "500").write_text(f"{'0' * 40} 500 9500\n")  # older code: not counted

    done = run_script(tmp_path, "--resume", str(dest))

    assert done.returncode == 0, done.stderr
    run_md = (tmp_path / "results" / "RUN.md").read_text()
    minutes = re.search(r"wall time: (\d+) min (\d+) s for `dvc repro` in 2 sitting", run_md)
    assert minutes is not None, run_md
    assert int(minutes[1]) == 10  # this sitting took seconds; the older commit's 2.5 h is out
    earlier = "- before this code, in the same copy: 150 min 0 s of `dvc repro`\n  in 1 sitting(s)"
    assert f"{earlier} on commit(s) 0000000;" in run_md  # reported apart: DVC kept some
    assert (tmp_path / "results" / "REPORT.md").read_text() == "report\n"
    assert (tmp_path / "results" / "curves" / "vip" / "coop" / "curve.csv").exists()
    assert len(list(sittings.glob("[0-9]*"))) == 3  # the new sitting was recorded


def test_resume_without_a_run_is_refused(tmp_path: Path) -> None:
    missing = tmp_path / "nothing-here"

    refused = run_script(tmp_path, "--resume", str(missing))

    assert refused.returncode == 2
    assert refused.stderr.strip() == f"reproduce-cpu --resume: {missing} holds no run to resume"
    assert not (tmp_path / "results").exists()


def test_run_md_names_what_was_changed_in_the_copy_and_keeps_the_diff(tmp_path: Path) -> None:
    dest = tmp_path / "cpu-run"
    make_run(dest)
    (dest / "params.yaml").write_text("seeds: [0, 1, 2]\nparallel: {workers: 3}\n")  # mid-run
    (dest / "dvc.lock").write_text("stages: {}\n")  # DVC's own bookkeeping: not listed

    assert run_script(tmp_path, "--resume", str(dest)).returncode == 0

    run_md = (tmp_path / "results" / "RUN.md").read_text()
    assert "- changed in the copy since that commit: `params.yaml`\n" in run_md
    assert "3 at a time" in run_md
    diff = (tmp_path / "results" / "copy.diff").read_text()
    assert "-parallel: {workers: 2}" in diff and "+parallel: {workers: 3}" in diff
    assert "dvc.lock" not in diff


def test_the_readme_summary_reads_the_run_md_the_script_writes(tmp_path: Path) -> None:
    dest = tmp_path / "cpu-run"
    commit = make_run(dest)

    assert run_script(tmp_path, "--resume", str(dest)).returncode == 0

    run_md = (tmp_path / "results" / "RUN.md").read_text()
    assert "- changed in the copy since that commit: nothing\n" in run_md
    assert "before this code" not in run_md  # no sitting of other code in this copy
    facts = readme_results.run_facts(run_md)
    assert facts["commit"] == commit[:7] and facts["seeds"] == "0, 1, 2"
    assert facts["sittings"] == "1" and re.fullmatch(r"\d+ min \d+ s", facts["wall"])


def test_resume_leaves_the_copys_code_alone(tmp_path: Path) -> None:
    dest = tmp_path / "cpu-run"
    commit = make_run(dest)

    assert run_script(tmp_path, "--resume", str(dest)).returncode == 0

    head = subprocess.run(
        ["git", "-C", str(dest), "rev-parse", "HEAD"], capture_output=True, text=True
    ).stdout.strip()
    assert head == commit  # nothing of this checkout was copied in or committed


def test_status_reports_the_sittings_and_the_curves_being_written(tmp_path: Path) -> None:
    dest = tmp_path / "cpu-run"
    commit = make_run(dest)
    curve = dest / "data" / "vip" / "coop" / "curve.csv"
    curve.write_text("iteration,frames\n1,8000\n2,8000\n")
    os.utime(curve, (3000, 3000))  # written during the sitting that began at 2000
    done = dest / "data" / "vip" / "adv" / "curve.csv"
    done.parent.mkdir(parents=True)
    done.write_text("iteration,frames\n1,8000\n")
    os.utime(done, (1500, 1500))  # finished in the sitting before
    written_now = ("vip/adv/malicious", "discovery/adv/malicious", "vip/ensemble")
    for written in (*written_now, "discovery/adv/adaptive_median_aggregation"):
        curve_of = dest / "data" / written / "curve.csv"
        curve_of.parent.mkdir(parents=True)
        curve_of.write_text("iteration,frames\n1,8000\n")
        os.utime(curve_of, (3000, 3000))
    with (dest / "params.yaml").open("a") as params:
        params.write(
            "schedule: {cooperative_iterations: 120, adversary_iterations: 150,"
            " ensemble_iterations: 30, adaptive_iterations: 40}\n"
            "scenarios: {vip: {schedule: {adversary_iterations: 20}},"
            " discovery: {schedule: {adversary_iterations: null}}}\n"
        )
    sittings = dest / ".dvc" / "tmp" / "reproduce-wall"
    sittings.mkdir(parents=True)
    (sittings / "1000").write_text(f"{commit} 1000 1600\n")
    (sittings / "2000").write_text(f"{commit} 2000 5600\n")  # an hour, then killed
    (sittings / "500").write_text(f"{'0' * 40} 500 9500\n")  # older code: not counted

    status = run_script(tmp_path, "--status", str(dest))

    assert status.returncode == 0, status.stderr
    assert "2 sitting(s) so far, 1 h 10 min of dvc repro; stopped" in status.stdout
    assert "data/vip/coop/curve.csv: 2 of 120" in status.stdout
    assert "data/vip/adv/malicious/curve.csv: 1 of 20" in status.stdout  # the scenario's own
    assert "data/discovery/adv/malicious/curve.csv: 1 of 150" in status.stdout
    assert "data/vip/ensemble/curve.csv: 1 of 30" in status.stdout
    assert "adv/adaptive_median_aggregation/curve.csv: 1 of 40" in status.stdout
    assert "adv/curve.csv" not in status.stdout
    assert not (tmp_path / "results").exists()  # nothing ran, nothing was copied


def test_status_of_a_run_that_has_not_sat_yet(tmp_path: Path) -> None:
    dest = tmp_path / "cpu-run"
    make_run(dest)

    status = run_script(tmp_path, "--status", str(dest))

    assert status.returncode == 0, status.stderr
    assert status.stdout.strip().endswith(": no sitting yet")


def test_status_without_a_run_is_refused(tmp_path: Path) -> None:
    missing = tmp_path / "nothing-here"

    refused = run_script(tmp_path, "--status", str(missing))

    assert refused.returncode == 2
    assert refused.stderr.strip() == f"reproduce-cpu --status: {missing} holds no run"
