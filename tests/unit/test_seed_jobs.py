"""Per-seed jobs: paths per seed, a finished seed kept, only changed or new seeds re-run."""

import argparse
import json
from pathlib import Path

import pytest
import yaml

from advcomm.params import parse_params
from advcomm.seed_jobs import SeedJob, run_per_seed, seed_jobs
from advcomm.validation import InputFileError

ROOT = Path(__file__).resolve().parents[2]


def params(seeds, **changes):
    raw = yaml.safe_load((ROOT / "params.yaml").read_text())
    raw.update(seeds=seeds, parallel={"workers": 1}, **changes)
    return parse_params(raw)


@pytest.fixture(autouse=True)
def tracking(tmp_path, monkeypatch):
    monkeypatch.setenv("MLFLOW_TRACKING_URI", f"sqlite:///{tmp_path / 'mlflow.db'}")


def options(tmp_path: Path) -> argparse.Namespace:
    (tmp_path / "in").mkdir(exist_ok=True)
    for seed in range(4):
        path = tmp_path / "in" / f"seed_{seed}.txt"
        if not path.exists():
            path.write_text(f"input {seed}")
    return argparse.Namespace(
        params=tmp_path / "params.yaml",
        scenario="vip",
        source=tmp_path / "in" / "seed_{seed}.txt",
        out=tmp_path / "out" / "seed_{seed}.json",
    )


class Recorder:
    """A job that writes its seed, its input and its params' collect.episodes."""

    def __init__(self):
        self.ran: list[int] = []

    def __call__(self, job: SeedJob) -> None:
        self.ran.append(job.seed)
        job.out.parent.mkdir(parents=True, exist_ok=True)
        record = {"seed": job.params.seed, "input": job.args.source.read_text()}
        job.out.write_text(json.dumps(record))


def run(tmp_path, seeds, recorder, args=None, **changes):
    args = args or options(tmp_path)
    return run_per_seed("demo", args, params(seeds, **changes), recorder, params_keys=("collect",))


def test_each_seed_gets_its_paths_and_params_of_its_own_seed(tmp_path):
    jobs = seed_jobs("demo", options(tmp_path), params([3, 5]))
    assert [j.seed for j in jobs] == [3, 5]
    assert jobs[1].args.out == tmp_path / "out" / "seed_5.json"
    assert jobs[1].args.source == tmp_path / "in" / "seed_5.txt"
    assert jobs[1].params.seeds == [5] and jobs[1].params.seed == 5
    assert jobs[1].args.params == tmp_path / "params.yaml"  # not a per-seed path


def test_an_out_without_a_seed_is_refused(tmp_path):
    args = options(tmp_path)
    args.out = tmp_path / "out.json"
    with pytest.raises(InputFileError, match=r"holds no \{seed\}"):
        seed_jobs("demo", args, params([0, 1]))


def test_a_missing_input_is_named_before_any_job_runs(tmp_path):
    args = options(tmp_path)
    (tmp_path / "in" / "seed_1.txt").unlink()
    recorder = Recorder()
    with pytest.raises(InputFileError, match=r"seed 1: input not found: .*seed_1\.txt"):
        run(tmp_path, [0, 1], recorder, args)
    assert recorder.ran == []


def test_finished_seeds_are_kept_and_an_added_seed_runs_alone(tmp_path):
    first = Recorder()
    run(tmp_path, [0, 1], first)
    assert first.ran == [0, 1]
    again = Recorder()
    run(tmp_path, [0, 1], again)
    assert again.ran == []
    added = Recorder()
    run(tmp_path, [0, 1, 2], added)
    assert added.ran == [2]
    assert json.loads((tmp_path / "out" / "seed_2.json").read_text())["seed"] == 2


def test_a_changed_input_reruns_only_its_seed(tmp_path):
    run(tmp_path, [0, 1], Recorder())
    (tmp_path / "in" / "seed_1.txt").write_text("changed")
    rerun = Recorder()
    run(tmp_path, [0, 1], rerun)
    assert rerun.ran == [1]
    assert json.loads((tmp_path / "out" / "seed_1.json").read_text())["input"] == "changed"


def test_a_changed_declared_param_reruns_every_seed_and_another_does_not(tmp_path):
    run(tmp_path, [0, 1], Recorder())
    undeclared = Recorder()
    run(tmp_path, [0, 1], undeclared, stats={"lag": 2})
    assert undeclared.ran == []
    declared = Recorder()
    run(tmp_path, [0, 1], declared, collect={"episodes": 7})
    assert declared.ran == [0, 1]


def test_a_failed_seed_keeps_the_seeds_finished_before_it(tmp_path):
    class FailsOnOne(Recorder):
        def __call__(self, job):
            if job.seed == 1:
                raise RuntimeError("boom")
            super().__call__(job)

    with pytest.raises(RuntimeError, match="boom"):
        run(tmp_path, [0, 1], FailsOnOne())
    after = Recorder()
    run(tmp_path, [0, 1], after)
    assert after.ran == [1]


def test_a_deleted_output_is_recomputed(tmp_path):
    run(tmp_path, [0, 1], Recorder())
    (tmp_path / "out" / "seed_0.json").unlink()
    rerun = Recorder()
    run(tmp_path, [0, 1], rerun)
    assert rerun.ran == [0]
