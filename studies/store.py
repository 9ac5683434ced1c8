"""Crash-safe results directory of a sweep.

Layout of ``DIR``::

    study.json          settings, fingerprint and sea-state keys of the study
    matrix.csv          one row per finished sea state (rebuilt atomically after each one)
    <key>/row.json      the row (written last inside the folder: the folder's commit mark)
    <key>/...           schedule.csv, schedule.json, solution.*, verification.json, ...
    <key>/warm_start.npz  warm-start data for neighbours (optional; plain arrays, read with
                          allow_pickle=False, or warm_start.json; studies/warm.py)

A sea state is committed by writing its folder under ``.wave-ocp-tmp-<key>-<id>`` and
renaming it to ``<key>`` (atomic on POSIX), then rewriting ``matrix.csv`` (temp file +
``os.replace``). A SIGKILL at any point leaves: complete folders, possibly a stale
``.wave-ocp-tmp-*`` folder or temporary file (deleted on resume) and a ``matrix.csv`` that is
either the old or the new one (rebuilt from the folders on resume). The folders are the truth;
``matrix.csv`` is derived, so it cannot lose or duplicate a row.

The directory is locked from :meth:`ResultStore.open` on
(:func:`wave_actuator_ocp.result_dir.hold_lock`, released at the end of the outermost
:func:`~wave_actuator_ocp.result_dir.run_scope`: the sweep's run, or the whole command with
its report): a second sweep into it is refused with the holder named. Only the sweep's own
files are ever replaced or removed: a new directory holding files named like a sweep's
(``matrix.csv``, ``report.md``, the heat maps, a sea state's folder) is refused, as is a
sweep's sea-state folder.
"""
from __future__ import annotations

import json
import os
import sys
import uuid
from pathlib import Path
from typing import Any

from wave_actuator_ocp.jsonio import json_default, read_json_or_none
from wave_actuator_ocp.models.errors import InputError
from wave_actuator_ocp.result_dir import MARKER, TMP_PREFIX, TRASH_PREFIX, clean_leftovers, \
    hold_lock, is_sea_state_folder, make_own_folder, remove_own_folder

from .matrix import SOLVED, atomic_write, write_matrix
from .plots import FIXED_SPEED_MAPS, MAPS
from . import warm as warm_codec
from .study import Study

ROW_FILE = "row.json"
WARM_FILES = (warm_codec.NPZ_FILE, warm_codec.JSON_FILE)


_PROOFS = (MARKER, ROW_FILE)  #: what makes a staging or trash folder the store's


def _own_folder(p: Path) -> bool:
    """A staging or trash folder of the store: our name, and our marker or (a folder being
    renamed, a replaced sea state) a ``row.json``."""
    return (p.name.startswith((TMP_PREFIX, TRASH_PREFIX)) and p.is_dir() and not p.is_symlink()
            and ((p / MARKER).is_file() or (p / ROW_FILE).is_file()))


def _committed(p: Path) -> bool:
    """True for a committed sea-state folder (its row.json names it)."""
    if p.is_symlink() or not p.is_dir():
        return False
    row = read_json_or_none(p / ROW_FILE)
    return isinstance(row, dict) and row.get("key") == p.name


def _fsync_dir(path: Path) -> None:
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:  # pragma: no cover - platforms without directory fds
        return
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


