"""Packed vectors are addressed by name: the layouts of models/layout.py and their use."""
from __future__ import annotations

import io
import tokenize
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from wave_actuator_ocp.models.layout import (COLLOCATED, COLLOCATED_COLUMNS, COLUMN_ALGEBRAIC,
                                             FORCED_STATE, FORCING, HYD, OPENINGS, PAPER_PARAMS,
                                             PAPER_STATE, SEA, SIM_PARAMS, STATE, STATE_COLUMNS,
                                             STEP_FORCING, STEP_STATE, TANK, Layout)

ROOT = Path(__file__).resolve().parents[1]
SOURCE_DIRS = ("wave_ocp", "models", "simulation", "ocp", "studies")
#: Variable names that hold a packed vector (model inputs, simulator parameters).
PACKED_NAMES = {"sea", "hyd", "forcing", "tank", "design", "p", "prm", "params", "sea_v",
                "tank_v", "hyd_v", "f0", "fc",
                # states, openings, stacked forcings and NLP parameters
                "x", "xa", "xi", "xb", "xe", "x_end", "xa_new", "u", "ue", "F", "P", "X",
                "xs5", "x3", "x5", "xf", "x1", "x4", "zs", "xdot", "xdot3", "xdot5", "s0", "s1",
                "gain", "states", "records", "s_ref", "s_c", "path_s", "r_ref", "r_c",
                "r_law", "path_r", "opening"}
LAYOUT_MODULE = ROOT / "models" / "layout.py"


def _numeric_subscripts(path: Path, root: Path = ROOT) -> list[str]:
    """``name[<number>`` or ``name[:<number>`` / ``name[<number>:`` on a packed-vector name
    (comments and strings are not code: the tokenizer skips them)."""
    toks = [t for t in tokenize.generate_tokens(io.StringIO(path.read_text()).readline)
            if t.type not in (tokenize.COMMENT, tokenize.NL, tokenize.NEWLINE,
                              tokenize.INDENT, tokenize.DEDENT)]
    hits = []
    for a, b, c, d in zip(toks, toks[1:], toks[2:], toks[3:]):
        if a.type != tokenize.NAME or a.string not in PACKED_NAMES or b.string != "[":
            continue
        first = d if c.string == "-" else c
        if first.type == tokenize.NUMBER or (c.string == ":" and d.type == tokenize.NUMBER):
            hits.append(f"{path.relative_to(root)}:{a.start[0]}: {a.line.strip()}")
    return hits


def test_no_positional_index_into_packed_vectors():
    """Fails on any ``sea[1]``, ``hyd[3]``, ``p[0:2]`` ... outside models/layout.py."""
    hits = []
    for folder in SOURCE_DIRS:
        for path in sorted((ROOT / folder).rglob("*.py")):
            if path != LAYOUT_MODULE:
                hits += _numeric_subscripts(path)
    assert not hits, "positional indexing into packed vectors:\n" + "\n".join(hits)


def test_scan_finds_positional_indexing(tmp_path):
    """The scanner itself catches the forms it is meant to catch (and skips comments)."""
    src = tmp_path / "x.py"
    src.write_text("a = sea[1]\nb = p[0:2]\nc = prm[:6]\nd = hyd[-1]\n# sea[2] in a comment\n"
                   "e = other[3]\nf = sea[SEA.index('omega')]\ng = xa[3]\nh = u[0] > 0\n"
                   "i = F[7:14]\nj = x[5:7]\nk = states[1, a]\nl = x[I_ZT]\n"
                   "m = 'xa[2] in a string'\n")
    hits = _numeric_subscripts(src, root=tmp_path)
    assert [h.split(":")[1] for h in hits] == ["1", "2", "3", "4", "8", "9", "10", "11", "12"]


