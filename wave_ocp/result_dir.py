"""The one way a command writes its output directory: locked, staged, swapped in by renames.

**Lock.** A run holds ``DIR/.wave-ocp-lock`` (an OS lock, ``fcntl.flock``, with the holder's
pid, host, command line and start time written in it) for its whole lifetime: a second run
into ``DIR`` is refused with one line naming the holder, and a lock whose holder died (even
by SIGKILL) is free again, since the OS drops it with the process. Locks are taken by
:func:`prepare_out` (with a ``command``), :func:`staged_run`, :func:`add_to_run` and the
sweep's result store; they are released, the lock file removed, when the
:func:`run_scope` they were taken in ends (``wave-ocp`` runs each command in one; a sweep's
lock lasts until the command's end, so its report is written under it).

**Staging.** A run writes into ``DIR/.wave-ocp-tmp-<id>/`` (marked as ours by a
``.wave-ocp-staging`` file inside); on success the previous run's files (those listed in
``DIR/run.json``) are moved out, the new files renamed in, and ``run.json`` (run id, command,
file list) renamed in last. ``DIR`` therefore never holds files of two runs: a failed
``optimize`` leaves only its ``failed.json``, a later success removes it. A crash during the
swap (a few renames) leaves no ``run.json``; readers then refuse the directory as incomplete
(:func:`is_incomplete`) and the next run completes the interrupted swap first, from the
staging folder's own ``run.json``.

**Only our own files are ever removed.** Files the toolkit did not write are left alone: a
directory holding files named like this command's results (:data:`COMMAND_NAMES`) that no
``run.json`` lists, another command's run, or a sweep (or one of its folders) is refused
before any work (:class:`models.errors.InputError`, exit code 2). Leftover staging folders
and temporary files are deleted only when they carry our names and, for folders, our marker
(or nothing at all: ``rmdir``); nothing outside ``DIR`` is touched.

:func:`atomic_write` is the one atomic file writer (temporary sibling + ``os.replace``; the
file's mode honours the umask).
"""
from __future__ import annotations

import json
import os
import shlex
import shutil
import socket
import sys
import threading
import time
import uuid
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

try:
    import fcntl
except ImportError:  # pragma: no cover - platforms without flock: runs are not locked
    fcntl = None  # type: ignore[assignment]

from wave_actuator_ocp.jsonio import read_json_or_none
from wave_actuator_ocp.models.errors import InputError

MANIFEST = "run.json"
#: The file names each command writes into its output directory.
COMMAND_NAMES = {
    "optimize": frozenset({"schedule.csv", "schedule.json", "events.csv", "solution.csv",
                           "solution.png",
                           "failed.json", "verification.json", "verification.png",
                           # irregular seas: a tuned causal law or the non-causal optimum
                           "sea.csv", "policy.json", "summary.json", "timeseries.csv",
                           "timeseries.png", "convergence.png"}),
    "simulate": frozenset({"timeseries.csv", "summary.json", "timeseries.png",
                           "sea.csv", "policy.json", "convergence.png",
                           # a causal law with the whole tank: the openings it commanded
                           "events.csv", "schedule.csv"}),
    "reproduce": frozenset({"table7.csv", "report.md", "reproduce.json",
                            *(f"{stem}{n}.{ext}" for n in (1, 2, 3, 4)
                              for stem, ext in (("cycles_case", "csv"), ("cycles_case", "png"),
                                                ("timeseries_case", "png")))}),
    "ablate": frozenset({"ablation.csv", "ablation.png", "report.md"}),
}
LOCK_FILE = ".wave-ocp-lock"
#: Prefix of our staging folders and temporary files (``.wave-ocp-tmp-<id>``).
TMP_PREFIX = ".wave-ocp-tmp-"
#: Prefix of the folders the previous run's files are moved into during a swap.
TRASH_PREFIX = ".wave-ocp-trash-"
#: The file inside a staging or trash folder that marks it as ours.
MARKER = ".wave-ocp-staging"
#: The sweep's per-sea-state commit mark (a folder holding it belongs to a sweep).
SWEEP_ROW = "row.json"
SWEEP_STUDY = "study.json"
_PROBE_NAME = "p" * 64  # at least as long as any name we write inside a staging folder


