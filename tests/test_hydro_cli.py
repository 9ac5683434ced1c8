"""CLI of the hydrodynamics: options of simulate, the hydro command's bad input."""
from __future__ import annotations

import json

import pytest

from wave_actuator_ocp.cli import main

BAD = [
    (["simulate", "--case", "2", "--hydrodynamics", "cfd"], "hydrodynamics", "bem, paper"),
    (["simulate", "--case", "2", "--plate-force", "tank"], "plate_force", "pressure, hull"),
    (["simulate", "--case", "2", "--hull", "nope.nc"], "hull", "default, box"),
    (["simulate", "--case", "2", "--model", "paper", "--hydrodynamics", "bem"],
     "hydrodynamics", "paper with --model paper"),
    (["hydro", "--hull", "ship"], "hull", "box"),
    (["hydro", "--hull", "box", "--panels", "3"], "panels", "[8, 20000]"),
    (["hydro", "--hull", "box", "--panels", "12.5"], "panels", "integer"),
    (["hydro", "--hull", "box", "--frequencies", "3,1,10"], "frequencies", "LO < HI"),
    (["hydro", "--hull", "box", "--frequencies", "1,2"], "frequencies", "LO,HI,N"),
    (["hydro", "--hull", "box", "--frequencies", "1,2,x"], "frequencies", "finite number"),
]


@pytest.mark.parametrize("argv,field,allowed", BAD)
def test_hydro_options_reject(argv, field, allowed, tmp_path, capsys):
    out = tmp_path / "o.nc" if argv[0] == "hydro" else tmp_path / "o"
    rc = main([*argv, "--out", str(out)])
    err = capsys.readouterr().err.strip()
    assert rc == 2
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert err.startswith(f"wave-ocp: error: {field}") and allowed in err
    assert not out.exists()


def test_simulate_records_the_hydrodynamics(tmp_path):
    out = tmp_path / "sim"
    assert main(["simulate", "--case", "2", "--duration", "3", "--hull", "box",
                 "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert (s["hydrodynamics"], s["plate_force"], s["hull"]) == ("bem", "pressure", "box")
    assert len(s["hull_database_sha256"]) == 64
    assert s["energy_audit"]["balance_error_rel"] < 1e-9