@pytest.mark.parametrize("layout", [SEA, TANK, HYD, FORCING, SIM_PARAMS, PAPER_PARAMS, OPENINGS,
                                    STATE, STATE_COLUMNS, COLLOCATED, COLLOCATED_COLUMNS,
                                    COLUMN_ALGEBRAIC, FORCED_STATE, PAPER_STATE, STEP_STATE,
                                    STEP_FORCING],
                         ids=lambda lay: lay.name + str(lay.size))
def test_pack_unpack_round_trip_numpy(layout):
    """Packing distinct values and unpacking them returns each field where it was put."""
    values = {}
    start = 0
    for name, size in layout.fields:
        values[name] = np.arange(start, start + size, dtype=float) + 0.25
        start += size
    vec = layout.pack(**values)
    assert vec.shape == (layout.size,)
    np.testing.assert_array_equal(vec, np.arange(layout.size) + 0.25)  # exact: copies only
    back = layout.unpack(vec)
    assert list(back) == list(layout.names)
    for name, size in layout.fields:
        got = np.atleast_1d(back[name])
        np.testing.assert_array_equal(got, values[name])  # exact: copies only
        np.testing.assert_array_equal(np.atleast_1d(vec[layout.slice(name)]), values[name])


@pytest.mark.parametrize("kind", [ca.SX, ca.MX])
def test_pack_unpack_round_trip_casadi(kind):
    """unpack of a CasADi symbol gives its entries; pack of them is the same vector."""
    sym = SIM_PARAMS.sym(kind)
    parts = SIM_PARAMS.unpack(sym)
    again = SIM_PARAMS.pack(**parts)
    f = ca.Function("f", [sym], [again])
    x = np.arange(SIM_PARAMS.size) * 1.5 - 3.0
    np.testing.assert_array_equal(np.asarray(f(x)).ravel(), x)  # exact: a permutation of copies
    g = ca.Function("g", [sym], [parts["tank"][TANK.index("c_t")], parts["blocked"]])
    c_t, blocked = g(x)
    assert float(c_t) == x[SIM_PARAMS.slice("tank")][1]
    assert float(blocked) == x[SIM_PARAMS.index("blocked")]


def test_sizes_and_positions():
    """The parameter layouts are the model Functions' inputs after x, in order and size."""
    from wave_actuator_ocp.models import Boat
    from wave_actuator_ocp.models.dynamics import consistent_model, paper_model
    from wave_actuator_ocp.models.parameters import Hull
    from wave_actuator_ocp.simulation.consistent import N_PARAMS

    m = consistent_model(Boat())
    assert N_PARAMS == SIM_PARAMS.size == 2 + SEA.size + TANK.size + HYD.size + 2
    for fn, layout in ((m.rhs, SIM_PARAMS), (m.inertial_rhs, SIM_PARAMS),
                       (paper_model(Boat(hull=Hull())).rhs, PAPER_PARAMS)):
        sizes = [layout.slice(n).stop - layout.slice(n).start for n in layout.names]
        assert fn.name_in()[1:] == list(layout.names)
        assert [fn.nnz_in(i) for i in range(1, fn.n_in())] == sizes
    assert m.forced.name_in()[2] == "forcing" and m.forced.nnz_in(2) == FORCING.size
    assert SEA.index("omega") == 1 and TANK.index("c_t") == 1 and HYD.index("z_n") == 4