# ------------------------------------------------------------------------- atomic writes
def atomic_write(path: Path, data: bytes | str, fsync: bool = True) -> None:
    """Write ``path`` via a temporary sibling and ``os.replace`` (never half-written).

    The temporary file is ``.wave-ocp-tmp-<random>.<name>`` (so a leftover of a killed run is
    recognisably ours) and is created with mode 0666 less the umask, as ``open`` would.
    """
    path = Path(path)
    tmp = path.with_name(f"{TMP_PREFIX}{uuid.uuid4().hex[:8]}.{path.name[:100]}")
    raw = data.encode() if isinstance(data, str) else data
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        with os.fdopen(fd, "wb") as fh:
            fh.write(raw)
            if fsync:
                fh.flush()
                os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


# ------------------------------------------------------------------------- directory lock
@dataclass
class _Held:
    fd: int | None  # None: the file system offers no locks
    thread: int
    lock_path: Path


_HELD: dict[str, _Held] = {}
_GUARD = threading.Lock()
_LOCAL = threading.local()


def _key(d: Path) -> str:
    return os.path.realpath(d)


def _scopes() -> list[list[str]]:
    if not hasattr(_LOCAL, "scopes"):
        _LOCAL.scopes = []
    return _LOCAL.scopes


@contextmanager
def run_scope() -> Iterator[None]:
    """Release, at the end of the block, the directory locks the thread takes in it
    (:func:`hold_lock`). Also a decorator: ``@run_scope()``."""
    scopes = _scopes()
    mine: list[str] = []
    scopes.append(mine)
    try:
        yield
    finally:
        if mine in scopes:
            scopes.remove(mine)
        for key in reversed(mine):
            _release(key)


def read_lock_info(d: str | Path) -> dict | None:
    """Who holds (or last held) ``d``'s lock: pid, host, command, argv, started_utc."""
    return read_json_or_none(Path(d) / LOCK_FILE)


def describe_holder(info: dict | None) -> str:
    """One phrase naming a lock's holder."""
    if not info:
        return "another run (which has not yet written who it is)"
    argv = str(info.get("argv") or info.get("command") or "?")
    return (f"pid {info.get('pid', '?')} on {info.get('host', '?')} since "
            f"{info.get('started_utc', '?')}: `{argv}`")


def _busy(d: Path, info: dict | None) -> InputError:
    return InputError("out", "a directory no other run is using (in use by "
                      f"{describe_holder(info)}; wait for that run to end or choose another "
                      "directory)", str(d))


def _lock_info(command: str) -> bytes:
    argv = shlex.join(["wave-ocp" if i == 0 and a.endswith("wave-ocp") else a
                       for i, a in enumerate(sys.argv)])
    info = {"pid": os.getpid(), "host": socket.gethostname(), "command": command,
            "argv": argv[:500],
            "started_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
    return (json.dumps(info) + "\n").encode()


def _flock(d: Path, lock_path: Path) -> int | None:
    """An fd holding the lock on ``lock_path`` (the file the path names now, not one
    unlinked by a releasing holder); InputError when another process holds it."""
    for _ in range(50):
        try:
            fd = os.open(lock_path, os.O_RDWR | os.O_CREAT, 0o666)
        except OSError as exc:
            raise InputError("out", "a directory that can be written",
                             f"{d}: {exc.strerror or exc}") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise _busy(d, read_lock_info(d)) from None
        except OSError as exc:  # pragma: no cover - e.g. a file system without locks
            os.close(fd)
            print(f"warning: {d} cannot be locked ({exc.strerror or exc}); another run "
                  "writing into it at the same time would not be noticed", file=sys.stderr)
            return None
        try:
            same = os.path.samestat(os.stat(lock_path), os.fstat(fd))
        except FileNotFoundError:
            same = False
        if same:
            return fd
        os.close(fd)  # the holder we waited for removed it: lock the new file
    raise _busy(d, read_lock_info(d))  # pragma: no cover - a lock file churning forever


def hold_lock(d: str | Path, command: str, outer: bool = False) -> bool:
    """Lock the existing directory ``d`` for ``command`` (see the module text); True when
    taken now, False when this thread holds it already. InputError if another run holds it
    (a thread of this process included).

    The lock is released when the innermost :func:`run_scope` open now ends (with
    ``outer``: the outermost, e.g. the whole ``wave-ocp sweep`` command, report included);
    outside any scope it is held until :func:`release_lock` or the process ends."""
    d = Path(d)
    key = _key(d)
    with _GUARD:
        held = _HELD.get(key)
        if held is not None:
            if held.thread == threading.get_ident():
                return False
            raise _busy(d, read_lock_info(d))
        lock_path = Path(key) / LOCK_FILE
        fd = _flock(d, lock_path) if fcntl is not None else None
        if fd is not None:
            os.ftruncate(fd, 0)
            os.pwrite(fd, _lock_info(command), 0)
        _HELD[key] = _Held(fd, threading.get_ident(), lock_path)
    scopes = _scopes()
    if scopes:
        scopes[0 if outer else -1].append(key)
    return True


def release_lock(d: str | Path) -> None:
    """Release this process's lock on ``d`` (and remove the lock file); no-op if not held."""
    _release(_key(Path(d)))


def _release(key: str) -> None:
    with _GUARD:
        held = _HELD.pop(key, None)
    if held is None or held.fd is None:
        return
    try:
        held.lock_path.unlink()  # while still locked: a waiter then re-opens a new file
    except OSError:
        pass
    os.close(held.fd)


def _forget_locks_in_child() -> None:
    """After ``fork``: the child must not keep its parent's locks alive."""
    for held in _HELD.values():
        if held.fd is not None:
            try:
                os.close(held.fd)
            except OSError:
                pass
    _HELD.clear()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_forget_locks_in_child)


