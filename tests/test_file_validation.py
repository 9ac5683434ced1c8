"""A schedule is what its files say, or it is refused: every file ``wave-ocp verify`` (and a
sweep, a ``--policy-file``) reads back is validated field by field, and every defect is one
line naming the file and the field, exit code 2, never a traceback.

Valid result directories are written once per module (a cheap optimize at 20 intervals per
variant, a 20 s irregular-sea simulation under a causal law, a time-series schedule re-simulated
as ``optimize --spectrum`` writes it); each test copies one, damages one file and runs the CLI
in-process.
"""
from __future__ import annotations

import io
import json
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from wave_actuator_ocp.cli import main
from wave_actuator_ocp.models.errors import InputError

SEA_ARGS = ["--spectrum", "jonswap", "--hs", "1.0", "--tp", "4.0", "--seed", "7",
            "--duration", "20", "--ramp", "5", "--pilot", "5"]
RANDOM = np.random.default_rng(1).bytes(600) + b"\xff"  # never UTF-8 (0xff is no UTF-8 byte)


# ------------------------------------------------------------------------------ fixtures
@pytest.fixture(scope="module")
def dirs(tmp_path_factory) -> dict[str, Path]:
    """Valid directories: ``bem`` (consistent, BEM hull), ``paper``, ``policy`` (a causal
    law's simulate run) and ``series`` (a non-causal time-series schedule)."""
    root = tmp_path_factory.mktemp("valid")
    out = {k: root / k for k in ("bem", "paper", "policy", "series")}
    assert main(["optimize", "--case", "2", "--intervals", "20", "--out", str(out["bem"])]) == 0
    assert main(["optimize", "--case", "2", "--model", "paper", "--intervals", "20",
                 "--out", str(out["paper"])]) == 0
    assert main(["simulate", *SEA_ARGS, "--policy", "check-valve",
                 "--out", str(out["policy"])]) == 0
    _write_series(out["series"])
    return out


def _write_series(d: Path) -> None:
    """A time-series schedule with its record, as ``optimize --spectrum`` writes it: the
    schedule.json figures are the re-simulation's own, so ``verify`` passes on it."""
    from wave_actuator_ocp.models import Boat
    from wave_actuator_ocp.models.hull import hydrodynamics_record
    from wave_actuator_ocp.models.spectra import SpectralSea
    from wave_actuator_ocp.simulation.irregular import TimeSchedule, simulate_irregular
    from wave_actuator_ocp.simulation.irregular_io import (sea_csv_text, time_schedule_csv_text,
                                                           write_json, write_text_atomic)
    # the default boat with the quasi-steady tank, the irregular-sea simulator's
    boat, sea = Boat().quasi_steady(), SpectralSea("jonswap", 1.0, 4.0, seed=7, duration_s=20.0)
    t = np.arange(0.0, 30.0, 0.5)
    out = (np.arange(t.size) % 4 < 2).astype(float)
    sched = TimeSchedule(t, out, 1.0 - out)
    run = dict(speed=0.5, duration=20.0, ramp_s=5.0, pilot_s=5.0)
    s = simulate_irregular(boat, sea, sched, **run).summary
    write_text_atomic(d / "sea.csv", sea_csv_text(sea.components))
    write_text_atomic(d / "schedule.csv", time_schedule_csv_text(sched))
    write_json(d / "schedule.json", {
        "model": "consistent", "kind": "non-causal time series over the realisation",
        "hydrodynamics": hydrodynamics_record(boat.hull), "tank": s["tank"],
        "sea_state": s["sea_state"],
        "cruise_speed_m_s": s["mean_speed_m_s"],
        "cruise_speed_stderr_m_s": s["mean_speed_stderr_m_s"], "status": "optimal",
        "stored_volume_change_m3": s["stored_volume_change_m3"], "initial_speed_m_s": 0.5,
        "duration_s": 20.0, "record_s": s["duration_s"], "ramp_s": 5.0, "pilot_s": 5.0,
        "dt_s": s["dt_s"], "degree": 3})


def _copy(dirs, kind: str, tmp_path: Path) -> Path:
    d = tmp_path / kind
    shutil.copytree(dirs[kind], d)
    return d


