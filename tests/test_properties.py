"""Property-based tests (Hypothesis): generated values and files at every entry point.

Every CLI number, study TOML, schedule CSV/JSON and API constructor either works or raises
:class:`InputError` (CLI: exit code 2, one line on stderr) - never a traceback - and a command
writes nothing outside its ``--out``. The expensive work behind validation (IPOPT, the
simulators, the sweep engine) is replaced by a stub that raises :class:`Passed`: reaching it
means every input was accepted, which is also allowed.
"""
from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from wave_actuator_ocp.cli import main
from wave_actuator_ocp.models import Boat, Hull, Resistance, SeaState, Tank, Water
from wave_actuator_ocp.models.errors import InputError, from_mapping
from wave_actuator_ocp.ocp.schedule_io import boat_parameters, read_schedule, \
    read_schedule_csv, write_schedule
from wave_actuator_ocp.simulation.valves import PhaseSchedule
from wave_actuator_ocp.studies.study import load_study

FEW = settings(max_examples=25, deadline=None, derandomize=True,
               suppress_health_check=[HealthCheck.function_scoped_fixture,
                                      HealthCheck.too_slow])


class Passed(Exception):
    """Raised by the stubs: validation let the input through to the real work."""


def _stub(*_a, **_k):
    raise Passed


#: Numbers as a user types them: ordinary, huge, tiny, negative, non-finite, not numbers.
HOSTILE = st.sampled_from(["1e308", "-1e308", "1e-309", "1e-308", "0", "-0", "nan", "inf",
                           "-inf", "", " ", "0x10", "1,5", "1_000", "+1", ".5", "5.", "abc",
                           "1e", "--1", "-0.5,1", "0.5,,1", "1e3", "True", "-1", "1e400"])
NUMBER_TEXT = st.one_of(
    HOSTILE, HOSTILE,
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.floats(min_value=-50, max_value=50).map(lambda x: f"{x:g}"),
    st.integers(-10**6, 10**6).map(str),
    st.text(alphabet="0123456789.-+eE, ", max_size=8),
)


def typed(lo: float, hi: float) -> st.SearchStrategy[str]:
    """Mostly a plausible value in [lo, hi] (so the other fields get tested too), else any
    text from :data:`NUMBER_TEXT`."""
    ok = st.floats(lo, hi).map(lambda x: f"{x:.6g}")
    return st.one_of(ok, ok, ok, NUMBER_TEXT)


H, F, U = typed(0.1, 2.0), typed(0.15, 0.6), typed(0.0, 3.0)
LIST_TEXT = st.one_of(NUMBER_TEXT, st.lists(NUMBER_TEXT, min_size=1, max_size=4).map(",".join))


def typed_list(lo: float, hi: float) -> st.SearchStrategy[str]:
    """A comma-separated list, mostly of plausible values."""
    return st.one_of(st.lists(typed(lo, hi), min_size=1, max_size=3).map(",".join), LIST_TEXT)


def _tree(root: Path) -> dict[str, tuple[int, float]]:
    return {str(p.relative_to(root)): (p.stat().st_size, p.stat().st_mtime)
            for p in root.rglob("*")}


def _run_cli(argv_fn, monkeypatch, capsys) -> None:
    """Run ``argv_fn(out)`` in a fresh directory: exit 0, 1 or 2 or the Passed stub; never a
    traceback; nothing changed outside ``out``."""
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        (root / "neighbour.txt").write_text("keep me")
        out = root / "out"
        before = _tree(root)
        old = os.getcwd()
        os.chdir(root)
        try:
            rc = main(argv_fn(str(out)))
        except Passed:
            rc = None
        except SystemExit as exc:  # argparse
            rc = exc.code
        finally:
            os.chdir(old)
        err = capsys.readouterr().err
        assert "Traceback" not in err
        if rc == 2:
            assert len(err.strip().splitlines()) == 1 and err.startswith("wave-ocp: error:")
        else:
            assert rc in (None, 0, 1)
        after = {k: v for k, v in _tree(root).items() if not (k == "out" or
                                                                k.startswith("out" + os.sep))}
        assert after == {k: v for k, v in before.items() if k != "out"}


