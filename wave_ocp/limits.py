"""Wall-time limits and interrupts (Ctrl-C, SIGTERM) that never raise inside CasADi.

CasADi converts a Python exception raised while its C++ code runs (a signal handler called
from its interrupt checks, a callback) into its own error: IPOPT then stops with
``NonIpopt_Exception_Thrown`` and the exception is lost, or a wrapped call returns with the
exception still set (``SystemError: ... returned a result with an exception set``). So here
a signal handler only *records* the event while CasADi is on the Python stack, and the
exception is raised as soon as that call has returned to code outside CasADi:

* :func:`time_limit` sets a deadline (per thread). In the main thread a timer (SIGALRM)
  raises :class:`TaskTimeout` in Python code once it has passed; inside CasADi it is
  deferred to the call's return. IPOPT solves stop themselves at the next iteration
  (:func:`should_stop`, the iteration callback of :mod:`ocp.ipopt_stop`).
* :func:`interrupt_handlers` (installed by the command line and the main job) turns SIGINT
  into ``KeyboardInterrupt`` and SIGTERM into :class:`Terminated` the same way, and
  :func:`received` tells afterwards that one arrived, whatever swallowed it.
* :func:`check` raises what is pending: a cooperative check between steps (and the only
  check in threads other than the main one, where no signal is delivered).
"""
from __future__ import annotations

import math
import os
import signal
import sys
import threading
import time
from contextlib import contextmanager
from dataclasses import dataclass
from types import FrameType
from typing import Callable, Iterator

#: How often an expired limit is raised again when it was swallowed or deferred, s.
REPEAT_S = 0.1


class TaskTimeout(Exception):
    """A task ran past its wall-time limit."""


class Terminated(KeyboardInterrupt):
    """SIGTERM: stop as for Ctrl-C (exit code 143 instead of 130)."""


def exit_code(exc: BaseException | None = None, signum: int | None = None) -> int:
    """Shell exit code of an interrupt: 128 + signal number (SIGINT 130, SIGTERM 143)."""
    if signum is None:
        signum = signal.SIGTERM if isinstance(exc, Terminated) else signal.SIGINT
    return 128 + int(signum)


def exit_now(code: int) -> None:
    """End the process with ``code`` after the exit handlers, without the interpreter's
    teardown (after a full optimisation it frees the solver graphs for 1-2 s): for a program
    that was interrupted, once its own cleanup (``finally`` blocks) has run."""
    import atexit
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # pragma: no cover - closed or broken pipe
            pass
    os._exit(code)


# -- where the interpreter is ------------------------------------------------------------
_casadi_dir: str | None = None


def _casadi_prefix() -> str | None:
    global _casadi_dir
    if _casadi_dir is None:
        mod = sys.modules.get("casadi")
        path = getattr(mod, "__file__", None)
        if path:
            _casadi_dir = os.path.dirname(os.path.abspath(path)) + os.sep
    return _casadi_dir


def _is_casadi(frame: FrameType, prefix: str) -> bool:
    return frame.f_code.co_filename.startswith(prefix)


def in_casadi(frame: FrameType | None) -> bool:
    """True if a CasADi (Python binding) frame is on the stack from ``frame`` down: its C++
    code may be running, or have called back into Python."""
    prefix = _casadi_prefix()
    if prefix is None:
        return False
    while frame is not None:
        if _is_casadi(frame, prefix):
            return True
        frame = frame.f_back
    return False


# -- deadlines ---------------------------------------------------------------------------
@dataclass(frozen=True)
class _Limit:
    deadline: float  #: time.monotonic() value
    seconds: float  #: the limit as given, s (for the message)


_local = threading.local()


def _limits() -> list[_Limit]:
    if not hasattr(_local, "limits"):
        _local.limits = []
    return _local.limits


def remaining() -> float | None:
    """Seconds left of the innermost active limit of this thread (None: no limit)."""
    stack = _limits()
    return stack[-1].deadline - time.monotonic() if stack else None


def _expired() -> TaskTimeout | None:
    stack = _limits()
    if stack and time.monotonic() >= stack[-1].deadline:
        return TaskTimeout(f"no result within {stack[-1].seconds:g} s")
    return None


