"""Independent jobs of one stage, side by side: on this machine, or on a Ray cluster.

At most ``parallel.workers`` jobs are in flight, and each is noted as it finishes, so a
run killed half-way keeps the jobs that completed. On this machine each job runs in a
forked child of the stage's process, which inherits its imports: a job starts at once,
where a fresh Ray instance and its workers' imports cost about 11 s per stage here
(docs/decisions.md, "Seeds"). With one worker, or one job, the jobs run in this process.
On a Ray cluster (``parallel.address``; ``"local"``: a fresh Ray instance on this machine)
Ray places them; its nodes must see the project at the same path (a shared filesystem):
each job changes into it first, and says so if it cannot (docs/architecture.md).
"""

from __future__ import annotations

import contextlib
import ctypes
import multiprocessing
import os
import signal
import socket
from collections.abc import Callable, Sequence
from multiprocessing.connection import Connection, wait
from pathlib import Path

from tqdm import tqdm

from advcomm.params import ParallelParams

# the stage's environment that its jobs need on every node (PYTHONPATH: a scratch copy's code)
FORWARDED_ENV = ("MLFLOW_TRACKING_URI", "DVC_STAGE", "OMP_NUM_THREADS", "PYTHONPATH")
LOCAL_NODE_IP = "127.0.0.2"  # loopback that Ray does not map to the network address
# tqdm's monitor thread takes its lock now and then: forked while it held it, a job's own
# progress bar would wait for ever. Without it, the stage's process forks with one thread.
tqdm.monitor_interval = 0


def worker_count(parallel: ParallelParams) -> int:
    """``parallel.workers``, or one per CPU core of this machine when it is 0."""
    return parallel.workers or os.cpu_count() or 1


def _in_project(root: str, call: Callable[[], None]) -> None:
    """A job on a Ray worker, run in the project folder."""
    if not Path(root).is_dir():
        raise RuntimeError(
            f"node {socket.gethostname()} does not see {root}: a Ray cluster needs the "
            "project on a filesystem every node mounts at the same path"
        )
    os.chdir(root)
    call()


def _child(call: Callable[[], None], report: Connection) -> None:
    """A forked job: it dies with the stage, and sends back ``None`` or its error."""
    # Linux: SIGTERM when the stage's process dies, so no job outlives a killed stage
    with contextlib.suppress(AttributeError, OSError):
        ctypes.CDLL(None).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    try:
        call()
        report.send(None)
    except BaseException as err:  # whatever it was, the stage raises it
        try:
            report.send(err)
        except Exception:  # an error that does not pickle is sent as its text
            report.send(RuntimeError(f"{type(err).__name__}: {err}"))


def _forked(
    calls: Sequence[Callable[[], None]],
    labels: Sequence[str],
    workers: int,
    on_done: Callable[[int], None],
) -> None:
    fork = multiprocessing.get_context("fork")
    queue = list(range(len(calls)))
    running: dict[Connection, tuple[int, multiprocessing.process.BaseProcess]] = {}
    try:
        with tqdm(total=len(calls), desc="jobs", unit="job") as bar:
            while queue or running:
                while queue and len(running) < workers:
                    index = queue.pop(0)
                    receive, send = fork.Pipe(duplex=False)
                    child = fork.Process(target=_child, args=(calls[index], send))
                    child.start()
                    send.close()
                    running[receive] = (index, child)
                    bar.write(f"started {labels[index]}")
                for receive in wait(list(running)):
                    index, child = running.pop(receive)
                    try:
                        error = receive.recv()
                    except EOFError:  # it died without a word: killed, or out of memory
                        child.join()
                        error = RuntimeError(f"{labels[index]}: exit code {child.exitcode}")
                    child.join()
                    if error is not None:
                        raise error
                    on_done(index)
                    bar.update()
    finally:
        for _, child in running.values():
            child.terminate()
            child.join()


def _on_ray(
    calls: Sequence[Callable[[], None]],
    labels: Sequence[str],
    parallel: ParallelParams,
    workers: int,
    on_done: Callable[[int], None],
) -> None:
    import ray

    env = {name: os.environ[name] for name in FORWARDED_ENV if name in os.environ}
    runtime_env = {"env_vars": env}
    if parallel.address == "local":
        ray.init(  # a fresh instance, even where a cluster runs on this machine
            address="local",
            num_cpus=workers,
            include_dashboard=False,
            _node_ip_address=LOCAL_NODE_IP,
            runtime_env=runtime_env,
        )
    else:
        ray.init(address=parallel.address, runtime_env=runtime_env)
    job = ray.remote(num_cpus=1, max_retries=0)(_in_project)
    queue = list(range(len(calls)))
    in_flight: dict = {}
    try:
        with tqdm(total=len(calls), desc="jobs", unit="job") as bar:
            while queue or in_flight:
                while queue and len(in_flight) < workers:
                    index = queue.pop(0)
                    in_flight[job.remote(os.getcwd(), calls[index])] = index
                    bar.write(f"started {labels[index]}")
                (ready,), _ = ray.wait(list(in_flight), num_returns=1)
                index = in_flight.pop(ready)
                try:
                    ray.get(ready)
                except ray.exceptions.RayTaskError as err:
                    raise err.cause from None
                on_done(index)
                bar.update()
    finally:
        ray.shutdown()


def run_jobs(
    calls: Sequence[Callable[[], None]],
    labels: Sequence[str],
    parallel: ParallelParams,
    *,
    on_done: Callable[[int], None],
) -> None:
    """Run every call, at most ``worker_count(parallel)`` at a time; ``on_done(i)`` after
    call ``i`` returns. The first failure stops the rest and is raised as it was."""
    if not calls:
        return
    workers = min(worker_count(parallel), len(calls))
    if parallel.address is not None:
        _on_ray(calls, labels, parallel, workers, on_done)
        return
    if workers > 1:
        _forked(calls, labels, workers, on_done)
        return
    for index, call in enumerate(calls):
        print(f"running {labels[index]}")
        call()
        on_done(index)