def _refused(argv: list[str], capsys, field: str, *words: str) -> str:
    """Run the CLI: exit 2, one line on stderr starting with ``field:``, holding ``words``."""
    rc = main(argv)
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert rc == 2, err
    assert len(lines) == 1 and "Traceback" not in err, err
    assert lines[0].startswith(f"wave-ocp: error: {field}:"), lines[0]
    for w in words:
        assert w in lines[0], lines[0]
    return lines[0]


# ------------------------------------------------------------------------ the edits
def _json(name: str, fn):
    """Edit the JSON file ``name`` of the directory with ``fn(data)``."""
    def edit(d: Path) -> None:
        p = d / name
        data = json.loads(p.read_text())
        fn(data)
        p.write_text(json.dumps(data))
    return edit


def _raw(name: str, data: bytes | str):
    def edit(d: Path) -> None:
        (d / name).write_bytes(data if isinstance(data, bytes) else data.encode())
    return edit


def _text(name: str, fn):
    def edit(d: Path) -> None:
        p = d / name
        p.write_text(fn(p.read_text()))
    return edit


def _csv_cell(name: str, line: int, column: str, value: str):
    """Set ``column`` of file line ``line`` (header = line 1) of the CSV ``name``."""
    def fn(text: str) -> str:
        rows = text.splitlines()
        col = rows[0].split(",").index(column)
        cells = rows[line - 1].split(",")
        cells[col] = value
        rows[line - 1] = ",".join(cells)
        return "\n".join(rows) + "\n"
    return _text(name, fn)


def _gap_in_outlet(text: str) -> str:
    """schedule.csv with the outlet closed on the 90 deg row (inside its open interval)."""
    rows = text.splitlines()
    for i, r in enumerate(rows[1:], start=1):
        c = r.split(",")
        if abs(float(c[1]) - 90.0) < 1e-9:
            assert c[2] == "1"  # the outlet is open there in the valid file
            c[2] = "0"
            rows[i] = ",".join(c)
            return "\n".join(rows) + "\n"
    raise AssertionError("no 90 deg row")


def _set(path: str, value):
    """``data[a][b]... = value`` for ``path`` "a.b"; ``[i]`` indexes a list ("a[0].b")."""
    keys = [int(k[1:-1]) if k.startswith("[") else k
            for k in re.findall(r"\[\d+\]|[^.\[\]]+", path)]

    def fn(data):
        for k in keys[:-1]:
            data = data[k]
        data[keys[-1]] = value
    return fn


def _pop(path: str):
    def fn(data):
        *head, last = path.split(".")
        for k in head:
            data = data[k]
        data.pop(last)
    return fn


SJ, SUM, POL, SEA = "schedule.json", "summary.json", "policy.json", "sea.csv"
DEEP = "[" * 100_000 + "]" * 100_000

