"""The real solver (IPOPT, verification, bound) through a Dask LocalCluster gives the serial
run's matrix: same statuses, same optima to solver precision."""
from __future__ import annotations

import pytest

from wave_actuator_ocp.studies.matrix import read_matrix
from wave_actuator_ocp.models.parameters import QUASI_STEADY
from wave_actuator_ocp.studies.study import study_from_grid
from wave_actuator_ocp.studies.sweep import run_sweep

COMPARED = ("status", "cruise_speed_m_s", "c_t_N_m", "baseline_speed_m_s",
            "upper_bound_speed_m_s", "verified")


def test_real_sweep_on_dask_matches_serial(tmp_path) -> None:
    pytest.importorskip("distributed")
    # 40 intervals, not the default 100: the two runs are compared with each other, not with
    # a mesh-converged figure (both rows optimal and verified at 40 as at 100, the speeds
    # 3e-5 and 2e-4 m/s apart), in 5 s of CPU per run instead of 8
    study = study_from_grid([0.75, 1.25], [0.3], name="dask-real", intervals=40).with_overrides(
        hydraulics=tuple(QUASI_STEADY.items()))  # the quasi-steady tank it was written for
    run_sweep(study, tmp_path / "serial", progress=False)
    run_sweep(study, tmp_path / "dask", progress=False, workers=1, dask="local",
              dask_processes=False)
    serial = read_matrix(tmp_path / "serial" / "matrix.csv")
    dask = read_matrix(tmp_path / "dask" / "matrix.csv")
    assert [r["key"] for r in serial] == [r["key"] for r in dask]
    for a, b in zip(serial, dask):
        assert a["status"] == "optimal" and a["verified"], a
        for k in COMPARED:
            if isinstance(a[k], float):
                # same order, same warm starts: equal to IPOPT's tolerance
                assert b[k] == pytest.approx(a[k], rel=1e-6, abs=1e-9), (a["key"], k)
            else:
                assert a[k] == b[k], (a["key"], k)
        assert (tmp_path / "dask" / a["key"] / "schedule.csv").exists()
