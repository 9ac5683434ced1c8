"""``concurrent.futures``-style executors for the sweep: inline, local processes, or Dask.

The sweep engine only calls ``submit`` and waits on the returned futures, so every backend
runs the same code path. Dask is optional (``pip install .[dask]``): ``--dask local`` starts a
LocalCluster, ``--dask tcp://host:8786`` connects to a running scheduler (workers must have
this package importable), with a short connection timeout and a one-line error.
"""
from __future__ import annotations

import multiprocessing
import os
from concurrent.futures import Executor, Future, ProcessPoolExecutor
from contextlib import contextmanager
from typing import Any, Callable, Iterator

from wave_actuator_ocp.models.errors import InputError

DASK_TIMEOUT_S = 5.0


class InlineExecutor(Executor):
    """Runs each task at ``submit`` in the calling process (workers = 1; no pickling)."""

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future:
        fut: Future = Future()
        try:
            fut.set_result(fn(*args, **kwargs))
        except BaseException as exc:  # noqa: BLE001 - handed to the caller via the future
            fut.set_exception(exc)
        return fut


def default_workers() -> int:
    """Usable cores of this machine."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - non-Linux
        return max(1, os.cpu_count() or 1)


def check_dask_address(address: str) -> str:
    """``local`` or something that looks like a scheduler address (InputError otherwise)."""
    if address != "local" and "://" not in address and ":" not in address:
        raise InputError("dask", "'local' or a scheduler address such as tcp://host:8786",
                         address)
    return address


def _dask_client(address: str, workers: int, processes: bool, timeout: float):
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise InputError("dask", "available: install the optional extra "
                         "(pip install 'wave-actuator-ocp[dask]')") from None
    if address == "local":
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=processes,
                               dashboard_address=None, silence_logs=40)
        return Client(cluster), cluster
    check_dask_address(address)
    try:
        return Client(address, timeout=f"{timeout}s"), None
    except (OSError, TimeoutError) as exc:
        raise InputError("dask", f"a reachable Dask scheduler (none answered at {address} "
                         f"within {timeout:g} s: {type(exc).__name__})") from None


@contextmanager
def open_executor(workers: int | None = None, dask: str | None = None,
                  dask_processes: bool = True, dask_timeout: float | None = None
                  ) -> Iterator[tuple[Executor, int]]:
    """(executor, slots): Dask if ``dask`` is given, else processes (inline for 1 worker).

    ``slots`` is how many tasks may run at once (the engine keeps that many in flight).
    """
    n = default_workers() if workers is None else int(workers)
    if n < 1:
        raise InputError("workers", ">= 1", workers)
    if dask:
        timeout = DASK_TIMEOUT_S if dask_timeout is None else dask_timeout
        client, cluster = _dask_client(dask, n, dask_processes, timeout)
        try:
            slots = sum(client.nthreads().values()) or n
            with client.get_executor(pure=False) as ex:
                yield ex, slots
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
        return
    if n == 1:
        yield InlineExecutor(), 1
        return
    ex = ProcessPoolExecutor(max_workers=n, mp_context=multiprocessing.get_context("spawn"))
    try:
        yield ex, n
    finally:
        ex.shutdown(wait=True, cancel_futures=True)
