"""The engine runs a stage's jobs side by side in forked children, or inline with one
worker (on a Ray cluster: tests/e2e/test_extension_on_cluster.py)."""

import os
import threading
from functools import partial
from pathlib import Path

import pytest

from advcomm.engine import run_jobs
from advcomm.params import ParallelParams
from advcomm.validation import InputFileError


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


class Unpicklable(Exception):
    def __init__(self) -> None:
        super().__init__("holds a lock")
        self.lock = threading.Lock()


def raise_unpicklable() -> None:
    raise Unpicklable()


def test_an_error_that_does_not_pickle_comes_back_as_its_text():
    with pytest.raises(RuntimeError, match="Unpicklable: holds a lock"):
        run_jobs(
            [raise_unpicklable, raise_unpicklable],
            ["a", "b"],
            ParallelParams(workers=2),
            on_done=lambda index: None,
        )


def test_a_job_that_dies_is_named(tmp_path):
    done: list[int] = []
    with pytest.raises(RuntimeError, match=r"^killed: exit code 3$"):
        run_jobs(
            [partial(os._exit, 3), partial(write_pid, tmp_path / "ok.txt")],
            ["killed", "ok"],
            ParallelParams(workers=2),
            on_done=done.append,
        )
    assert 0 not in done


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