@pytest.fixture
def stubs(monkeypatch):
    import wave_actuator_ocp.ocp.optimize as opt
    import wave_actuator_ocp.ocp.verify as ver
    import wave_actuator_ocp.simulation.consistent as cons
    import wave_actuator_ocp.simulation.paper as pap
    import wave_actuator_ocp.studies.sweep as sw
    monkeypatch.setattr(opt, "optimize", _stub)
    monkeypatch.setattr(cons, "simulate", _stub)
    monkeypatch.setattr(pap, "simulate_paper_cli", _stub)
    monkeypatch.setattr(pap, "simulate_paper", _stub)  # the API's path (simulate --model paper)
    monkeypatch.setattr(sw, "run_sweep", _stub)
    monkeypatch.setattr(ver, "verify_consistent", _stub)
    monkeypatch.setattr(ver, "verify_paper", _stub)


# ------------------------------------------------------------------------------ CLI numbers
@FEW
@given(h=H, f=F, heading=typed(90, 180), speed=U, dur=typed(0.1, 10))
@example(h="1", f="1e308", heading="180", speed="1", dur="1")  # the commands
@example(h="1e-309", f="1e-308", heading="180", speed="1", dur="1")
@example(h="0.5", f="0.3", heading="180", speed="1e308", dur="1")
@example(h="0.5", f="0.3", heading="180", speed="-1", dur="1e308")
def test_simulate_numbers(h, f, heading, speed, dur, stubs, monkeypatch, capsys):
    _run_cli(lambda out: ["simulate", "--height", h, "--frequency", f, "--heading", heading,
                          "--speed", speed, "--duration", dur, "--out", out],
             monkeypatch, capsys)


@FEW
@given(h=H, f=F, speed=U, n=typed(4, 200).map(lambda t: t.split(".")[0]),
       deg=typed(1, 5).map(lambda t: t.split(".")[0]), it=typed(1, 500), obj=st.sampled_from(["speed", "thrust", "power", "x"]),
       model=st.sampled_from(["consistent", "paper", ""]))
@example(h="1", f="1e308", speed="1", n="10", deg="3", it="5", obj="thrust", model="consistent")
@example(h="1e-309", f="1e-308", speed="1", n="10", deg="3", it="5", obj="power",
         model="consistent")
@example(h="0.5", f="0.3", speed="1e308", n="10", deg="3", it="5", obj="thrust",
         model="consistent")
def test_optimize_numbers(h, f, speed, n, deg, it, obj, model, stubs, monkeypatch, capsys):
    _run_cli(lambda out: ["optimize", "--height", h, "--frequency", f, "--speed", speed,
                          "--intervals", n, "--degree", deg, "--max-iter", it, "--objective",
                          obj, "--model", model, "--out", out], monkeypatch, capsys)


@FEW
@given(start=U, case=st.sampled_from(["1", "2", "3", "4", "0", "x", "2.0"]))
def test_optimize_start_and_case(start, case, stubs, monkeypatch, capsys):
    _run_cli(lambda out: ["optimize", "--case", case, "--initial-speed", start, "--out", out],
             monkeypatch, capsys)


@FEW
@given(hs=typed_list(0.1, 2.0), fs=typed_list(0.15, 0.6), heading=typed(90, 180),
       workers=typed(1, 4).map(lambda t: t.split(".")[0]), timeout=typed(0, 100),
       n=typed(4, 100).map(lambda t: t.split(".")[0]))
def test_sweep_numbers(hs, fs, heading, workers, timeout, n, stubs, monkeypatch, capsys):
    _run_cli(lambda out: ["sweep", "--heights", hs, "--frequencies", fs, "--heading", heading,
                          "--workers", workers, "--timeout", timeout, "--intervals", n,
                          "--out", out], monkeypatch, capsys)


@FEW
@given(tol=typed(1e-6, 0.5))
def test_verify_tolerance(tol, stubs, monkeypatch, capsys, tmp_path):
    d = tmp_path / "pair"
    if not d.exists():
        write_schedule(d, _SCHED, _data())
    try:
        rc = main(["verify", str(d), "--tolerance", tol])
    except Passed:
        rc = None
    except SystemExit as exc:  # argparse
        rc = exc.code
    assert rc in (None, 2)
    assert "Traceback" not in capsys.readouterr().err


