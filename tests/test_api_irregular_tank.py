"""``wao.optimize`` of an irregular sea: the whole tank's non-causal optimum by default (as
``wave-ocp optimize --spectrum``), the quasi-steady tank's horizon OCP with
``tank="quasi-steady"``; the result as data, a window that did not converge said so."""
from __future__ import annotations

import json

import numpy as np
import pytest

import wave_actuator_ocp as wao
from wave_actuator_ocp.cli import main
from wave_actuator_ocp.jsonio import json_default
from wave_actuator_ocp.models.spectra import SpectralSea

#: A short realisation and a short optimum over it: a 6 s record in 3 s windows (1 s
#: overlap), one OCP try per window, 2 s ramp and pilot, from the paper rule.
SEA = SpectralSea("pm", 1.0, 5.0, seed=2, duration_s=6.0, components_n=12)
OPT = dict(start_policy="paper-rule", ramp_s=2.0, pilot_s=2.0, window_s=3.0, overlap_s=1.0,
           iterations=1)


def test_the_default_is_the_whole_tanks_optimum_the_command_lines(tmp_path) -> None:
    from wave_actuator_ocp.ocp.noncausal_tank import NonCausalTankResult
    nc = wao.optimize(SEA, **OPT)
    assert isinstance(nc, NonCausalTankResult) and nc.success and nc.status == "optimal"
    s = nc.result.summary
    assert s["tank"].startswith("whole (") and s["ramp_s"] == 2.0
    # on/off openings only (the exported schedule), never worse than the start law beyond
    # the record's noise (the start law is every window's candidate)
    assert set(np.unique(np.r_[nc.schedule.outlet, nc.schedule.inlet])) <= {0.0, 1.0}
    assert s["mean_speed_m_s"] >= nc.causal.summary["mean_speed_m_s"] \
        - 2 * nc.causal.summary["mean_speed_stderr_m_s"]
    # the result as data: its record is plain JSON and says what the re-simulation gave
    record = json.loads(json.dumps(nc.as_dict(), default=json_default))
    assert record["status"] == "optimal" and record["windows"] == len(nc.windows) == 2
    assert record["mean_speed_m_s"] == s["mean_speed_m_s"]
    # the command line with the same start (the paper rule at the boat's spring: nothing to
    # tune) and settings: the same optimum in one process, to round-off
    out = tmp_path / "cli"
    assert main(["optimize", "--spectrum", "pm", "--hs", "1", "--tp", "5", "--seed", "2",
                 "--duration", "6", "--components", "12", "--start-policy", "paper-rule",
                 "--spring-stiffness", str(wao.Boat().tank.stiffness), "--ramp", "2",
                 "--pilot", "2", "--window", "3", "--overlap", "1",
                 "--fixed-point-iterations", "1", "--out", str(out)]) == 0
    cli = json.loads((out / "schedule.json").read_text())
    assert cli["status"] == "optimal"
    assert cli["cruise_speed_m_s"] == pytest.approx(s["mean_speed_m_s"], rel=1e-9)


def test_a_window_that_did_not_converge_is_reported_not_optimal() -> None:
    """One IPOPT iteration per solve (and per retry) converges in no window: the result says
    so and keeps the start law there, which its re-simulation then is."""
    nc = wao.optimize(SEA, max_iter=1, **OPT)
    assert not nc.success and nc.status != "optimal"
    assert nc.status.startswith("not converged: the window NLP failed in 2 of 2 windows")
    assert all(w.failed and w.accepted == 0 for w in nc.windows)
    u, u0 = nc.result.summary["mean_speed_m_s"], nc.causal.summary["mean_speed_m_s"]
    # the start law's openings replayed: its run again, to the integrator's tolerance
    assert u == pytest.approx(u0, rel=1e-7)
    assert not json.loads(json.dumps(nc.as_dict(), default=json_default))["success"]


def test_tank_quasi_steady_is_the_horizon_ocp_of_the_quasi_steady_boat() -> None:
    from wave_actuator_ocp.models.dynamics import IRREGULAR_TANK
    from wave_actuator_ocp.ocp.noncausal import NonCausalResult
    qs = wao.optimize(SEA, tank="quasi-steady", **OPT)
    assert isinstance(qs, NonCausalResult) and qs.success, qs.status
    assert qs.result.summary["tank"] == IRREGULAR_TANK
    # the same as the quasi-steady boat given: the option applies boat.quasi_steady()
    given = wao.optimize(SEA, wao.Boat().quasi_steady(), **OPT)
    assert given.result.summary["mean_speed_m_s"] == pytest.approx(
        qs.result.summary["mean_speed_m_s"], rel=1e-12)


@pytest.mark.parametrize("boat, options, field", [
    (None, {"tank": "half"}, "tank"),
    (None, {"tank": "quasi_steady "}, "tank"),
    (wao.Boat.paper(), {"tank": "whole"}, "tank"),  # no water columns to run
    (wao.Boat().with_tank(nozzle_length_m=0.0, inlet_length_m=0.0, plate_mass_kg=0.0,
                          spring_neutral_m=0.25), {}, "tank"),  # tank water, no columns
    (None, {"iterations": 0}, "iterations"),
])
def test_bad_tank_choices_are_one_line_errors(boat, options, field) -> None:
    from wave_actuator_ocp.api import optimize_request  # optimize's checks, nothing solved
    with pytest.raises(wao.InputError) as exc:
        optimize_request(SEA, boat, **(OPT | options))
    # (a tank short of the quasi-steady one: the field that differs, tank.<field>)
    assert exc.value.field.split(".")[0] == field and "\n" not in str(exc.value)
