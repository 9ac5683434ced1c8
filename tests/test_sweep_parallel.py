"""The same sweep on other executors: local processes and a Dask LocalCluster give the serial
matrix; an unreachable scheduler is a clear, quick error."""
from __future__ import annotations

import time

import pytest

from wave_actuator_ocp.models.errors import InputError
from wave_actuator_ocp.studies.matrix import read_matrix
from wave_actuator_ocp.studies.study import study_from_grid
from wave_actuator_ocp.studies.sweep import run_sweep

from sweep_fakes import fake_solve

HEIGHTS = [0.5, 0.75, 1.0]
FREQS = [0.2, 0.3]
ORDER_DEPENDENT = {"wall_time_s", "warm_started", "iterations"}


def _table(path, ignore=frozenset({"wall_time_s"})):
    return [{k: v for k, v in r.items() if k not in ignore}
            for r in read_matrix(path / "matrix.csv")]


def _same(a, b) -> None:
    assert len(a) == len(b)
    for ra, rb in zip(a, b):
        assert ra.keys() == rb.keys()
        for k in ra:
            va, vb = ra[k], rb[k]
            assert (va == vb) or (va != va and vb != vb), (ra["key"], k, va, vb)


def test_dask_local_cluster_matches_serial(tmp_path) -> None:
    pytest.importorskip("distributed")
    s = study_from_grid(HEIGHTS, FREQS[:1] + [0.25], name="dask")
    run_sweep(s, tmp_path / "serial", fake_solve, progress=False)
    run_sweep(s, tmp_path / "dask", fake_solve, progress=False, workers=1, dask="local",
              dask_processes=False)
    _same(_table(tmp_path / "serial"), _table(tmp_path / "dask"))


def test_process_pool_matches_serial(tmp_path) -> None:
    s = study_from_grid(HEIGHTS, FREQS, name="pool")
    run_sweep(s, tmp_path / "serial", fake_solve, progress=False)
    run_sweep(s, tmp_path / "pool", fake_solve, progress=False, workers=2)
    _same(_table(tmp_path / "serial", ORDER_DEPENDENT), _table(tmp_path / "pool",
                                                               ORDER_DEPENDENT))


def test_unreachable_scheduler_is_a_clear_error(tmp_path) -> None:
    pytest.importorskip("distributed")
    s = study_from_grid([1.0], [0.2], name="x")
    from wave_actuator_ocp.studies import executors
    t0 = time.monotonic()
    with pytest.raises(InputError) as ei:
        with executors.open_executor(1, "tcp://127.0.0.1:9", dask_timeout=1.0):
            pass
    assert ei.value.field == "dask" and "127.0.0.1:9" in str(ei.value)
    assert time.monotonic() - t0 < 10
    with pytest.raises(InputError):
        run_sweep(s, tmp_path, fake_solve, progress=False, dask="not an address")