# ------------------------------------------------------------------------- checks
def is_sea_state_folder(p: Path) -> bool:
    """True for a sweep's sea-state folder: one holding a ``row.json``, or one its sweep's
    ``study.json`` (in the parent) names, committed yet or not."""
    p = Path(p)
    if (p / SWEEP_ROW).is_file():
        return True
    study = read_json_or_none(p.resolve().parent / SWEEP_STUDY)
    keys = study.get("sea_states") if isinstance(study, dict) else None
    return isinstance(keys, list) and p.name in keys


def is_sweep_dir(p: Path) -> bool:
    """True for a sweep's results directory or one of its sea-state folders."""
    p = Path(p)
    if (p / SWEEP_STUDY).is_file() or is_sea_state_folder(p) or (p / "site.json").is_file():
        return True  # a site study's folder holds sweeps too
    try:
        return any((q / SWEEP_ROW).is_file() for q in p.iterdir() if q.is_dir())
    except OSError:  # unreadable: refused as unwritable by the caller
        return False


def _make_dir(p: Path, field: str) -> None:
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(field, "a directory that can be created and written",
                         f"{p}: {exc.strerror or exc}") from None


def _check_writable(p: Path, field: str) -> None:
    """InputError unless we can write our deepest paths (a staging folder and a temporary
    file in it) into the directory ``p``."""
    probe = p / f"{TMP_PREFIX}probe-{uuid.uuid4().hex[:8]}"
    try:
        probe.mkdir()
        try:
            (probe / _PROBE_NAME).write_bytes(b"")
        finally:
            (probe / _PROBE_NAME).unlink(missing_ok=True)
            probe.rmdir()
    except OSError as exc:
        raise InputError(field, "a directory that can be created and written",
                         f"{p}: {exc.strerror or exc}") from None


def _foreign_names(d: Path, command: str, manifest: dict | None) -> list[str]:
    """Names this command writes that exist in ``d`` without being the last run's."""
    owned = set(manifest_files(manifest)) | ({MANIFEST} if manifest is not None else set())
    names = COMMAND_NAMES.get(command, frozenset()) | {MANIFEST}
    return sorted(n for n in names
                  if n not in owned and ((d / n).exists() or (d / n).is_symlink()))


