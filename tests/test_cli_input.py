"""Bad input: exit code 2 and one line naming the field and the allowed range."""
from __future__ import annotations

import json

import pytest

from wave_actuator_ocp.cli import main

BAD = [
    (["--height", "5", "--frequency", "0.4"], "height", "0.1412"),  # breaking
    (["--height", "1", "--frequency", "0"], "frequency", "[0.01, 5] Hz"),
    (["--height", "1", "--frequency", "-0.2"], "frequency", "[0.01, 5] Hz"),
    (["--height", "0", "--frequency", "0.3"], "height", "[0.001, 30] m"),
    (["--height", "-1", "--frequency", "0.3"], "height", "[0.001, 30] m"),
    (["--height", "abc", "--frequency", "0.3"], "height", "finite number"),
    (["--height", "1", "--frequency", "nan"], "frequency", "finite number"),
    (["--case", "7"], "case", "1, 2, 3, 4"),
    (["--case", "x"], "case", "1, 2, 3, 4"),
    (["--case", "2", "--model", "quantum"], "model", "paper, consistent"),
    (["--height", "1", "--frequency", "0.3", "--heading", "0", "--speed", "20"], "speed",
     "encounter frequency"),  # following sea overtaken
    (["--case", "2", "--duration", "-3"], "duration", "(0, 36000]"),
    (["--case", "2", "--speed", "fast"], "speed", "finite number"),
    (["--height", "1"], "height", "--frequency"),
    (["--case", "2", "--tank", "columns"], "tank", "whole or quasi-steady"),
    # the paper variant takes the quasi-steady tank only, and so does the fixed-step
    # irregular-sea simulator that an irregular sea runs with --tank quasi-steady
    (["--case", "2", "--model", "paper", "--tank", "whole"], "tank",
     "quasi-steady for the paper variant"),
    (["--case", "2", "--model", "paper", "--nozzle-length", "0.5"], "tank.nozzle_length_m",
     "for the paper variant"),
    (["--case", "2", "--model", "paper", "--plate-mass", "300"], "plate_mass_kg",
     "QUASI_STEADY"),
    (["--spectrum", "jonswap", "--hs", "1", "--tp", "4", "--hull", "default", "--tank",
      "quasi-steady", "--tank-water-inertia", "on"], "tank.tank_water_inertia",
     "for an irregular-sea simulation"),
]


@pytest.mark.parametrize("argv,field,allowed", BAD)
def test_simulate_rejects(argv, field, allowed, tmp_path, capsys):
    rc = main(["simulate", *argv, "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err.strip()
    assert rc == 2
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert err.startswith(f"wave-ocp: error: {field}") and allowed in err
    assert not (tmp_path / "o").exists()


def test_unknown_option_is_one_line(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["simulate", "--case", "2", "--bogus", "--out", str(tmp_path)])
    assert exc.value.code == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1


def test_simulate_writes_outputs(tmp_path):
    out = tmp_path / "sim"
    assert main(["simulate", "--case", "2", "--duration", "5", "--out", str(out)]) == 0
    header = (out / "timeseries.csv").read_text().splitlines()[0].split(",")
    for col in ("time_s", "zeta_m", "z_m", "zt_m", "Fw_N", "thrust_N", "speed_m_s"):
        assert col in header
    summary = json.loads((out / "summary.json").read_text())
    assert summary["energy_audit"]["balance_error_rel"] < 1e-3
    assert "incident_power_beam_W" in summary["wave_power"]
    assert (out / "timeseries.png").stat().st_size > 10_000


def test_tank_option_reaches_the_boat(tmp_path):
    """--tank whole (the default) keeps the whole tank, --tank quasi-steady applies
    QUASI_STEADY before the individual options; simulate with it is the API's run with
    that boat."""
    import wave_actuator_ocp as wao
    from wave_actuator_ocp.cli import build_parser
    from wave_actuator_ocp.common import apply_hydraulics
    case = wao.paper_case(2)

    def boat(*argv: str):
        args = build_parser().parse_args(["simulate", "--case", "2", "--out", "x", *argv])
        return apply_hydraulics(args, case.boat)
    assert boat() == case.boat == boat("--tank", "whole") and case.boat.tank.inertial
    assert boat("--tank", "quasi-steady") == case.boat.quasi_steady()
    assert boat("--tank", "quasi_steady") == case.boat.quasi_steady()
    over = boat("--tank", "quasi-steady", "--nozzle-length", "0.3").tank
    assert over.inertial and over.inlet_column_length == 0.3 and over.plate_mass_kg == 0.0
    out = tmp_path / "sim"
    assert main(["simulate", "--case", "2", "--tank", "quasi-steady", "--duration", "3",
                 "--out", str(out)]) == 0
    cli = json.loads((out / "summary.json").read_text())
    api = wao.simulate(case, case.boat.quasi_steady(), duration_s=3.0).summary
    # one simulator, the same boat: equal to round-off; the whole tank ends elsewhere
    assert cli["final_speed_m_s"] == pytest.approx(api["final_speed_m_s"], rel=1e-9)
    whole = wao.simulate(case, duration_s=3.0).summary
    assert abs(whole["final_speed_m_s"] - api["final_speed_m_s"]) > 1e-4