REGULAR = {
    # item 7: the BEM hull record is read back, every field, against its database
    "bem hull mass negative": ("bem", _json(SJ, _set("hull.mass", -5000)), "schedule.json "
                               "hull.mass", "(0, 1e+08] kg"),
    "bem hull unknown key": ("bem", _json(SJ, _set("hull.colour", "red")),
                             "schedule.json hull.colour", "unknown key"),
    "bem hull mass not the database's": ("bem", _json(SJ, _set("hull.mass", 4000.0)),
                                         "schedule.json hull.mass", "database 'default_tank'"),
    "bem hull draft as text": ("bem", _json(SJ, _set("hull.draft", "0.266273")),
                               "schedule.json hull.draft", "a number"),
    "bem hull added mass": ("bem", _json(SJ, _set("hull.added_mass", 600.0)),
                            "schedule.json hull.added_mass", "from its database"),
    "bem hull hash": ("bem", _json(SJ, _set("hull.database_sha256", "0" * 64)),
                      "schedule.json hull.database_sha256"),
    "bem hull no database": ("bem", _json(SJ, _pop("hull.database")),
                             "schedule.json hull.database", "required"),
    "parameters name another hull": ("bem", _json(SJ, _set("parameters.hull", "box")),
                                     "schedule.json parameters.hull", "hull record"),
    "paper hull unknown key": ("paper", _json(SJ, _set("hull.colour", "red")),
                               "schedule.json hull.colour"),
    # item 8: the timing list is schedule.csv's, to the precision of the CSV
    "timing close at 999 s": ("bem", _json(SJ, _set("timing[0].close_s", 999.0)),
                              "schedule.json timing[0].close_s", "schedule.csv"),
    "timing open shifted 1 deg": ("bem", _json(SJ, lambda d: d["timing"][1].update(
        open_deg=d["timing"][1]["open_deg"] + 1.0)), "schedule.json timing[1].open_deg",
        "schedule.csv"),
    "timing empty": ("bem", _json(SJ, _set("timing", [])), "schedule.json timing",
                     "schedule.csv"),
    "timing unknown valve": ("bem", _json(SJ, _set("timing[0].valve", "middle")),
                             "schedule.json timing[0].valve"),
    "timing not a list": ("bem", _json(SJ, _set("timing", "open")), "schedule.json timing"),
    "csv contradicts timing": ("bem", _text("schedule.csv", _gap_in_outlet),
                               "schedule.json timing", "schedule.csv"),
    # item 9: metrics, model, nesting, integer length, UTF-8, types, unknown values
    "metrics key missing": ("bem", _json(SJ, _pop("metrics.mean_thrust_N")),
                            "schedule.json metrics.mean_thrust_N", "given"),
    "metrics text": ("bem", _json(SJ, _set("metrics", "fast")), "schedule.json metrics"),
    "metrics list": ("bem", _json(SJ, _set("metrics", [1, 2])), "schedule.json metrics"),
    "metric as text": ("bem", _json(SJ, _set("metrics.mean_thrust_N", "1.36")),
                       "schedule.json metrics.mean_thrust_N", "a number"),
    "metric as list": ("bem", _json(SJ, _set("metrics.absorbed_power_W", [1.0])),
                       "schedule.json metrics.absorbed_power_W"),
    "paper model on a consistent file": ("bem", _json(SJ, _set("model", "paper")),
                                         "schedule.json metrics.drag_area_m2"),
    "paper drag area missing": ("paper", _json(SJ, _pop("metrics.drag_area_m2")),
                                "schedule.json metrics.drag_area_m2"),
    "paper jet force text": ("paper", _json(SJ, _set("metrics.crest_mean_F_r_N", "2883")),
                             "schedule.json metrics.crest_mean_F_r_N"),
    "json 1e5 deep": ("bem", _raw(SJ, DEEP), "schedule.json", "nested"),
    "json 70 deep inside": ("bem", _json(SJ, _set("note", json.loads("[" * 70 + "]" * 70))),
                            "schedule.json", "nested at most 64"),
    "json 5000-digit integer": ("bem", _text(SJ, lambda t: t.replace(
        '"iterations": ', '"iterations": ' + "9" * 5000 + ", \"x\": ", 1)), "schedule.json",
        "digits"),
    "json not utf-8": ("bem", _raw(SJ, RANDOM), "schedule.json", "UTF-8"),
    "json a list": ("bem", _raw(SJ, "[1, 2]"), "schedule.json", "object"),
    "json key twice": ("bem", _text(SJ, lambda t: t.replace('"model": "consistent"',
                                                            '"model": "consistent", '
                                                            '"model": "paper"', 1)),
                       "schedule.json", "once"),
    "solution.csv not utf-8": ("bem", _raw("solution.csv", RANDOM), "solution.csv", "UTF-8"),
    "solution.csv text value": ("bem", _csv_cell("solution.csv", 3, "thrust_N", "big"),
                                "solution.csv line 3 thrust_N"),
    "nozzle length as text": ("bem", _json(SJ, _set("parameters.nozzle_length_m", "0.0")),
                              "schedule.json parameters.nozzle_length_m", "a number"),
    "tank water inertia as text": ("bem", _json(SJ, _set("parameters.tank_water_inertia",
                                                         "false")),
                                   "schedule.json parameters.tank_water_inertia"),
    "unknown parameter": ("bem", _json(SJ, _set("parameters.keel_m", 1.0)),
                          "schedule.json parameters.keel_m", "unknown key"),
    "unknown objective": ("bem", _json(SJ, _set("objective", "fastest")),
                          "schedule.json objective", "speed"),
    "unknown top-level key": ("bem", _json(SJ, _set("colour", "red")), "schedule.json colour"),
    "solver iterations as text": ("bem", _json(SJ, _set("solver.iterations", "31")),
                                  "schedule.json solver.iterations"),
    "sea state unknown key": ("bem", _json(SJ, _set("sea_state.wind_m_s", 3.0)),
                              "schedule.json sea_state.wind_m_s"),
}

