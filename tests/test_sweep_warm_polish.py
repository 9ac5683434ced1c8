"""A sweep carries the whole tank's polish warm start between sea states (and processes):
its file form (studies/warm.py), its refusals, and a real two-sea-state sweep whose second
sea state re-solves its neighbour's polish instead of running the check-valve seed."""
from __future__ import annotations

import io
import json
from types import SimpleNamespace

import numpy as np
import pytest

from wave_actuator_ocp.ocp.transcription import Solution
from wave_actuator_ocp.studies.warm import NPZ_FILE, WarmStart, decode, encode

SIGNATURE = ("consistent", 40, 3, "radau", "speed")
STAGES = ((4, (1.0, 1.0)), (9, (1.0, 0.0)), (11, (1.0, 1.0)), (9, (0.0, 1.0)), (7, (1.0, 1.0)))
#: The whole tank, every effect on, given explicitly (the package defaults may change): the
#: BEM default hull with the plate pressure, 0.5 m water columns, the plate mass, the tank
#: water's inertia.
WHOLE_TANK = {"hydrodynamics": "bem", "plate_force": "pressure", "tank_model": "whole",
              "hydraulics": (("nozzle_length_m", 0.5), ("plate_mass_kg", 300.0),
                             ("tank_water_inertia", True))}


def _sol(n: int, m: int, seed: int) -> Solution:
    rng = np.random.default_rng(seed)
    return Solution(rng.normal(size=n), rng.normal(size=n), rng.normal(size=m), 0.25,
                    "Solve_Succeeded", True, 7, 0.05, 1e-9, rng.normal(size=5))


def _warm(relaxed: bool = True) -> WarmStart:
    return WarmStart("H1.000_f0.300", SIGNATURE, _sol(30, 20, 1) if relaxed else None,
                     _sol(12, 9, 2), STAGES)


def _same(a: Solution, b: Solution) -> None:
    for k in ("x", "lam_x", "lam_g", "p"):
        np.testing.assert_array_equal(getattr(a, k), getattr(b, k))  # stored, not computed
    for k in ("status", "success", "iterations"):
        assert getattr(a, k) == getattr(b, k)
    for k in ("f", "solve_time_s", "max_constraint_violation"):
        assert getattr(a, k) == pytest.approx(getattr(b, k), rel=1e-15)


@pytest.mark.parametrize("relaxed", [True, False])
def test_a_polish_warm_start_round_trips(relaxed, capsys) -> None:
    """encode -> decode gives back the polish (and the relaxed part when there is one), the
    stage structure as the cache's key wants it (int intervals, float openings), and writes
    plain arrays only (read with allow_pickle=False)."""
    w = _warm(relaxed)
    name, data = encode(w)
    assert name == NPZ_FILE
    with np.load(io.BytesIO(data), allow_pickle=False) as z:
        assert {"meta", "polish_x", "polish_lam_x", "polish_lam_g", "polish_p"} <= set(z.files)
        assert ("x" in z.files) is relaxed
    back = decode(name, data)
    assert capsys.readouterr().err == ""
    assert back.key == w.key and back.nlp_signature == SIGNATURE
    assert back.parts() == (("relaxed", "polish") if relaxed else ("polish",))
    _same(back.polish, w.polish)
    if relaxed:
        _same(back.relaxed, w.relaxed)
    else:
        assert back.relaxed is None
    assert back.polish_stages == STAGES and hash(back.polish_stages) == hash(STAGES)
    assert all(type(n) is int and all(type(u) is float for u in us)
               for n, us in back.polish_stages)


def test_a_relaxed_only_file_of_before_is_still_read() -> None:
    """A file without ``parts`` (the layout before the polish was carried) is the relaxed
    solution alone."""
    sol = _sol(6, 4, 3)
    meta = {"key": "k", "nlp_signature": list(SIGNATURE), "f": 0.25,
            "status": "Solve_Succeeded", "success": True, "iterations": 7,
            "solve_time_s": 0.05, "max_constraint_violation": 1e-9}
    buf = io.BytesIO()
    np.savez(buf, meta=np.array(json.dumps(meta)),
             **{k: getattr(sol, k) for k in ("x", "lam_x", "lam_g", "p")})
    back = decode(NPZ_FILE, buf.getvalue())
    assert back.parts() == ("relaxed",) and back.polish_stages is None
    _same(back.relaxed, sol)