# ------------------------------------------------------------------------------ files
SEA = SeaState(1.25, 0.3, 180.0)
_SCHED = PhaseSchedule((0.0, 1.0, 4.0), (0.0, 1.0, 0.0), (1.0, 0.0, 1.0))


def _data() -> dict:
    return {"model": "consistent", "objective": "speed", "sea_state": SEA.as_dict(),
            "parameters": boat_parameters(Boat()), "cruise_speed_m_s": 0.5,
            "period_s": SEA.encounter_period(0.5), "timing": [],
            "hull": {k: v for k, v in Boat().as_dict()["hull"].items()},
            "water": {k: v for k, v in Boat().as_dict()["water"].items()},
            "metrics": {"mean_thrust_N": 1.0, "absorbed_power_W": 1.0},
            "solver": {"status": "Solve_Succeeded", "iterations": 1, "solve_time_s": 0.1,
                       "max_constraint_violation": 0.0}}


JSON_VALUES = st.one_of(st.none(), st.booleans(), st.integers(-10**12, 10**12),
                        st.floats(allow_nan=False, allow_infinity=False),
                        st.text(max_size=6), st.lists(st.integers(), max_size=2),
                        st.dictionaries(st.text(max_size=3), st.integers(), max_size=2))
PATHS = st.sampled_from([
    ("hull", "mass"), ("hull", "added_mass"), ("hull", "extra_key"), ("hull", "length"),
    ("water", "density"), ("water", "gravity"), ("water", "kinematic_viscosity"),
    ("water", "salinity"), ("parameters", "c_t"), ("parameters", "b_t"),
    ("parameters", "nozzle_radius_m"), ("parameters", "plate_beam_m"),
    ("parameters", "inlet_tied_to_nozzle"), ("parameters", "discharge_coefficient"),
    ("sea_state", "height_m"), ("sea_state", "frequency_hz"), ("sea_state", "heading_deg"),
    ("", "cruise_speed_m_s"), ("", "period_s"), ("", "model"), ("", "hull"), ("", "water"),
    ("", "parameters"), ("", "initial_speed_m_s")])


@FEW
@given(path=PATHS, value=JSON_VALUES)
@example(path=("hull", "extra_key"), value=1.0)  # the schedule.json defects
@example(path=("hull", "mass"), value=-4000.0)
@example(path=("water", "density"), value=0)
@example(path=("water", "density"), value="1025")
def test_schedule_json_fields(path, value):
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        data = _data()
        sect, key = path
        (data[sect] if sect else data)[key] = value
        write_schedule(d, _SCHED, data)
        try:
            read_schedule(d)
        except InputError as exc:
            assert exc.field and exc.allowed


CSV_CELL = st.one_of(NUMBER_TEXT, st.sampled_from(["0", "1", "0.5", "2", "-1"]))


@FEW
@given(rows=st.lists(st.lists(CSV_CELL, min_size=0, max_size=5), max_size=6),
       bom=st.booleans(), crlf=st.booleans(),
       header=st.sampled_from(["time_s,phase_deg,outlet_open,inlet_open",
                               "phase_deg,time_s,inlet_open,outlet_open", "time_s,phase_deg",
                               "", "a,b,c,d"]))
def test_schedule_csv_files(rows, bom, crlf, header):
    nl = "\r\n" if crlf else "\n"
    text = nl.join([header] + [",".join(r) for r in rows]) + nl
    with tempfile.TemporaryDirectory() as tmp:
        p = Path(tmp) / "schedule.csv"
        p.write_bytes(("\ufeff" if bom else "").encode() + text.encode())
        try:
            sched = read_schedule_csv(p)
        except InputError as exc:
            assert exc.field and exc.allowed
        else:
            assert all(0.0 <= v <= 1.0 for v in sched.outlet + sched.inlet)


@FEW
@given(raw=st.binary(max_size=40))
def test_schedule_csv_bytes(raw):
    with tempfile.TemporaryDirectory() as tmp:
        p = Path(tmp) / "schedule.csv"
        p.write_bytes(raw)
        with pytest.raises(InputError):
            read_schedule_csv(p)


TOML_SCALAR = st.one_of(st.integers(-10**6, 10**6), st.floats(allow_nan=True),
                        st.booleans(), st.text(alphabet="abc_ 1.", max_size=6),
                        st.lists(st.floats(-10, 10), max_size=3))