@contextmanager
def time_limit(seconds: float | None) -> Iterator[None]:
    """Raise :class:`TaskTimeout` in the block once ``seconds`` have passed (None, <= 0 or
    infinite: no limit); nested limits keep the earlier deadline.

    In the main thread a timer raises it in Python code, again every :data:`REPEAT_S` until
    the block ends (a broad ``except`` must not let the work run on unlimited); never inside
    a CasADi call (deferred to its return) - IPOPT stops itself instead. In other threads
    only :func:`check` and the IPOPT iteration callback see the limit.
    """
    if seconds is None or not 0 < seconds < math.inf:  # NaN, inf: no limit
        yield
        return
    stack = _limits()
    limit = _Limit(time.monotonic() + float(seconds), float(seconds))
    if stack and stack[-1].deadline < limit.deadline:
        limit = stack[-1]
    deadline = limit.deadline
    stack.append(limit)
    timer = hasattr(signal, "setitimer") and threading.current_thread() is threading.main_thread()
    old = None
    if timer:
        old = signal.signal(signal.SIGALRM, _on_alarm)
        signal.setitimer(signal.ITIMER_REAL, max(deadline - time.monotonic(), 1e-3), REPEAT_S)
    try:
        yield
    finally:
        stack.pop()
        if timer:
            signal.setitimer(signal.ITIMER_REAL, 0.0)
            signal.signal(signal.SIGALRM, old if old is not None else signal.SIG_DFL)
            if stack:  # the outer limit's timer again
                signal.setitimer(signal.ITIMER_REAL,
                                 max(stack[-1].deadline - time.monotonic(), 1e-3), REPEAT_S)
            if _state.pending is None:
                _unhook()


def _on_alarm(_signum: int, frame: FrameType | None) -> None:
    if _expired() is not None:
        _raise_when_safe(frame)


# -- interrupts --------------------------------------------------------------------------
class _State:
    pending: int | None = None  #: signal received and not yet raised
    received: int | None = None  #: first signal received since the handlers were installed


_state = _State()


def received() -> int | None:
    """The signal (SIGINT, SIGTERM) received in the :func:`interrupt_handlers` block, if any
    (also when the exception it raised was swallowed on the way; None after the block)."""
    return _state.received


def _interrupt_exception(signum: int) -> KeyboardInterrupt:
    return Terminated("terminated") if signum == signal.SIGTERM else KeyboardInterrupt()


def _on_interrupt(signum: int, frame: FrameType | None) -> None:
    if _state.received is None:
        _state.received = signum
    if _state.pending is None:
        _state.pending = signum
    _raise_when_safe(frame)


@contextmanager
def interrupt_handlers() -> Iterator[None]:
    """SIGINT -> ``KeyboardInterrupt`` and SIGTERM -> :class:`Terminated` in the block,
    never raised inside CasADi (see the module text); the previous handlers afterwards.
    A no-op outside the main thread."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _state.pending = _state.received = None
    sigs = [signal.SIGINT] + ([signal.SIGTERM] if hasattr(signal, "SIGTERM") else [])
    old = {s: signal.signal(s, _on_interrupt) for s in sigs}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h if h is not None else signal.SIG_DFL)
        _state.pending = _state.received = None  # read it inside the block
        _unhook()


# -- raising -----------------------------------------------------------------------------
def _pending_exception() -> BaseException | None:
    """The interrupt not yet raised (main thread), else an expired limit of this thread."""
    if _state.pending is not None and threading.current_thread() is threading.main_thread():
        signum, _state.pending = _state.pending, None
        return _interrupt_exception(signum)
    return _expired()


def should_stop() -> bool:
    """True when the work of this thread should stop: an interrupt arrived or its limit has
    passed (read by the IPOPT iteration callback; never raises)."""
    if _state.received is not None:
        return True
    stack = _limits()
    return bool(stack) and time.monotonic() >= stack[-1].deadline


def check() -> None:
    """Raise the interrupt or :class:`TaskTimeout` now (a cooperative check between steps of
    the work; call it outside CasADi). An interrupt raises at every check once it arrived
    (in the main thread), also when the exception it raised first was swallowed."""
    exc = _pending_exception()
    if exc is None and _state.received is not None \
            and threading.current_thread() is threading.main_thread():
        exc = _interrupt_exception(_state.received)
    if exc is not None:
        if _state.pending is None:
            _unhook()
        raise exc


_hooked: list[Callable | None] = []  #: the profile function replaced by the hook


def _raise_when_safe(frame: FrameType | None) -> None:
    """Raise what is pending now unless CasADi is on the stack; then raise it as soon as the
    CasADi call returns to code outside CasADi (a profile hook on returns)."""
    if not in_casadi(frame):
        exc = _pending_exception()
        if exc is not None:
            if _state.pending is None:
                _unhook()
            raise exc
        return
    if not _hooked and threading.current_thread() is threading.main_thread():
        _hooked.append(sys.getprofile())
        sys.setprofile(_on_return)


def _unhook() -> None:
    if _hooked and threading.current_thread() is threading.main_thread():
        sys.setprofile(_hooked.pop())


def _on_return(frame: FrameType, event: str, _arg) -> None:
    prefix = _casadi_prefix()
    if event != "return" or prefix is None or not _is_casadi(frame, prefix) \
            or in_casadi(frame.f_back):
        return
    exc = _pending_exception()
    _unhook()
    if exc is not None:
        raise exc
