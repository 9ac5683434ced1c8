"""``wave-ocp sweep`` argument errors: one line, exit code 2."""
from __future__ import annotations

import pytest

from wave_actuator_ocp.cli import main


@pytest.mark.parametrize("argv, word", [
    (["sweep", "--out", "X"], "study"),
    (["sweep", "paper_cases", "--heights", "1", "--frequencies", "0.2", "--out", "X"], "study"),
    (["sweep", "--heights", "1,a", "--frequencies", "0.2", "--out", "X"], "heights"),
    (["sweep", "--heights", "1", "--frequencies", "0.2", "--intervals", "7", "--out", "X"],
     "ocp.intervals"),
    (["sweep", "--heights", "1", "--frequencies", "0.2", "--model", "exact", "--out", "X"],
     "study.model"),
    (["sweep", "--heights", "1", "--frequencies", "0.2", "--workers", "0", "--out", "X"],
     "workers"),
    (["sweep", "nope.toml", "--out", "X"], "study"),
    (["sweep", "--heights", "1", "--frequencies", "0.2", "--dask", "tcp://127.0.0.1:9",
      "--out", "X"], "dask"),
])
def test_sweep_cli_errors(argv, word, capsys, tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr("wave_actuator_ocp.studies.executors.DASK_TIMEOUT_S", 1.0)
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"wave-ocp: error: {word}")