def _toml(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v == math.inf else
                                            "-inf" if v == -math.inf else repr(v))
    if isinstance(v, list):
        return "[" + ", ".join(_toml(x) for x in v) + "]"
    if isinstance(v, str):
        return json.dumps(v)
    return str(v)


STUDY_KEYS = st.sampled_from([
    ("study", "model"), ("study", "objective"), ("study", "speed_m_s"), ("study", "name"),
    ("ocp", "intervals"), ("ocp", "degree"), ("ocp", "speed_bounds_m_s"),
    ("ocp", "c_t_bounds_N_m"), ("ocp", "nozzle_radius_bounds_m"), ("tank", "damping_N_s_m"),
    ("tank", "nozzle_radius_m"), ("verify", "tolerance"), ("grid", "heights_m"),
    ("grid", "frequencies_hz"), ("grid", "heading_deg"), ("grid", "unknown"),
    ("study", "bogus")])


@FEW
@given(edits=st.lists(st.tuples(STUDY_KEYS, TOML_SCALAR), max_size=3))
def test_study_toml(edits):
    doc = {"study": {"name": "p"}, "grid": {"heights_m": [0.5, 1.0],
                                           "frequencies_hz": [0.3]}}
    for (sect, key), value in edits:
        doc.setdefault(sect, {})[key] = value
    text = "".join(f"[{s}]\n" + "".join(f"{k} = {_toml(v)}\n" for k, v in t.items())
                   for s, t in doc.items())
    with tempfile.TemporaryDirectory() as tmp:
        p = Path(tmp) / "s.toml"
        p.write_text(text)
        try:
            load_study(p)
        except InputError as exc:
            assert exc.field and exc.allowed


@FEW
@given(raw=st.binary(max_size=60))
def test_study_toml_bytes(raw):
    with tempfile.TemporaryDirectory() as tmp:
        p = Path(tmp) / "s.toml"
        p.write_bytes(raw)
        try:
            load_study(p)
        except InputError:
            pass


# ------------------------------------------------------------------------------ Python API
NUMBERS = st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                    st.integers(-10**30, 10**30), st.text(max_size=4),
                    st.none(), st.booleans())


def typed_num(lo: float, hi: float):
    """Mostly a plausible number in [lo, hi], else anything from :data:`NUMBERS`."""
    return st.one_of(st.floats(lo, hi), st.floats(lo, hi), NUMBERS)


@FEW
@given(h=typed_num(0.1, 2), f=typed_num(0.1, 1), heading=typed_num(0, 180),
       u=typed_num(0, 5))
def test_sea_state_constructor(h, f, heading, u):
    try:
        sea = SeaState(h, f, heading)
        sea.encounter_period(u)
    except InputError as exc:
        assert exc.field and exc.allowed


@FEW
@given(cls=st.sampled_from([Water, Hull, Tank, Resistance]), data=st.data())
def test_parameter_constructors(cls, data):
    from dataclasses import fields
    names = [f.name for f in fields(cls)] + ["unknown"]
    kw = data.draw(st.dictionaries(st.sampled_from(names), NUMBERS, max_size=3))
    try:
        obj = from_mapping(cls, kw, cls.__name__.lower())
    except InputError as exc:
        assert exc.field and exc.allowed
    else:
        for f in fields(obj):
            v = getattr(obj, f.name)
            if f.name == "plate_force":  # the one categorical field (Hull): a valid choice
                from wave_actuator_ocp.models.parameters import PLATE_FORCES
                assert v in PLATE_FORCES
                continue
            assert v is None or math.isfinite(v)


@FEW
@given(intervals=st.one_of(st.integers(4, 200), NUMBERS),
       degree=st.one_of(st.integers(1, 5), NUMBERS), speed=typed_num(0, 5),
       objective=st.sampled_from(["speed", "thrust", "power", "x", 3]))
def test_ocp_config_constructor(intervals, degree, speed, objective):
    from wave_actuator_ocp.ocp.config import OcpConfig
    try:
        OcpConfig(intervals=intervals, degree=degree, speed=speed, objective=objective)
    except InputError as exc:
        assert exc.field and exc.allowed


@FEW
@given(amps=st.lists(typed_num(0.0, 1.0), min_size=0, max_size=3),
       freqs=st.lists(typed_num(0.1, 1.0), min_size=0, max_size=3),
       phases=st.lists(typed_num(0.0, 6.3), min_size=0, max_size=3),
       heading=typed_num(0.0, 180.0))