IRREGULAR = {
    # causal law (simulate) directory: summary.json, policy.json, sea.csv
    "summary key missing": ("policy", _json(SUM, _pop("dt_s")), "summary.json dt_s"),
    "summary duration 1e12 s": ("policy", _json(SUM, _set("duration_s", 1e12)),
                                "summary.json duration_s", "36000"),
    "summary step 1e-9 s": ("policy", _json(SUM, _set("dt_s", 1e-9)), "summary.json dt_s"),
    "summary too many steps": ("policy", _json(SUM, lambda d: d.update(duration_s=36000.0,
                                                                        dt_s=1e-4)),
                               "summary.json dt_s", "steps"),
    "summary random bytes": ("policy", _raw(SUM, RANDOM), "summary.json", "UTF-8"),
    "summary 1e5 deep": ("policy", _raw(SUM, DEEP), "summary.json", "nested"),
    "summary flag as text": ("policy", _json(SUM, _set("hold_speed", "no")),
                             "summary.json hold_speed"),
    "summary unknown key": ("policy", _json(SUM, _set("colour", 1)), "summary.json colour"),
    "summary hull hash": ("policy", _json(SUM, _set("hydrodynamics.hull_database_sha256",
                                                    "0" * 64)),
                          "summary.json hydrodynamics.hull_database_sha256"),
    "summary speed as text": ("policy", _json(SUM, _set("initial_speed_m_s", "0.5")),
                              "summary.json initial_speed_m_s"),
    "policy key missing": ("policy", _json(POL, _pop("policy")), "policy.json policy"),
    "policy name a number": ("policy", _json(POL, _set("policy", 5)), "policy.json policy"),
    "policy parameter as text": ("policy", _json(POL, _set("parameters.p_out_crack_Pa", "0")),
                                 "policy.json parameters.p_out_crack_Pa", "a number"),
    "policy parameter out of range": ("policy", _json(POL, _set("parameters.p_out_crack_Pa",
                                                               1e9)),
                                      "policy.json parameters.p_out_crack_Pa"),
    "policy unknown parameter": ("policy", _json(POL, _set("parameters.lead_s", 0.1)),
                                 "policy.json parameters.lead_s"),
    "policy random bytes": ("policy", _raw(POL, RANDOM), "policy.json", "UTF-8"),
    "policy a list": ("policy", _raw(POL, "[]"), "policy.json", "object"),
    "policy unknown key": ("policy", _json(POL, _set("colour", 1)), "policy.json colour"),
    "policy not the summary's": ("policy", _json(POL, _set("parameters.p_out_crack_Pa",
                                                           100.0)),
                                 "policy.json", "summary.json"),
    "sea.csv random bytes": ("policy", _raw(SEA, RANDOM), "sea.csv", "UTF-8"),
    "sea.csv column missing": ("policy", _text(SEA, lambda t: t.replace("amplitude_m", "a", 1)),
                               "sea.csv column amplitude_m"),
    "sea.csv nan": ("policy", _csv_cell(SEA, 2, "amplitude_m", "nan"),
                    "sea.csv line 2 amplitude_m"),
    "sea.csv frequency 50 Hz": ("policy", _csv_cell(SEA, 3, "frequency_hz", "50"),
                                "sea.csv line 3 frequency_hz", "[0.01, 5]"),
    "sea.csv no rows": ("policy", _text(SEA, lambda t: t.splitlines()[0] + "\n"), "sea.csv"),
    # non-causal time-series directory: schedule.json, schedule.csv, sea.csv
    "series key missing": ("series", _json(SJ, _pop("record_s")), "schedule.json record_s"),
    "series record 1e12 s": ("series", _json(SJ, _set("record_s", 1e12)),
                             "schedule.json record_s", "36000"),
    "series step as text": ("series", _json(SJ, _set("dt_s", "0.02")), "schedule.json dt_s"),
    "series hull missing": ("series", _json(SJ, _pop("hydrodynamics")),
                            "schedule.json hydrodynamics"),
    "series start law unknown": ("series", _json(SJ, _set("start_policy", {"policy": "latch"})),
                                 "schedule.json start_policy.policy"),
    "series unknown key": ("series", _json(SJ, _set("colour", 1)), "schedule.json colour"),
    "series schedule.csv random bytes": ("series", _raw("schedule.csv", RANDOM),
                                         "schedule.csv", "UTF-8"),
    "series schedule.csv text time": ("series", _csv_cell("schedule.csv", 3, "time_s", "x"),
                                      "schedule.csv line 3 time_s"),
    "series schedule.csv opening 2": ("series", _csv_cell("schedule.csv", 4, "outlet_open",
                                                          "2"),
                                      "schedule.csv line 4 outlet_open"),
    "series schedule.csv time back": ("series", _csv_cell("schedule.csv", 4, "time_s", "0.1"),
                                      "schedule.csv line 4 time_s", "increasing"),
    "series schedule.csv column missing": ("series", _text("schedule.csv", lambda t: t.replace(
        "inlet_open", "inlet", 1)), "schedule.csv column inlet_open"),
    "series sea.csv random bytes": ("series", _raw(SEA, RANDOM), "sea.csv", "UTF-8"),
}


