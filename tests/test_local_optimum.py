"""A converged optimum slower than the paper rule, which the NLP could have taken, is called a
local optimum (status ``local``), never ``optimal``; a paper rule that rests on a stroke stop
(outside the OCP's orbits) does not make it one."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np

import wave_actuator_ocp as wao
from wave_actuator_ocp.ocp.baseline import Baseline
from wave_actuator_ocp.ocp.config import OcpConfig
from wave_actuator_ocp.ocp.relaxed_start import paper_rule_comparison
from wave_actuator_ocp.ocp.reach import outcome_status
from wave_actuator_ocp.studies.solver import local_if_below_rule


def _base(speed: float, blocked: float) -> Baseline:
    return Baseline(speed, speed, SimpleNamespace(outputs={"blocked": np.array([0.0, blocked])}))


def test_paper_rule_comparison():
    boat = wao.Boat()  # c_t = 20 N/m
    cfg = OcpConfig()
    bounds = cfg.c_t_bounds
    assert paper_rule_comparison(cfg, bounds, _base(0.40, 0.0), boat, 0.39) == {
        "below_paper_rule": True, "paper_rule_on_stops": False}
    # within the relative margin, or slower: not below
    assert not paper_rule_comparison(cfg, bounds, _base(0.39, 0.0), boat, 0.39)[
        "below_paper_rule"]
    # on a stop: outside the OCP's feasible set
    assert paper_rule_comparison(cfg, bounds, _base(0.40, 1.0), boat, 0.39) == {
        "below_paper_rule": False, "paper_rule_on_stops": True}
    # its spring outside the bounds (a fixed c_t = 0): not a feasible point either
    assert not paper_rule_comparison(cfg, (0.0, 0.0), _base(0.40, 0.0), boat, 0.39)[
        "below_paper_rule"]
    # the thrust objective holds the speed: nothing to compare
    assert not paper_rule_comparison(cfg.with_(objective="thrust", speed=1.0), bounds,
                                     _base(0.40, 0.0), boat, 0.39)["below_paper_rule"]


def test_local_status_in_optimize_and_sweeps():
    res = SimpleNamespace(success=True, schedule=object(), status="Solve_Succeeded",
                          metrics={"below_paper_rule": True}, baseline_speed_m_s=0.4)
    assert outcome_status(res) == "local"
    res.metrics = {"below_paper_rule": False}
    assert outcome_status(res) == "optimal"
    res.metrics = {"below_paper_rule": True}
    row = local_if_below_rule({"status": "optimal", "message": ""}, res)
    assert row["status"] == "local" and "0.4" in row["message"]
    assert local_if_below_rule({"status": "unverified"}, res)["status"] == "unverified"
