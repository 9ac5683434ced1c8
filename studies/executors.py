"""``concurrent.futures``-style executors for the sweep: inline, local processes, or Dask.

The sweep engine only calls ``submit`` and waits on the returned futures, so every backend
runs the same code path. Dask is optional (``pip install .[dask]``): ``--dask local`` starts a
LocalCluster, ``--dask tcp://host:8786`` connects to a running scheduler (workers must have
this package importable), with a short connection timeout and a one-line error.
"""
from __future__ import annotations

import ctypes
import multiprocessing
import os
import signal
import sys
import threading
import time
from concurrent.futures import Executor, Future, ProcessPoolExecutor
from contextlib import contextmanager
from typing import Any, Callable, Iterator

from wave_actuator_ocp.models.errors import InputError

DASK_TIMEOUT_S = 5.0
WATCH_PARENT_S = 0.5  #: how often a pool worker checks that its parent is alive, s
_PR_SET_PDEATHSIG = 1  #: prctl option (linux/prctl.h)
_STOP_SIGNALS = {signal.SIGINT, signal.SIGTERM}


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


def _watch_parent(parent: int) -> None:
    while True:
        time.sleep(WATCH_PARENT_S)
        if os.getppid() != parent:
            os._exit(1)


def _worker_init(parent: int) -> None:
    """Initializer of a pool worker: Ctrl-C is the parent's to handle (it stops the pool);
    the worker dies with its parent process (``PR_SET_PDEATHSIG`` on Linux, and a thread
    that watches the parent pid everywhere)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if hasattr(signal, "pthread_sigmask"):  # blocked while the pool started it
        signal.pthread_sigmask(signal.SIG_UNBLOCK, _STOP_SIGNALS)
    if sys.platform.startswith("linux"):
        try:
            ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL),
                                                    0, 0, 0)
        except (OSError, AttributeError):  # pragma: no cover - no usable libc
            pass
    if os.getppid() != parent:  # the parent died before the line above
        os._exit(1)
    threading.Thread(target=_watch_parent, args=(parent,), name="watch-parent",
                     daemon=True).start()


@contextmanager
def _stop_signals_blocked() -> Iterator[None]:
    """SIGINT and SIGTERM held back (not lost) in this thread: a worker started meanwhile
    inherits the mask and sets its own handling before it takes them (:func:`_worker_init`)."""
    if not hasattr(signal, "pthread_sigmask"):  # pragma: no cover - not POSIX
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, _STOP_SIGNALS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


#: The warnings filter the resource tracker is started with (see :func:`_quiet_resource_tracker`).
TRACKER_FILTER = "ignore::UserWarning:multiprocessing.resource_tracker"


def _quiet_resource_tracker() -> None:
    """multiprocessing's resource tracker (a process of its own, started with the first
    semaphore) unlinks the semaphores of workers killed on Ctrl-C or SIGTERM and says so in
    UserWarnings on stderr, after the one ``interrupted`` line; it takes its warnings filter
    from this interpreter's ``-W`` options, so the filter is added there before it starts."""
    if TRACKER_FILTER not in sys.warnoptions:
        sys.warnoptions.append(TRACKER_FILTER)


class WorkerPool(ProcessPoolExecutor):
    """Spawned worker processes that ignore Ctrl-C and die with this process, even when it
    is killed (``kill -9``); :meth:`terminate` stops them at once."""

    def __init__(self, max_workers: int) -> None:
        _quiet_resource_tracker()
        super().__init__(max_workers=max_workers,
                         mp_context=multiprocessing.get_context("spawn"),
                         initializer=_worker_init, initargs=(os.getpid(),))

    def _adjust_process_count(self) -> None:  # where the pool starts its workers
        with _stop_signals_blocked():
            super()._adjust_process_count()

    def terminate(self) -> None:
        """Kill the workers (their tasks are abandoned) and shut down without waiting."""
        procs = list((getattr(self, "_processes", None) or {}).values())
        for p in procs:
            if p.is_alive():
                p.kill()
        self.shutdown(wait=False, cancel_futures=True)
        for p in procs:
            p.join(1.0)


@contextmanager
def worker_pool(workers: int) -> Iterator[WorkerPool]:
    """A :class:`WorkerPool`; on any exception (Ctrl-C, SIGTERM, a failure) its workers are
    killed at once instead of finishing their tasks."""
    ex = WorkerPool(workers)
    try:
        yield ex
    except BaseException:
        ex.terminate()
        raise
    finally:
        ex.shutdown(wait=True, cancel_futures=True)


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
    with worker_pool(n) as ex:
        yield ex, n


#: Most parallel workers accepted (a process each).
MAX_WORKERS = 512


def check_executor(workers: int | None = None, dask: str | None = None,
                   dask_timeout: float | None = None) -> None:
    """InputError now, before anything is written, when :func:`open_executor` would refuse
    these settings: ``workers`` < 1, Dask not installed, no scheduler answering at the
    address (it is connected to and left; ``local`` starts no cluster here)."""
    if workers is not None:
        from wave_actuator_ocp.models.errors import check_int  # noqa: PLC0415
        check_int("workers", workers, 1, MAX_WORKERS)
    if not dask:
        return
    check_dask_address(dask)
    try:
        import distributed  # noqa: F401
    except ImportError:
        raise InputError("dask", "available: install the optional extra "
                         "(pip install 'wave-actuator-ocp[dask]')") from None
    if dask != "local":
        timeout = DASK_TIMEOUT_S if dask_timeout is None else dask_timeout
        client, _ = _dask_client(dask, 1, False, timeout)
        client.close()