# --------------------------------------------------------------------------- the tests
def test_the_valid_directories_are_read_back(dirs):
    """The fixtures are what the toolkit writes, and its readers take every key of them."""
    from wave_actuator_ocp.ocp.schedule_io import read_schedule
    from wave_actuator_ocp.simulation.irregular_io import read_series_record, read_summary
    assert read_schedule(dirs["bem"]).boat.hull.database == "default_tank"
    assert read_schedule(dirs["paper"]).model == "paper"
    assert read_summary(dirs["policy"] / SUM)[3].name == "check-valve"
    assert read_series_record(dirs["series"] / SJ)[1]["duration"] == pytest.approx(20.0,
                                                                                  rel=1e-2)


@pytest.mark.parametrize("kind", ["policy", "series"])
def test_the_irregular_directories_verify(dirs, kind, tmp_path, capsys):
    """Re-simulated from their files, the records are met (the same simulation: to 1e-9)."""
    d = _copy(dirs, kind, tmp_path)
    assert main(["verify", str(d)]) == 0
    rep = json.loads((d / "verification.json").read_text())
    assert rep["passed"] and all(c["rel_error"] < 1e-9 for c in rep["checks"].values())


@pytest.mark.parametrize("name", sorted(REGULAR))
def test_a_damaged_schedule_is_refused(dirs, name, tmp_path, capsys):
    kind, edit, field, *words = REGULAR[name]
    d = _copy(dirs, kind, tmp_path)
    edit(d)
    _refused(["verify", str(d), "--no-surge"], capsys, field, *words)
    assert not (d / "verification.json").exists()


@pytest.mark.parametrize("name", sorted(IRREGULAR))
def test_a_damaged_irregular_record_is_refused(dirs, name, tmp_path, capsys):
    kind, edit, field, *words = IRREGULAR[name]
    d = _copy(dirs, kind, tmp_path)
    edit(d)
    _refused(["verify", str(d)], capsys, field, *words)
    assert not (d / "verification.json").exists()


def test_the_timing_holds_to_the_csv_precision(dirs, tmp_path):
    """An interval end moved by 1e-11 s (the CSV's 12 digits round at ~1e-12 of the 3.2 s
    period) is the same schedule; moved by 1e-6 s it is not."""
    from wave_actuator_ocp.ocp.schedule_io import read_schedule
    d = _copy(dirs, "bem", tmp_path)
    p = d / SJ
    data = json.loads(p.read_text())
    base = data["timing"][0]["close_s"]
    for shift, ok in ((1e-11, True), (1e-6, False)):
        data["timing"][0]["close_s"] = base + shift
        p.write_text(json.dumps(data))
        if ok:
            read_schedule(d)
        else:
            with pytest.raises(InputError, match="timing"):
                read_schedule(d)


@pytest.mark.parametrize("content, field, words", [
    (RANDOM, "tuned.json", "UTF-8"),
    ('{"policy": "check-valve", "parameters": {"p_out_crack_Pa": "0"}}',
     "tuned.json parameters.p_out_crack_Pa", "a number"),
    ('{"policy": "check-valve", "parameters": []}', "tuned.json parameters", "object"),
    (DEEP, "tuned.json", "nested")])
def test_a_damaged_policy_file_is_refused(content, field, words, tmp_path, capsys):
    f = tmp_path / "tuned.json"
    f.write_bytes(content if isinstance(content, bytes) else content.encode())
    for cmd in ("simulate", "optimize"):
        _refused([cmd, *SEA_ARGS, "--policy-file", str(f), "--out", str(tmp_path / cmd)],
                 capsys, field, words)
        assert not (tmp_path / cmd / "summary.json").exists()