def prepare_out(out: str | Path, field: str = "out", command: str | None = None) -> Path:
    """``out`` as a Path, created if missing; InputError unless it is a writable directory.

    With ``command`` it is also locked for the run (:func:`hold_lock`), an interrupted swap
    in it is completed and our leftovers removed, and it is refused when it is a sweep's (or
    one of its folders), holds another command's run, or holds files named like this
    command's results that no ``run.json`` lists (they are not ours). Checked before any
    work is done."""
    p = Path(out)
    if str(out).strip() == "":
        raise InputError(field, "a directory path", out)
    if p.exists() and not p.is_dir():
        raise InputError(field, "a directory (this is an existing file)", str(p))
    if command is not None and (is_sweep_dir(p) if p.is_dir() else is_sea_state_folder(p)):
        raise InputError(field, f"a directory that is not a sweep's or one of its folders "
                         f"(it holds a study or a sea state; `wave-ocp {command}` writes "
                         "elsewhere)", str(p))
    _make_dir(p, field)
    if command is None:
        _check_writable(p, field)
        return p
    taken = hold_lock(p, command)
    try:
        _check_writable(p, field)  # under the lock: its probe is no holder's leftover
        _recover(p)
        previous = read_manifest(p)
        if previous is not None and previous.get("command") not in (None, command):
            raise InputError(field, f"a new directory or one of an earlier `{command}` run "
                             f"(it holds a `{previous.get('command')}` run)", str(p))
        foreign = _foreign_names(p, command, previous)
        if foreign:
            raise InputError(field, "a directory without files of other origin named like "
                             f"this command's results (it holds {', '.join(foreign)}, which "
                             "no wave-ocp run.json lists: move them or choose another "
                             "directory)", str(p))
    except BaseException:
        if taken:
            release_lock(p)
        raise
    return p


# ------------------------------------------------------------------------- staging
def read_manifest(d: Path) -> dict | None:
    """``run.json`` of ``d`` (None if absent or unreadable)."""
    return read_json_or_none(Path(d) / MANIFEST)


def manifest_files(m: dict | None, key: str = "files") -> list[str]:
    """The plain file names a manifest lists under ``key`` (no paths, no hidden names)."""
    names = (m or {}).get(key, [])
    if not isinstance(names, list):
        return []
    return [n for n in names if isinstance(n, str) and n and "/" not in n
            and not n.startswith(".") and n != MANIFEST]


def is_own_folder(p: Path) -> bool:
    """True for a staging or trash folder of ours: our name and our marker inside."""
    return (p.name.startswith((TMP_PREFIX, TRASH_PREFIX)) and p.is_dir()
            and not p.is_symlink() and (p / MARKER).is_file())


def make_own_folder(path: Path) -> Path:
    """Create the staging/trash folder ``path`` with our marker in it."""
    path.mkdir()
    (path / MARKER).write_text(json.dumps({"pid": os.getpid(), "host": socket.gethostname()})
                               + "\n")
    return path


def remove_own_folder(p: Path, proofs: tuple[str, ...] = (MARKER,)) -> None:
    """Delete our folder ``p``, the files proving it ours (``proofs``) last: a kill midway
    leaves a folder still marked, or an empty one (both removed by :func:`clean_leftovers`)."""
    try:
        entries = list(p.iterdir())
    except OSError:
        return
    for q in entries:
        if q.name in proofs:
            continue
        if q.is_dir() and not q.is_symlink():
            shutil.rmtree(q, ignore_errors=True)
        else:
            q.unlink(missing_ok=True)
    for name in proofs:
        (p / name).unlink(missing_ok=True)
    try:
        p.rmdir()
    except OSError:
        pass


def clean_leftovers(d: Path, own_folder=is_own_folder,
                    proofs: tuple[str, ...] = (MARKER,)) -> None:
    """Remove our staging/trash folders (``own_folder``; with our prefix and empty: one
    killed between its creation and its marker) and temporary files in ``d``; the caller
    holds ``d``'s lock."""
    for q in d.iterdir():
        if own_folder(q):
            remove_own_folder(q, proofs)
        elif not q.name.startswith((TMP_PREFIX, TRASH_PREFIX)) or q.is_symlink():
            continue
        elif q.is_dir():
            try:
                if [e.name for e in q.iterdir()] == [_PROBE_NAME]:  # a killed probe
                    (q / _PROBE_NAME).unlink()
                q.rmdir()  # only if empty: nothing of anyone's is lost
            except OSError:
                pass
        elif q.is_file() and q.name.startswith(TMP_PREFIX):
            q.unlink(missing_ok=True)  # an interrupted atomic_write


def is_incomplete(d: Path) -> bool:
    """True when a swap into ``d`` was interrupted: no ``run.json``, and a staging folder of
    ours holding the new run's ``run.json`` (the next run completes the swap)."""
    d = Path(d)
    if (d / MANIFEST).is_file() or not d.is_dir():
        return False
    return any(is_own_folder(q) and q.name.startswith(TMP_PREFIX) and (q / MANIFEST).is_file()
               for q in d.iterdir())