class ResultStore:
    """The results directory of one study (see module docstring)."""

    def __init__(self, out_dir: str | Path, study: Study) -> None:
        self.dir = Path(out_dir)
        self.study = study
        self.order = {p.key: i for i, p in enumerate(study.sea_points)}
        self.rows: dict[str, dict] = {}

    def map_columns(self) -> tuple[str, ...]:
        """Columns of the heat maps the sweep's report draws (``<column>.png``)."""
        return tuple(m[0] for m in (*MAPS, *FIXED_SPEED_MAPS))

    def result_names(self) -> frozenset[str]:
        """The file names the sweep writes at the top of its directory."""
        return frozenset({"study.json", "matrix.csv", "report.md",
                          *(f"{c}.png" for c in self.map_columns())})

    # ------------------------------------------------------------------ opening / resuming
    def open(self) -> dict[str, dict]:
        """Create or resume the directory (locking it); returns the finished rows by key."""
        if is_sea_state_folder(self.dir):
            raise InputError("out", "a directory that is not a sweep's sea-state folder",
                             str(self.dir))
        self.dir.mkdir(parents=True, exist_ok=True)
        hold_lock(self.dir, "sweep", outer=True)  # until the command's end (its report)
        meta_path = self.dir / "study.json"
        from .fingerprint import code_fingerprint
        meta = {"name": self.study.name, "fingerprint": self.study.fingerprint(),
                "code_fingerprint": code_fingerprint(),
                "settings": self.study.settings(),
                "sea_states": [p.key for p in self.study.sea_points]}
        if meta_path.exists():
            old = read_json_or_none(meta_path) or {}
            self._same_study(old, meta)
            if old.get("code_fingerprint") not in (None, meta["code_fingerprint"]) \
                    and any(p.is_dir() and not p.name.startswith(".") for p in self.dir.iterdir()):
                print(f"warning: {self.dir} holds results of other code (fingerprint "
                      f"{old['code_fingerprint']}, now {meta['code_fingerprint']}); they are "
                      "kept and resumed - use a new directory to recompute them",
                      file=sys.stderr)
                meta["code_fingerprint"] = old["code_fingerprint"]
        else:
            self._check_new_dir()
        foreign = [k for k in self.order
                   if ((self.dir / k).exists() or (self.dir / k).is_symlink())
                   and not _committed(self.dir / k)]
        if foreign:
            raise InputError("out", "a directory whose sea-state entries are this sweep's "
                             f"committed folders ({', '.join(sorted(foreign)[:5])} "
                             f"{'is' if len(foreign) == 1 else 'are'} not: no row.json of "
                             "its own; move them or choose another directory)", str(self.dir))
        atomic_write(meta_path, json.dumps(meta, indent=2))
        clean_leftovers(self.dir, _own_folder, _PROOFS)
        for p in sorted(self.dir.iterdir()):
            if p.name.startswith(".") or not _committed(p):
                continue
            self.rows[p.name] = read_json_or_none(p / ROW_FILE) or {"key": p.name}
        self.write_matrix()
        return dict(self.rows)

    def _check_new_dir(self) -> None:
        """InputError unless the directory (without a study.json) may become this sweep's: no
        other command's run, no sweep's folder and no file named like a sweep's results (they
        would be overwritten, and they are not ours)."""
        d = self.dir
        foreign = sorted(p.name for p in d.iterdir()
                         if p.name in self.result_names() or p.name == "run.json"
                         or (p / ROW_FILE).is_file())
        if foreign:
            raise InputError("out", "a new directory or one holding this study (this one "
                             f"holds {', '.join(foreign[:5])} and no study.json: results "
                             "of other origin; move them or choose another directory)", str(d))

    def _same_study(self, old: dict, meta: dict) -> None:
        """InputError unless ``old`` (the directory's study.json) is this study: the same
        name, settings and sea states. A directory never mixes two studies' results."""
        diff = []
        if old.get("name") != meta["name"]:
            diff.append(f"name {old.get('name')!r} here, {meta['name']!r} now")
        if old.get("fingerprint") != meta["fingerprint"]:
            keys = sorted(k for k, v in meta["settings"].items()
                          if old.get("settings", {}).get(k) != v)
            diff.append(f"settings differ: {', '.join(keys) or 'fingerprint'}")
        was, now = old.get("sea_states", []), meta["sea_states"]
        if set(was) != set(now):
            added, gone = len(set(now) - set(was)), len(set(was) - set(now))
            diff.append(f"sea states differ: {added} new, {gone} not in this study")
        if diff:
            raise InputError("out", "a new directory or one holding the same study ("
                             + "; ".join(diff) + ")", str(self.dir))

    # ------------------------------------------------------------------ committing
    def commit(self, key: str, row: dict, files: dict[str, bytes] | None = None,
               warm_start: Any = None) -> None:
        """Write one sea state's folder atomically, then rebuild ``matrix.csv``."""
        if row.get("key") != key:
            raise ValueError(f"row key {row.get('key')!r} != {key!r}")
        tmp = make_own_folder(self.dir / f"{TMP_PREFIX}{key}-{uuid.uuid4().hex[:8]}")
        for name, data in (files or {}).items():
            if "/" in name or name in (ROW_FILE, *WARM_FILES) or name.startswith("."):
                raise ValueError(f"bad result file name {name!r}")
            (tmp / name).write_bytes(data)
        if warm_start is not None:
            name, data = warm_codec.encode(warm_start)
            (tmp / name).write_bytes(data)
        atomic_write(tmp / ROW_FILE, json.dumps(row, indent=1, default=json_default))
        (tmp / MARKER).unlink()  # from here on the folder is ours by its row.json
        _fsync_dir(tmp)
        self._before_rename(tmp)
        final = self.dir / key
        trash = None
        if final.exists() or final.is_symlink():
            if not _committed(final):  # appeared during the run: not ours to replace
                remove_own_folder(tmp, _PROOFS)
                raise InputError("out", f"a directory where {key} is this sweep's folder "
                                 "(it appeared during the run, without a row.json of its "
                                 "own)", str(self.dir))
            trash = self.dir / f"{TRASH_PREFIX}{key}-{uuid.uuid4().hex[:8]}"
            os.rename(final, trash)
        os.rename(tmp, final)
        _fsync_dir(self.dir)
        if trash is not None:
            remove_own_folder(trash, _PROOFS)
        self.rows[key] = row
        self._before_matrix()
        self.write_matrix()

    def _before_rename(self, tmp: Path) -> None:
        """Hook for crash tests (between folder write and rename)."""

    def _before_matrix(self) -> None:
        """Hook for crash tests (between rename and matrix rewrite)."""

    def write_matrix(self) -> None:
        """Rewrite ``matrix.csv`` from the committed rows, in study order."""
        big = len(self.order)
        rows = sorted(self.rows.values(),
                      key=lambda r: (self.order.get(r["key"], big), r["key"]))
        write_matrix(self.dir / "matrix.csv", rows)

    # ------------------------------------------------------------------ reading back
    def warm_start(self, key: str) -> Any:
        """The stored warm-start data of a committed sea state (or None)."""
        for name in WARM_FILES:
            path = self.dir / key / name
            try:
                data = path.read_bytes()
            except OSError:
                continue
            return warm_codec.decode(name, data)
        return None

    def solved(self) -> list[str]:
        """Keys of committed sea states whose solve succeeded."""
        return [k for k, r in self.rows.items() if r.get("status") in SOLVED]
