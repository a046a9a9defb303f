"""A scenario, a detector and a defence added as docs/extending.md shows, one module each
plus the scenario's params.yaml section and the defence's name, run through the smoke DAG
unedited.

The copy's params hold only the example scenario (at the smoke profile's sizes), so the
run takes minutes; the thesis scenarios' run is tests/e2e/test_smoke_pipeline.py.
"""

import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import torch
import yaml

from docs_examples import module_blocks, params_section

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.e2e
ENV = {**os.environ, "PATH": f"{Path(sys.executable).parent}:{os.environ['PATH']}"}
KINDS = ("statistics", "scores", "filtering", "omniscient", "multi_adversary")


@pytest.fixture(scope="module")
def extended_copy(scratch_copy, tmp_path_factory) -> Path:
    dest = scratch_copy(tmp_path_factory.mktemp("extended"), ENV)
    modules = module_blocks()
    assert sorted(modules) == [
        "src/advcomm/defences/norm_clip.py",
        "src/advcomm/detection/norm.py",
        "src/advcomm/scenarios/rendezvous.py",
    ]
    for path, code in modules.items():
        (dest / path).write_text(code)
    params = yaml.safe_load((dest / "params.yaml").read_text())
    section = params_section()["scenarios"]["rendezvous"]
    params["scenarios"] = {"rendezvous": {**section, "num_envs": 2, "max_steps": 16}}
    params["detection"].update(detector="norm", options={})
    params["defences"]["run"] = ["none", "oracle", "norm_clip"]  # all six: the smoke test
    (dest / "params.yaml").write_text(yaml.safe_dump(params, sort_keys=False))
    env = {
        **ENV,
        "MLFLOW_TRACKING_URI": f"sqlite:///{dest / 'mlflow.db'}",
        "PYTHONPATH": str(dest / "src"),
    }
    result = subprocess.run(
        ["dvc", "repro"], cwd=dest, capture_output=True, text=True, env=env, timeout=1800
    )
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    return dest


def test_the_new_scenarios_stages_ran_with_the_new_detector(extended_copy):
    lock = yaml.safe_load((extended_copy / "dvc.lock").read_text())["stages"]
    types = yaml.safe_load((ROOT / "params.yaml").read_text())["agents"]["types"]
    expected = {
        "train_coop@rendezvous",
        "train_omniscient@rendezvous",
        "train_detector@rendezvous",
        "learning@rendezvous",
        "report",
        *(f"train_adversary@rendezvous-{t}" for t in types),
        *(f"filtered_rollouts@rendezvous-{t}" for t in types),
        *(f"defences@rendezvous-{d}" for d in ("none", "oracle", "norm_clip")),
    }
    assert expected <= set(lock)
    saved = torch.load(
        extended_copy / "data" / "rendezvous" / "detector" / "seed_0" / "detector.pt",
        weights_only=True,
    )
    assert saved["detector"] == "norm"
    played = pd.read_csv(
        extended_copy / "reports/scenarios/rendezvous/defences/norm_clip/seed_0.csv"
    )
    assert set(played.attack) == {"none", *types, "omniscient"}
    assert (played.defence == "norm_clip").all()


@pytest.mark.parametrize("kind", KINDS)
def test_the_report_has_its_tables_marked_not_in_the_thesis(extended_copy, kind):
    tables = extended_copy / "reports" / "tables"
    ours = pd.read_csv(tables / f"table_rendezvous-{kind}.csv")
    assert len(ours) and ours["mean_ours"].notna().all() and ours["mean_thesis"].isna().all()
    markdown = (tables / f"table_rendezvous-{kind}.md").read_text()
    assert "not in the thesis" in markdown


def test_the_report_has_the_scenarios_rows_and_verdicts(extended_copy):
    tables = extended_copy / "reports" / "tables"
    rows = set(pd.read_csv(tables / "table_rendezvous-statistics.csv").row)
    assert {"Cooperative messages", "Faulty messages", "Omniscient messages"} <= rows
    report = (extended_copy / "reports" / "REPORT.md").read_text()
    assert "Rendezvous" in report and report.count("**H1**") == 1
    assert (extended_copy / "reports" / "figures" / "figure_rendezvous-curves.png").is_file()
    assert (tables / "learning_rendezvous.csv").is_file()