def _swap(d: Path, tmp: Path, manifest: dict) -> None:
    """Replace the files ``manifest['replaces']`` in ``d`` by those in ``tmp`` (listed in
    ``manifest['files']``), ``run.json`` last. Idempotent: a crash in it is completed by
    calling it again."""
    new, old = manifest_files(manifest), manifest_files(manifest, "replaces")
    trash = make_own_folder(d / f"{TRASH_PREFIX}{uuid.uuid4().hex[:12]}")
    (d / MANIFEST).unlink(missing_ok=True)  # from here until the end: "incomplete"
    for name in old:
        p = d / name
        if (name not in new or (tmp / name).is_file()) and (p.is_file() or p.is_symlink()):
            os.rename(p, trash / name)
    for name in new:
        if (tmp / name).is_file():
            os.rename(tmp / name, d / name)
    os.rename(tmp / MANIFEST, d / MANIFEST)
    remove_own_folder(tmp)
    remove_own_folder(trash)


def _recover(d: Path) -> None:
    """Complete an interrupted swap in the locked ``d``, then remove our leftovers."""
    if not (d / MANIFEST).exists():
        for q in sorted(d.iterdir()):
            if is_own_folder(q) and q.name.startswith(TMP_PREFIX):
                m = read_manifest(q)
                if m is not None and m.get("command"):
                    _swap(d, q, m)
                    break
    clean_leftovers(d)


@contextmanager
def staged_run(out: str | Path, command: str) -> Iterator[Path]:
    """Yield a staging directory inside ``out``; on normal exit its files replace the previous
    run's (see the module text); on an exception they are discarded and ``out`` is unchanged.
    ``out`` is locked for the block (longer if an enclosing :func:`run_scope` holds it)."""
    with run_scope():
        d = prepare_out(out, command=command)
        run_id = uuid.uuid4().hex[:12]
        tmp = make_own_folder(d / f"{TMP_PREFIX}{run_id}")
        try:
            yield tmp
            new = sorted(q.name for q in tmp.iterdir() if q.is_file()
                         and not q.name.startswith(".") and q.name != MANIFEST)
            old_m = read_manifest(d)
            old = manifest_files(old_m)
            owned = set(old) | {MANIFEST}
            clash = sorted(n for n in new if ((d / n).exists() or (d / n).is_symlink())
                           and (n not in owned or not (d / n).is_file()
                                or (d / n).is_symlink()))
            if clash:
                raise InputError("out", "a directory whose files named like the results are "
                                 f"the toolkit's ({', '.join(clash)} appeared during the run "
                                 "and no run.json lists them: move them and run again)",
                                 str(d))
        except BaseException:
            remove_own_folder(tmp)
            raise
        manifest = {"run_id": run_id, "command": command, "files": new, "replaces": old,
                    "written_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
        atomic_write(tmp / MANIFEST, json.dumps(manifest, indent=1) + "\n")
        _swap(d, tmp, manifest)


def lock_run_dir(d: str | Path, command: str) -> None:
    """Hold the lock a run in the existing directory ``d`` is written under (in a sweep's
    sea-state folder: the sweep's directory) until the current :func:`run_scope` ends: a
    command that reads a run and then adds to it (``verify``) holds it from the start, so no
    other run can replace what it read."""
    d = Path(d)
    parent = d.resolve().parent
    hold_lock(parent if is_sea_state_folder(d) and (parent / SWEEP_STUDY).is_file() else d,
              command)


def add_to_run(d: Path, files: dict[str, bytes]) -> list[Path]:
    """Add files (e.g. ``verification.json``) to the run in ``d``, each written atomically,
    and list them in its ``run.json``. ``d`` is locked meanwhile (in a sweep's sea-state
    folder: the sweep's directory)."""
    d = Path(d)
    with run_scope():
        lock_run_dir(d, "verify")
        paths = []
        for name, data in files.items():
            atomic_write(d / name, data)
            paths.append(d / name)
        m = read_manifest(d)
        if m is not None:
            m["files"] = sorted(set(m.get("files", [])) | set(files))
            atomic_write(d / MANIFEST, json.dumps(m, indent=1) + "\n")
    return paths