# ------------------------------------------------------------------- TOML, warm starts
@pytest.mark.parametrize("text, words", [
    ("[study]\nname = 1" + "0" * 5000 + "\n", "digits"),
    ("[study]\nname = 1" + "0" * 200 + "\n", "digits"),
    ("x = " + "[" * 20000 + "]" * 20000 + "\n", "nested"),
    ("x = " + "[" * 70 + "]" * 70 + "\n", "nested at most 64"),
    (b"[study]\nname = '\xff'\n", "UTF-8"),
])
def test_a_damaged_study_file_is_refused(text, words, tmp_path, capsys):
    from wave_actuator_ocp.studies.study import load_study
    f = tmp_path / "bad.toml"
    f.write_bytes(text if isinstance(text, bytes) else text.encode())
    with pytest.raises(InputError, match=words):
        load_study(f)
    _refused(["sweep", str(f), "--out", str(tmp_path / "out")], capsys, "study", words,
             f.name)


def _npz(**arrays) -> bytes:
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    return buf.getvalue()


def _warm_bytes() -> bytes:
    from wave_actuator_ocp.ocp.transcription import Solution
    from wave_actuator_ocp.studies.warm import WarmStart, encode
    sol = Solution(np.ones(3), np.zeros(3), np.zeros(2), 1.0, "Solve_Succeeded", True, 3, 0.1,
                   0.0, np.zeros(1))
    return encode(WarmStart("H1.000_f0.300", ("consistent", 20, 3, "radau", "speed"), sol))[1]


@pytest.mark.parametrize("damage", ["truncated", "random", "empty", "meta missing",
                                    "meta a list", "meta key missing", "object array",
                                    "array 2-D", "array nan"])
def test_a_damaged_warm_start_is_a_cold_start(damage, capsys):
    """decode gives None and one warning line for any damage (the sweep then starts cold)."""
    from wave_actuator_ocp.studies.warm import JSON_FILE, NPZ_FILE, decode
    good = _warm_bytes()
    arrays = {k: np.ones(2) for k in ("x", "lam_x", "lam_g", "p")}
    meta = json.dumps({"key": "k", "nlp_signature": [], "f": 1.0, "status": "ok",
                       "success": True, "iterations": 1, "solve_time_s": 0.1,
                       "max_constraint_violation": 0.0})
    data = {"truncated": good[: len(good) // 2], "random": RANDOM, "empty": b"",
            "meta missing": _npz(**arrays),
            "meta a list": _npz(meta=np.array("[1]"), **arrays),
            "meta key missing": _npz(meta=np.array('{"key": "k"}'), **arrays),
            "object array": _npz(meta=np.array([{"a": 1}], dtype=object), **arrays),
            "array 2-D": _npz(meta=np.array(meta), **{**arrays, "x": np.ones((2, 2))}),
            "array nan": _npz(meta=np.array(meta), **{**arrays, "x": np.array([1.0, np.nan])}),
            }[damage]
    assert decode(NPZ_FILE, data) is None
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("warning: warm_start.npz") and \
        "starting cold" in err[0]
    # the undamaged file is read back whole
    warm = decode(NPZ_FILE, good)
    assert warm.key == "H1.000_f0.300" and warm.relaxed.x.tolist() == [1.0, 1.0, 1.0]
    assert decode(JSON_FILE, b"[1, 2]") == [1, 2]  # a custom warm start: any plain JSON
    assert capsys.readouterr().err == ""


# ------------------------------------------------------------------ the guarded reader
def test_the_guarded_reader_limits(tmp_path):
    from wave_actuator_ocp.jsonio import read_json, read_text
    f = tmp_path / "x.json"
    f.write_text('{"a": ' + "1" * 101 + "}")
    with pytest.raises(InputError, match="at most 100 digits"):
        read_json(f)
    f.write_text('{"a": ' + "1" * 100 + "}")
    assert read_json(f)["a"] == int("1" * 100)
    f.write_text('{"a": "' + "x" * 2000 + '"}')
    with pytest.raises(InputError, match="at most 1000 bytes") as e:
        read_json(f, max_bytes=1000)
    assert e.value.field == "x.json"
    with pytest.raises(InputError, match="an existing file"):
        read_json(tmp_path / "none.json")
    f.write_bytes(b"a,b\n1,\x002\n")
    with pytest.raises(InputError, match="NUL"):
        read_text(f)
