"""The one way a command writes its output directory: staged, then swapped in by renames.

A run writes into ``DIR/.tmp-<id>/``; on success the previous run's files (those listed in
``DIR/run.json``) are moved out, the new files renamed in, and ``run.json`` (run id, command,
file list) renamed in last. ``DIR`` therefore never holds files of two runs: a failed
``optimize`` leaves only its ``failed.json``, a later success removes it. Without a
``run.json`` (a directory written before it existed) the previous run's files are the names
this command writes (:data:`COMMAND_NAMES`). A directory holding another command's run, or a
sweep, is refused. A crash during the swap (a few renames) leaves no ``run.json``; readers
then refuse the directory as incomplete, and the next run cleans it up. Files the toolkit
never writes are left alone, and nothing outside ``DIR`` is touched.

:func:`prepare_out` validates ``DIR`` before any work (an existing file, an unwritable place
-> :class:`models.errors.InputError`, exit code 2).
"""
from __future__ import annotations

import json
import os
import shutil
import time
import uuid
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

from wave_actuator_ocp.models.errors import InputError

MANIFEST = "run.json"
#: The file names each command writes into its output directory.
COMMAND_NAMES = {
    "optimize": frozenset({"schedule.csv", "schedule.json", "solution.csv", "solution.png",
                           "failed.json", "verification.json", "verification.png"}),
    "simulate": frozenset({"timeseries.csv", "summary.json", "timeseries.png"}),
    "reproduce": frozenset({"table7.csv", "report.md", "reproduce.json",
                            *(f"{stem}{n}.{ext}" for n in (1, 2, 3, 4)
                              for stem, ext in (("cycles_case", "csv"), ("cycles_case", "png"),
                                                ("timeseries_case", "png")))}),
}
_STAGING = (".tmp-", ".trash-")


def atomic_write(path: Path, data: bytes | str, fsync: bool = True) -> None:
    """Write ``path`` via a temporary sibling and ``os.replace`` (never half-written)."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    raw = data.encode() if isinstance(data, str) else data
    try:
        with open(tmp, "wb") as fh:
            fh.write(raw)
            if fsync:
                fh.flush()
                os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def prepare_out(out: str | Path, field: str = "out", command: str | None = None) -> Path:
    """``out`` as a Path, created if missing; InputError unless it is a writable directory
    and, with ``command``, neither a sweep's directory nor one holding another command's run
    (checked before any work is done)."""
    p = Path(out)
    if str(out).strip() == "":
        raise InputError(field, "a directory path", out)
    if p.exists() and not p.is_dir():
        raise InputError(field, "a directory (this is an existing file)", str(p))
    try:
        p.mkdir(parents=True, exist_ok=True)
        probe = p / f".tmp-probe-{uuid.uuid4().hex[:8]}"
        probe.mkdir()
        probe.rmdir()
    except OSError as exc:
        raise InputError(field, "a directory that can be created and written",
                         f"{p}: {exc.strerror or exc}") from None
    if command is not None:
        if (p / "study.json").is_file() or any((q / "row.json").is_file()
                                               for q in p.iterdir() if q.is_dir()):
            raise InputError(field, f"a directory that is not a sweep's (it holds a study; "
                             f"`wave-ocp {command}` writes elsewhere)", str(p))
        previous = read_manifest(p)
        if previous is not None and previous.get("command") not in (None, command):
            raise InputError(field, f"a new directory or one of an earlier `{command}` run "
                             f"(it holds a `{previous.get('command')}` run)", str(p))
    return p


def _clean_staging(d: Path) -> None:
    for q in d.iterdir():
        if q.name.startswith(_STAGING) and q.is_dir():
            shutil.rmtree(q, ignore_errors=True)


def read_manifest(d: Path) -> dict | None:
    """``run.json`` of ``d`` (None if absent or unreadable)."""
    try:
        m = json.loads((Path(d) / MANIFEST).read_text())
    except (OSError, ValueError):
        return None
    return m if isinstance(m, dict) else None


def is_incomplete(d: Path) -> bool:
    """True when ``d`` holds result files but no ``run.json`` while a swap was interrupted."""
    d = Path(d)
    if (d / MANIFEST).is_file() or not d.is_dir():
        return False
    return any(q.name.startswith(_STAGING) for q in d.iterdir())


@contextmanager
def staged_run(out: str | Path, command: str) -> Iterator[Path]:
    """Yield a staging directory inside ``out``; on normal exit its files replace the previous
    run's (see the module text); on an exception they are discarded and ``out`` is unchanged."""
    d = prepare_out(out, command=command)
    _clean_staging(d)
    run_id = uuid.uuid4().hex[:12]
    tmp = d / f".tmp-{run_id}"
    tmp.mkdir()
    try:
        yield tmp
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    new = sorted(q.name for q in tmp.iterdir() if q.is_file())
    old_m = read_manifest(d)
    if old_m is not None:  # the previous run says what it wrote
        old = set(old_m.get("files", []))
    else:  # a directory from before run.json: the names this command writes
        old = {q.name for q in d.iterdir()
               if q.is_file() and q.name in COMMAND_NAMES.get(command, frozenset())}
    old = {n for n in old if "/" not in n and not n.startswith(".")}
    manifest = {"run_id": run_id, "command": command, "files": new,
                "written_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
    atomic_write(tmp / MANIFEST, json.dumps(manifest, indent=1) + "\n")
    trash = d / f".trash-{run_id}"
    trash.mkdir()
    (d / MANIFEST).unlink(missing_ok=True)  # from here until the end: "incomplete"
    for name in sorted(old - {MANIFEST}):
        if (d / name).is_file():
            os.rename(d / name, trash / name)
    for name in new:
        os.rename(tmp / name, d / name)
    os.rename(tmp / MANIFEST, d / MANIFEST)
    shutil.rmtree(tmp, ignore_errors=True)
    shutil.rmtree(trash, ignore_errors=True)


def add_to_run(d: Path, files: dict[str, bytes]) -> list[Path]:
    """Add files (e.g. ``verification.json``) to the run in ``d``, each written atomically,
    and list them in its ``run.json``."""
    d = Path(d)
    paths = []
    for name, data in files.items():
        atomic_write(d / name, data)
        paths.append(d / name)
    m = read_manifest(d)
    if m is not None:
        m["files"] = sorted(set(m.get("files", [])) | set(files))
        atomic_write(d / MANIFEST, json.dumps(m, indent=1) + "\n")
    return paths