def test_state_layouts_are_the_model_functions_states():
    """Each state layout has the size of the state input of its model Function, the
    water-column state extends the quasi-steady one, and each simulator uses its form's."""
    from wave_actuator_ocp.models import Boat, SeaState
    from wave_actuator_ocp.models.dynamics import consistent_model, paper_model
    from wave_actuator_ocp.models.parameters import Hull
    from wave_actuator_ocp.simulation.consistent import QUADRATURES, _integrator
    from wave_actuator_ocp.simulation.irregular import _step_function
    from wave_actuator_ocp.simulation.valves import PhaseSchedule

    m = consistent_model(Boat())
    for fn, layout in ((m.rhs, STATE), (m.inertial_rhs, STATE_COLUMNS), (m.smooth, COLLOCATED),
                       (m.inertial_smooth, COLLOCATED_COLUMNS), (m.forced, FORCED_STATE),
                       (paper_model(Boat(hull=Hull())).rhs, PAPER_STATE)):
        assert fn.nnz_in(0) == layout.size, fn.name()
    assert m.inertial_smooth.nnz_in(1) == COLUMN_ALGEBRAIC.size
    assert m.rhs.nnz_in(1) == OPENINGS.size and OPENINGS.names == ("outlet", "inlet")
    assert STATE_COLUMNS.names[:STATE.size] == STATE.names
    assert STATE_COLUMNS.span("V_out", "V_in") == slice(5, 7)
    with pytest.raises(KeyError, match="comes before"):
        STATE.span("zt", "z")
    step = _step_function(m, None)
    assert step.nnz_in(0) == STEP_STATE.size + len(QUADRATURES)
    assert step.nnz_in(1) == STEP_FORCING.size == 3 * FORCING.size
    sea, rule = SeaState(2.0, 0.25), PhaseSchedule.paper_rule()
    plain = _integrator(Boat().quasi_steady(), sea, rule, surge=False)
    columns = _integrator(Boat().quasi_steady().with_tank(nozzle_length_m=0.5,
                                                          inlet_length_m=0.2),
                          sea, rule, surge=False)
    assert plain.layout is STATE and columns.layout is STATE_COLUMNS


def test_layout_errors():
    """Unknown, vector-valued and missing fields are refused with their names."""
    with pytest.raises(KeyError, match="no field 'nope'"):
        SEA.index("nope")
    with pytest.raises(KeyError, match="use slice"):
        SIM_PARAMS.index("u")
    with pytest.raises(KeyError, match="missing"):
        SEA.pack(A0=1.0)
    with pytest.raises(ValueError, match="repeated"):
        Layout("bad", (("a", 1), ("a", 2)))
    with pytest.raises(ValueError, match="packed 5 entries"):
        SEA.pack(A0=[1.0, 2.0], omega=1.0, k=1.0, cos_phi=1.0)


# --------------------------------------------------------------------------- NLP cache key
def test_polish_nlp_cache_key_is_named_and_reuses_the_nearest_mesh(monkeypatch):
    """get_polish_nlp reuses the cached free-duration NLP with the same openings per stage and
    the nearest interval counts, never one that differs in anything but the stages; with
    fraction 0 only the exact one (a stored polish is read on its own NLP)."""
    from wave_actuator_ocp.models import Boat
    from wave_actuator_ocp.ocp import transcription as tr
    from wave_actuator_ocp.ocp.points import point_model

    model = point_model(Boat(), "consistent")
    want = ((10, (1.0, 0.0)), (10, (0.0, 1.0)))
    near = ((11, (1.0, 0.0)), (9, (0.0, 1.0)))
    far = ((12, (1.0, 0.0)), (12, (0.0, 1.0)))
    cache = {tr._key(model, far, 3, "radau", "speed", True): "far",
             tr._key(model, near, 3, "radau", "speed", True): "near",
             tr._key(model, want, 4, "radau", "speed", True): "other degree",
             tr._key(model, want, 3, "radau", "speed", False): "fixed durations"}
    monkeypatch.setattr(tr, "_CACHE", cache)
    monkeypatch.setattr(tr, "get_nlp", lambda *a, **k: "new")
    key = next(iter(cache))
    assert isinstance(key, tr.NlpKey) and key.stages == far and key.degree == 3
    assert key.same_but_stages(tr._key(model, want, 3, "radau", "speed", True))
    assert not key.same_but_stages(tr._key(model, want, 4, "radau", "speed", True))
    assert tr.get_polish_nlp(model, want, 3, "radau", "speed") == "near"
    # fraction 0: the NLP of exactly these stages (a stored solution's sizes), never a near one
    assert tr.get_polish_nlp(model, want, 3, "radau", "speed", fraction=0.0) == "new"
    assert tr.get_polish_nlp(model, near, 3, "radau", "speed", fraction=0.0) == "near"
    assert tr.get_polish_nlp(model, want, 3, "legendre", "speed") == "new"
    other = ((10, (1.0, 0.0)), (10, (0.0, 0.0)))  # another opening pattern: no reuse
    assert tr.get_polish_nlp(model, other, 3, "radau", "speed") == "new"


