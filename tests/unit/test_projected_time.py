"""What `make reproduce` prints before it trains: the thesis profile's wall time projected
from the committed measurement, to params.yaml's own counts, and the faster target."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from advcomm.cli import load_params

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tools"))

import projected_time  # noqa: E402
from committed_run import committed_run  # noqa: E402

THESIS = load_params(ROOT / "params.yaml")
MEASURED = projected_time.MEASUREMENTS[0]


def hours(params) -> float:
    return sum(t.projected_s for t in projected_time.stage_times(MEASURED.csv, params)) / 3600


def test_the_projection_follows_params_counts():
    times = {t.stage: t for t in projected_time.stage_times(MEASURED.csv, THESIS)}
    coop = times["train_coop@vip"]
    assert coop.thesis_units == THESIS.schedule.cooperative_iterations
    assert times["train_detector@vip"].thesis_units == THESIS.detection.epochs
    fewer = THESIS.model_copy(
        update={"schedule": THESIS.schedule.model_copy(update={"cooperative_iterations": 500})}
    )
    cut = (THESIS.schedule.cooperative_iterations - 500) * sum(
        t.per_unit_s for name, t in times.items() if name.startswith("train_coop@")
    )
    assert hours(THESIS) - hours(fewer) == pytest.approx(cut / 3600)


def test_make_reproduce_prints_the_projection_and_the_faster_target(monkeypatch):
    monkeypatch.setattr(projected_time, "resolve_device", lambda device: "cpu")
    lines = projected_time.projection(THESIS)
    text = "\n".join(lines)
    assert f"{hours(THESIS):.1f} h for one seed" in text
    assert f"{hours(THESIS) * len(THESIS.seeds):.1f} h for its {len(THESIS.seeds)} seeds" in text
    assert "benchmarks/results/thesis_time_cpu2.csv" in text and MEASURED.machine in text
    assert "no measurement" not in text
    assert lines[-1] == f"faster: {committed_run().faster_target()}"
    assert committed_run().wall in lines[-1]


def test_a_machine_without_a_measurement_is_told_what_the_figure_is_based_on(monkeypatch):
    monkeypatch.setattr(projected_time, "resolve_device", lambda device: "cuda")
    monkeypatch.setattr(projected_time, "this_machine", lambda device: "a GPU box")
    text = "\n".join(projected_time.projection(THESIS))
    assert "no measurement on cuda is committed, so this is the cpu's time" in text
    assert "make time-thesis" in text


def test_make_reproduce_prints_before_it_trains():
    dry = subprocess.run(
        ["make", "-n", "reproduce"], cwd=ROOT, capture_output=True, text=True, timeout=60
    )
    commands = [
        line for line in dry.stdout.splitlines() if "projected_time" in line or "dvc" in line
    ]
    assert [c.split()[-1] for c in commands] == ["tools/projected_time.py", "repro"]


def test_a_missing_committed_file_is_one_line_and_exit_2(monkeypatch, capsys):
    def missing():
        raise projected_time.ResultsError("docs/results/cpu/RUN.md is missing")

    monkeypatch.setattr(projected_time, "resolve_device", lambda device: "cpu")
    monkeypatch.setattr(projected_time, "committed_run", missing)
    with pytest.raises(SystemExit) as exit_:
        projected_time.main()
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert err == "projected_time: docs/results/cpu/RUN.md is missing\n"
