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
    (["sweep", "--heights", "1", "--frequencies", "0.2", "--tank", "x", "--out", "X"], "tank"),
    (["sweep", "--heights", "1", "--frequencies", "0.2", "--model", "paper", "--tank",
      "whole", "--out", "X"], "tank.model"),
    (["sweep", "--spectrum", "pm", "--hs", "1", "--te", "4", "--tank", "half",
      "--out", "X"], "tank"),  # a spectral sweep takes --tank whole|quasi-steady
])
def test_sweep_cli_errors(argv, word, capsys, tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr("wave_actuator_ocp.studies.executors.DASK_TIMEOUT_S", 1.0)
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"wave-ocp: error: {word}")


def test_sweep_tank_option_sets_the_study_tank() -> None:
    """--tank quasi-steady is the study key [tank] model = "quasi-steady", the hydraulic
    options over it; without it the whole tank (the paper variant: the quasi-steady one)."""
    import argparse

    from wave_actuator_ocp import cmd_sweep
    from wave_actuator_ocp.models.parameters import QUASI_STEADY
    p = argparse.ArgumentParser()
    cmd_sweep.add_arguments(p)

    def study(*argv: str):
        return cmd_sweep.build_study(p.parse_args(["--heights", "1", "--frequencies", "0.3",
                                                   "--out", "X", *argv]))
    assert study().tank == "whole" and study().tank_changes() == {}
    qs = study("--tank", "quasi-steady")
    assert qs.tank == "quasi-steady" and qs.tank_changes() == QUASI_STEADY
    assert qs.fingerprint() != study().fingerprint()
    over = study("--tank", "quasi-steady", "--tank-water-inertia", "on").tank_changes()
    assert over == {**QUASI_STEADY, "tank_water_inertia": True}
    assert study("--model", "paper").tank == "quasi-steady"
