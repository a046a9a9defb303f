"""The engine runs a stage's jobs side by side on a local Ray, or inline with one worker."""

import os
import sys
from functools import partial
from pathlib import Path

import pytest
import ray

from advcomm.engine import run_jobs
from advcomm.params import ParallelParams
from advcomm.validation import InputFileError

ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])  # tests are not installed


def write_pid(path: Path) -> None:
    path.write_text(str(os.getpid()))


def fail(path: Path) -> None:
    raise InputFileError(f"{path}: corrupt")


def test_two_workers_run_every_job_in_other_processes(tmp_path):
    outs = [tmp_path / f"{i}.txt" for i in range(3)]
    done: list[int] = []
    run_jobs(
        [partial(write_pid, out) for out in outs],
        ["a", "b", "c"],
        ParallelParams(workers=2),
        on_done=done.append,
    )
    assert sorted(done) == [0, 1, 2]
    pids = {int(out.read_text()) for out in outs}
    assert os.getpid() not in pids


def test_a_failed_job_is_raised_as_its_own_error(tmp_path):
    with pytest.raises(InputFileError, match="corrupt"):
        run_jobs(
            [partial(write_pid, tmp_path / "ok.txt"), partial(fail, tmp_path / "bad")],
            ["ok", "bad"],
            ParallelParams(workers=2),
            on_done=lambda index: None,
        )


def test_one_worker_runs_the_jobs_here_in_order(tmp_path):
    outs = [tmp_path / f"{i}.txt" for i in range(2)]
    done: list[int] = []
    run_jobs(
        [partial(write_pid, out) for out in outs],
        ["a", "b"],
        ParallelParams(workers=1),
        on_done=done.append,
    )
    assert done == [0, 1]
    assert {int(out.read_text()) for out in outs} == {os.getpid()}