def test_irregular_wave_constructor(amps, freqs, phases, heading):
    from wave_actuator_ocp.models.waves import IrregularWave
    try:
        sea = IrregularWave(amps, freqs, phases, heading)
    except InputError as exc:
        assert exc.field and exc.allowed
    else:
        assert all(math.isfinite(a) for a in sea.amplitudes_m)


# ------------------------------------------------------------------------------ irregular seas,
# valve laws and hydrodynamics (the options added with them)
@pytest.fixture
def heavy_stubs(stubs, monkeypatch):
    import wave_actuator_ocp.models.bem_solver as bem
    import wave_actuator_ocp.ocp.horizon as hor
    import wave_actuator_ocp.simulation.irregular as irr
    import wave_actuator_ocp.simulation.irregular_tank as irt
    import wave_actuator_ocp.simulation.tuning as tun
    monkeypatch.setattr(irr, "simulate_irregular", _stub)
    monkeypatch.setattr(irt, "simulate_irregular_tank", _stub)  # the whole tank's
    monkeypatch.setattr(tun, "tune_policy", _stub)
    monkeypatch.setattr(hor, "horizon_cruise_speed", _stub)
    monkeypatch.setattr(bem, "compute_database", _stub)


@FEW
@given(spectrum=st.sampled_from(["jonswap", "pm", "x", ""]), hs=typed(0.2, 2.0),
       tp=typed(3.0, 10.0), gamma=typed(1.0, 5.0), seed=typed(0, 100).map(lambda t: t[:3]),
       comps=typed(5, 50).map(lambda t: t.split(".")[0]), dur=typed(10, 200),
       ramp=typed(0, 20), pilot=typed(0, 20))
def test_irregular_simulate_numbers(spectrum, hs, tp, gamma, seed, comps, dur, ramp, pilot,
                                    heavy_stubs, monkeypatch, capsys):
    _run_cli(lambda out: ["simulate", "--spectrum", spectrum, "--hs", hs, "--tp", tp,
                          "--gamma", gamma, "--seed", seed, "--components", comps,
                          "--duration", dur, "--ramp", ramp, "--pilot", pilot, "--out", out],
             monkeypatch, capsys)


@FEW
@given(policy=st.sampled_from(["schedule", "threshold", "x", ""]), hs=typed(0.2, 2.0),
       tp=typed(3.0, 10.0), real=typed(1, 4).map(lambda t: t.split(".")[0]),
       tune=typed(10, 200), evals=typed(1, 50).map(lambda t: t.split(".")[0]))
def test_irregular_optimize_numbers(policy, hs, tp, real, tune, evals, heavy_stubs,
                                    monkeypatch, capsys):
    _run_cli(lambda out: ["optimize", "--spectrum", "jonswap", "--hs", hs, "--tp", tp,
                          "--policy", policy, "--realisations", real, "--tune-duration", tune,
                          "--max-evals", evals, "--out", out], monkeypatch, capsys)


@FEW
@given(panels=typed(8, 400), freqs=st.one_of(
    st.tuples(typed(0.1, 1.0), typed(1.0, 10.0), typed(2, 40).map(lambda t: t.split(".")[0]))
    .map(",".join), LIST_TEXT), hull=st.sampled_from(["box", "default", "x", ""]))
def test_hydro_numbers(panels, freqs, hull, heavy_stubs, monkeypatch, capsys):
    _run_cli(lambda out: ["hydro", "--hull", hull, "--panels", panels, "--frequencies", freqs,
                          "--out", out], monkeypatch, capsys)


@FEW
@given(hydro=st.sampled_from(["bem", "paper", "x", ""]),
       plate=st.sampled_from(["pressure", "hull", "x"]),
       hull=st.sampled_from(["default", "box", "x", "missing.nc"]),
       model=st.sampled_from(["consistent", "paper"]))
def test_hydrodynamics_options(hydro, plate, hull, model, heavy_stubs, monkeypatch, capsys):
    _run_cli(lambda out: ["simulate", "--case", "2", "--model", model, "--hydrodynamics", hydro,
                          "--plate-force", plate, "--hull", hull, "--out", out],
             monkeypatch, capsys)