# --------------------------------------------------------------------------- warm starts
def test_warm_start_is_typed_and_read_by_field():
    """OptimizationResult.warm is an OcpWarmStart; its relaxed optimum is handed out only for
    the very NLP it was solved on, and the sweep exports it from that field."""
    from dataclasses import fields

    from wave_actuator_ocp.ocp.relaxed_start import _warm_relaxed
    from wave_actuator_ocp.ocp.result import OcpWarmStart, OptimizationResult
    from wave_actuator_ocp.studies.solver import _export_warm

    warm_field = {f.name: f for f in fields(OptimizationResult)}["warm"]
    assert warm_field.default_factory is OcpWarmStart
    nlp, other, sol = object(), object(), object()
    w = OcpWarmStart(relaxed_nlp=nlp, relaxed=sol)
    assert w.polish is None and w.polish_nlp is None and w.all_sols == []
    assert w.relaxed_for(nlp) is sol and w.relaxed_for(other) is None

    class Result:
        warm = w
    assert _warm_relaxed(Result(), nlp) is sol and _warm_relaxed(None, nlp) is None

    class Config:
        variant, intervals, degree, scheme, objective = "consistent", 20, 3, "radau", "speed"
    exported = _export_warm("k", Result(), Config())
    assert exported is not None and exported.relaxed is sol and exported.key == "k"

    class Plain:  # a custom solve_one result without an OCP warm start
        warm = {"relaxed": sol}
    assert _export_warm("k", Plain(), Config()) is None


# --------------------------------------------------------------------------- one skeleton each
def test_one_small_builder_per_model_function():
    """Each Function of ConsistentModel has its own builder (models/dynamics.py), short enough
    to read in one screen, and the builder makes the Function the model holds."""
    import inspect
    from dataclasses import fields

    from wave_actuator_ocp.models import Boat, dynamics

    boat = Boat()
    model = dynamics.consistent_model(boat)
    names = [f.name for f in fields(dynamics.ConsistentModel) if f.name != "boat"]
    assert names == ["rhs", "smooth", "inertial_rhs", "inertial_smooth", "forced",
                     "forced_smooth", "forced_inertial"]
    for name in names:
        build = getattr(dynamics, f"_build_{name}")
        assert len(inspect.getsource(build).splitlines()) <= 25, name
        fn, held = build(model.boat, boat.tank.plate_area), getattr(model, name)
        assert fn.name() == held.name() and fn.name_in() == held.name_in()
        assert fn.n_instructions() == held.n_instructions()  # the same algorithm


def test_one_integration_loop_for_both_tank_forms():
    """The quasi-steady and the water-column integrators share one event loop; the water-column
    form differs only by its hooks."""
    from wave_actuator_ocp.simulation.consistent import _InertialIntegrator, _Integrator

    hooks = {"_start_segment", "_segment_events", "_first_event", "_on_stop", "_on_form_event"}
    assert "run" in vars(_Integrator) and "run" not in vars(_InertialIntegrator)
    assert hooks <= set(vars(_Integrator)) and hooks <= set(vars(_InertialIntegrator))


def test_layout_module_examples():
    """The docstring examples of models/layout.py run."""
    import doctest

    from wave_actuator_ocp.models import layout
    res = doctest.testmod(layout, verbose=False)
    assert res.attempted > 0 and res.failed == 0
