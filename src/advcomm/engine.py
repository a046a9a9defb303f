"""Independent jobs of one stage, side by side on Ray (local, or a cluster's address).

Ray places the jobs; we only keep at most ``parallel.workers`` of them in flight (Ray's
pattern for limiting pending tasks) and note each one as it finishes, so a run killed
half-way keeps the jobs that completed. With one worker, or one job, and no cluster
address, the jobs run in this process: no Ray start-up for the smoke profile's single
seed. A cluster's nodes must see the project at the same path (a shared filesystem):
each job changes into it first, and says so if it cannot (docs/architecture.md).
"""

from __future__ import annotations

import os
import socket
from collections.abc import Callable, Sequence
from pathlib import Path

from tqdm import tqdm

from advcomm.params import ParallelParams

# the stage's environment that its jobs need on every node (PYTHONPATH: a scratch copy's code)
FORWARDED_ENV = ("MLFLOW_TRACKING_URI", "DVC_STAGE", "OMP_NUM_THREADS", "PYTHONPATH")
LOCAL_NODE_IP = "127.0.0.2"  # loopback that Ray does not map to the network address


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
    if parallel.address is None:
        ray.init(  # "local": a fresh instance, even where a cluster runs on this machine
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
    if parallel.address is not None or workers > 1:
        _on_ray(calls, labels, parallel, workers, on_done)
        return
    for index, call in enumerate(calls):
        print(f"running {labels[index]}")
        call()
        on_done(index)