def _damaged(how: str) -> bytes:
    """A polish warm start damaged in one way."""
    _, data = encode(_warm())
    with np.load(io.BytesIO(data), allow_pickle=False) as z:
        arrays = {k: np.array(z[k]) for k in z.files}
    meta = json.loads(str(arrays.pop("meta")))
    stage = {"intervals 0": [[0, [1.0, 1.0]], [39, [1.0, 0.0]]],
             "intervals 2.5": [[2.5, [1.0, 1.0]], [38, [1.0, 0.0]]],
             "intervals true": [[True, [1.0, 1.0]], [39, [1.0, 0.0]]],
             "opening 0.5": [[20, [0.5, 1.0]], [20, [1.0, 0.0]]],
             "one opening": [[20, [1.0]], [20, [1.0, 0.0]]],
             "total 3": [[2, [1.0, 1.0]], [1, [1.0, 0.0]]],
             "total 5000": [[2500, [1.0, 1.0]], [2500, [1.0, 0.0]]],
             "no stages": [], "stages text": "40"}
    if how in stage:
        meta["polish_stages"] = stage[how]
    elif how == "polish x nan":
        arrays["polish_x"][3] = np.nan
    elif how == "polish x 2-D":
        arrays["polish_x"] = arrays["polish_x"].reshape(3, 4)
    elif how == "polish lam_x short":
        arrays["polish_lam_x"] = arrays["polish_lam_x"][:-1]
    elif how == "polish lam_g missing":
        del arrays["polish_lam_g"]
    elif how == "polish scalars missing":
        del meta["polish"]
    elif how == "polish iterations text":
        meta["polish"]["iterations"] = "7"
    elif how == "unknown part":
        meta["parts"] = ["relaxed", "polish", "extra"]
    elif how == "object polish array":
        arrays["polish_p"] = np.array([{"a": 1}], dtype=object)
    buf = io.BytesIO()
    np.savez(buf, meta=np.array(json.dumps(meta)), **arrays)
    return buf.getvalue()


@pytest.mark.parametrize("how", [
    "intervals 0", "intervals 2.5", "intervals true", "opening 0.5", "one opening", "total 3",
    "total 5000", "no stages", "stages text", "polish x nan", "polish x 2-D",
    "polish lam_x short", "polish lam_g missing", "polish scalars missing",
    "polish iterations text", "unknown part", "object polish array"])
def test_a_damaged_polish_is_a_cold_start(how, capsys) -> None:
    """Any damage to the polish part (its arrays, scalars or stage structure) makes the whole
    file a cold start, said in one warning line naming the file."""
    assert decode(NPZ_FILE, _damaged(how), source="H1.000_f0.300/warm_start.npz") is None
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith("warning: H1.000_f0.300/warm_start.npz is not a readable warm "
                             "start (") and err[0].endswith("starting cold")


def test_encode_refuses_a_warm_start_without_a_solution_or_stages() -> None:
    with pytest.raises(ValueError, match="neither"):
        encode(WarmStart("k", SIGNATURE))
    with pytest.raises(ValueError, match="polish_stages"):
        encode(WarmStart("k", SIGNATURE, None, _sol(3, 2, 4), ((1, (0.5, 1.0)),) * 4))


def test_export_keeps_the_polish_and_its_stages() -> None:
    """_export_warm takes the polish (without its 'extra') and the polish NLP's stages,
    with or without a relaxed solution; neither, or a polish of no valve structure: none."""
    from dataclasses import replace

    from wave_actuator_ocp.ocp.result import OcpWarmStart
    from wave_actuator_ocp.studies.solver import _export_warm
    config = SimpleNamespace(variant="consistent", intervals=40, degree=3, scheme="radau",
                             objective="speed")
    pol = replace(_sol(12, 9, 5), extra={"not": "plain"})
    res = SimpleNamespace(warm=OcpWarmStart(polish_nlp=SimpleNamespace(stages=STAGES),
                                            polish=pol))
    w = _export_warm("k", res, config)
    assert w.relaxed is None and w.polish.extra == {} and w.polish_stages == STAGES
    assert w.nlp_signature == SIGNATURE
    np.testing.assert_array_equal(w.polish.x, pol.x)
    assert _export_warm("k", SimpleNamespace(warm=OcpWarmStart()), config) is None
    gate = SimpleNamespace(warm=OcpWarmStart(polish_nlp=SimpleNamespace(
        stages=((20, (1.0,)), (20, (0.0,)))), polish=pol))
    assert _export_warm("k", gate, config) is None


@pytest.fixture(scope="module")
def whole_tank_study():
    from wave_actuator_ocp.studies.study import study_from_grid
    return study_from_grid([1.0, 1.1], [0.3], name="wholetank", intervals=40, **WHOLE_TANK)


def test_a_polish_that_cannot_be_this_nlps_is_refused(whole_tank_study) -> None:
    """Another transcription, an invalid stage structure, or arrays whose sizes are not the
    polish NLP's: no warm polish (a cold start, or the relaxed part alone)."""
    from wave_actuator_ocp.studies.solver import _warm_for, boat_for, config_for
    from wave_actuator_ocp.studies.tasks import Task
    s = whole_tank_study
    p = s.sea_points[1]
    boat, config = boat_for(p, s), config_for(s)
    assert boat.tank.inertial and boat.tank.plate_mass_kg == pytest.approx(300.0, rel=1e-12)

    def shim(w):
        return _warm_for(Task(p, s, warm_start=w), boat, config)
    good_stages_bad_sizes = WarmStart("k", SIGNATURE, None, _sol(12, 9, 6), STAGES)
    assert shim(good_stages_bad_sizes) is None  # 12 values are not this NLP's x
    assert shim(WarmStart("k", ("consistent", 80, 3, "radau", "speed"), None,
                          _sol(12, 9, 6), STAGES)) is None
    bad = WarmStart("k", SIGNATURE, _sol(30, 20, 1), _sol(12, 9, 6), ((1, (0.5, 1.0)),) * 40)
    got = shim(bad)  # the polish refused, the relaxed part still offered
    assert got is not None and got.warm.polish is None and got.warm.polish_nlp is None
    assert got.warm.relaxed is bad.relaxed
    assert shim(WarmStart("k", SIGNATURE, None, _sol(12, 9, 6), ((0, (1.0, 1.0)),))) is None


def test_a_whole_tank_sweep_warm_starts_from_the_neighbours_polish(
        whole_tank_study, tmp_path, monkeypatch) -> None:
    """Two neighbouring sea states of the whole tank (40 intervals): the first from the
    check-valve seed, the second from the first's polish (``solver.starts[0].start ==
    'warm'`` in its schedule.json, far fewer iterations); both verified by re-simulation.
    The reach from rest (simulated surge runs, several seconds a sea state) is not what this
    test is about and is taken as reached (tests/test_sweep_real.py runs it). The stored
    warm start is then read back in a cleared NLP cache (as a fresh process): its polish NLP
    is rebuilt, the very NLP the whole tank's warm start accepts."""
    from wave_actuator_ocp.ocp import reach, transcription
    from wave_actuator_ocp.ocp.polish import WARM_POLISH_MAX_ITER
    from wave_actuator_ocp.studies.matrix import read_matrix
    from wave_actuator_ocp.studies.solver import _warm_for, boat_for, config_for
    from wave_actuator_ocp.studies.sweep import run_sweep
    from wave_actuator_ocp.studies.tasks import Task

    def reached(boat, sea, schedule, speed, u0=0.0, **_):
        return reach.Reach(speed, u0, speed, True, True, 0)
    monkeypatch.setattr(reach, "assess_reach", reached)
    s = whole_tank_study
    run_sweep(s, tmp_path, workers=1, progress=False)
    rows = {r["key"]: r for r in read_matrix(tmp_path / "matrix.csv")}
    cold = next(r for r in rows.values() if not r["warm_started"])
    warm = next(r for r in rows.values() if r["warm_started"])
    starts = {k: json.loads((tmp_path / k / "schedule.json").read_text())["solver"]["starts"]
              for k in rows}
    assert starts[cold["key"]][0]["start"] == "seed"
    first = starts[warm["key"]][0]
    assert first["start"] == "warm" and first["converged"] and first["kept"], first
    assert len(starts[warm["key"]]) == 1  # no seed run
    assert first["iterations"] <= WARM_POLISH_MAX_ITER
    assert warm["iterations"] <= 0.5 * cold["iterations"], (warm, cold)
    for r in rows.values():
        assert r["status"] == "optimal" and r["verified"], r
        assert r["verify_error"] < s.tolerance
    # a larger wave, the same tank: a faster cruise speed (warm and cold alike)
    lo, hi = rows["H1.000_f0.300"], rows["H1.100_f0.300"]
    assert hi["cruise_speed_m_s"] > lo["cruise_speed_m_s"] > 0.0
    # the stored warm start, read back as a fresh process would
    data = (tmp_path / cold["key"] / NPZ_FILE).read_bytes()
    w = decode(NPZ_FILE, data)
    assert w.polish is not None and sum(n for n, _ in w.polish_stages) >= 4
    monkeypatch.setattr(transcription, "_CACHE", {})
    p = next(q for q in s.sea_points if q.key == warm["key"])
    boat, config = boat_for(p, s), config_for(s)
    shim = _warm_for(Task(p, s, warm_start=w), boat, config)
    nlp = shim.warm.polish_nlp
    assert nlp is not None and nlp.stages == w.polish_stages and nlp.n_x == w.polish.x.size
    from wave_actuator_ocp.ocp.points import point_model
    assert transcription.get_polish_nlp(point_model(boat, "consistent"), nlp.stages,
                                        config.degree, config.scheme, config.objective,
                                        fraction=0.0) is nlp
