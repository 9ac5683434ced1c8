"""Figures and summaries say what their data are: a row without a figure is drawn and
labelled (not a missing bar read as zero), one wave height is a profile (not a heat map of
one row), a constant column is written out, labels name a quantity and do not overlap, the
verification figure does not claim agreement of a plate position that is not determined,
and an optimisation's summary names what it maximised."""
from __future__ import annotations

import math
import re

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import QuadMesh
from matplotlib.figure import Figure
from matplotlib.text import Text

import wave_actuator_ocp as wao
from wave_actuator_ocp.studies import ablation, hydro_plots, plots


def _figure() -> tuple[Figure, object]:
    fig = Figure(figsize=(6.4, 4.6), layout="constrained")
    return fig, fig.subplots()


def _texts(fig: Figure) -> list[Text]:
    """Every visible, non-empty text a drawn figure shows (titles, labels, annotations,
    legend entries, and the tick labels of ticks inside the view: matplotlib keeps the
    labels of ticks outside it, undrawn)."""
    FigureCanvasAgg(fig).draw()
    ticks, shown = set(), []
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            lo, hi = sorted(axis.get_view_interval())
            span = hi - lo
            for tick in axis.get_major_ticks() + axis.get_minor_ticks():
                ticks.update((id(tick.label1), id(tick.label2)))
                if lo - 1e-9 * span <= tick.get_loc() <= hi + 1e-9 * span:
                    shown += [t for t in (tick.label1, tick.label2) if t.get_visible()]
    shown += [t for t in fig.findobj(Text) if id(t) not in ticks and t.get_visible()]
    return [t for t in shown if t.get_text().strip()]


def _overlaps(fig: Figure) -> list[tuple[str, str]]:
    """Pairs of texts whose boxes overlap by more than 1 pixel each way."""
    boxes = [(t.get_text(), t.get_window_extent()) for t in _texts(fig)]
    out = []
    for i, (a, ba) in enumerate(boxes):
        for b, bb in boxes[i + 1:]:
            w = min(ba.x1, bb.x1) - max(ba.x0, bb.x0)
            h = min(ba.y1, bb.y1) - max(ba.y0, bb.y0)
            if w > 1.0 and h > 1.0:
                out.append((a, b))
    return out


def _outside(fig: Figure) -> list[str]:
    """Texts drawn in an Axes (annotations, notes) that leave it: clipped or run under the
    colour bar."""
    FigureCanvasAgg(fig).draw()
    out = []
    for ax in fig.axes:
        box = ax.get_window_extent()
        for t in ax.texts:
            b = t.get_window_extent()
            if b.x0 < box.x0 - 1 or b.x1 > box.x1 + 1 or b.y0 < box.y0 - 1 or b.y1 > box.y1 + 1:
                out.append(t.get_text())
    return out


def _ablation_rows() -> list[dict]:
    status = {("columns", "optimised"): "unverified", ("columns + plate", "0"): "timeout",
              ("all", "0"): "timeout", ("all", "optimised"): "Maximum_Iterations_Exceeded"}
    rows = []
    for i, (c, _) in enumerate(ablation.CONFIGURATIONS):
        for mode in ("0", "optimised"):
            st = status.get((c, mode), "optimal")
            rows.append({"configuration": c, "c_t_mode": mode, "status": st,
                         "cruise_speed_m_s": 0.5 + 0.02 * i if st == "optimal" else math.nan})
    return rows


def test_ablation_draws_rows_without_a_figure_as_labelled_placeholders(tmp_path) -> None:
    rows = _ablation_rows()
    sea = wao.paper_case(2).sea
    fig = ablation._plot(tmp_path / "ablation.png", rows, sea, wao.Boat.paper(),
                         ablation.AblationSettings(intervals=40))
    assert (tmp_path / "ablation.png").is_file()
    ax = fig.axes[0]
    words = [t.get_text() for t in ax.texts]
    assert words.count("timeout") == 2 and "unverified" in words and "max. iterations" in words
    # a bar per optimal row, each at its speed; nothing drawn at zero height
    bars = [p for c in ax.containers for p in c.patches]
    assert len(bars) == sum(r["status"] == "optimal" for r in rows)
    assert all(b.get_height() > 0.0 for b in bars)
    title = ax.get_title()
    assert "cruise speed" in title and "H = 1.25 m" in title and "f = 0.3 Hz" in title
    assert "consistent model" in title and "paper hydrodynamics" in title
    assert "40 intervals" in title
    assert not _overlaps(fig) and not _outside(fig)


def _paper_case_rows(column: str, values) -> list[dict]:
    """The four paper cases: one height (1.25 m), cases 3 and 4 at the same period."""
    return [{"key": f"case{i + 1}", "label": f"case {i + 1}", "H_m": 1.25, "f_hz": f,
             "T_s": 1.0 / f, "status": "optimal", column: v}
            for i, (f, v) in enumerate(zip((0.4, 0.3, 0.2, 0.2), values))]


def _is_heat_map(ax) -> bool:
    """Cells (pcolormesh/imshow) or markers coloured by a value (a colour scale)."""
    return bool(ax.images) or any(isinstance(c, QuadMesh) or c.get_array() is not None
                                  for c in ax.collections)


def test_sea_states_at_one_height_are_a_profile_not_a_heat_map() -> None:
    rows = _paper_case_rows("cruise_speed_m_s", (0.45, 0.68, 0.90, 0.95))
    fig, ax = _figure()
    plots.plot_heat_map(rows, "cruise_speed_m_s", ax=ax)
    assert not _is_heat_map(ax) and len(fig.axes) == 1  # no colour bar
    assert ax.get_xlabel() == "wave period T (s)"
    assert "cruise speed" in ax.get_ylabel() and "(m/s)" in ax.get_ylabel()
    assert "H = 1.25 m" in ax.get_title()
    # every case a labelled marker at its value
    xs, ys = np.concatenate([ln.get_xdata() for ln in ax.lines if ln.get_marker() == "o"]), \
        np.concatenate([ln.get_ydata() for ln in ax.lines if ln.get_marker() == "o"])
    assert sorted(np.round(ys, 9)) == [0.45, 0.68, 0.9, 0.95]
    assert sorted(np.round(xs, 9).tolist()) == [2.5, 3.333333333, 5.0, 5.0]
    labels = {t.get_text() for t in ax.texts}
    assert {"case 1: 0.45", "case 2: 0.68", "case 3: 0.9", "case 4: 0.95"} <= labels
    assert not _overlaps(fig) and not _outside(fig)


def test_one_row_of_a_grid_is_a_profile_and_a_failed_state_is_labelled() -> None:
    rows = [{"key": f"T{t:g}", "T_s": t, "H_m": 1.0, "status": "optimal",
             "cruise_speed_m_s": 0.1 * t} for t in (3.0, 4.0, 5.0, 6.0)]
    rows[2].update(status="Maximum_Iterations_Exceeded", cruise_speed_m_s=math.nan)
    fig, ax = _figure()
    plots.plot_heat_map(rows, "cruise_speed_m_s", ax=ax)
    assert not _is_heat_map(ax)
    assert "T5: Maximum_Iterations_Exceeded" in {t.get_text() for t in ax.texts}


def test_a_full_grid_is_still_a_heat_map() -> None:
    rows = [{"key": f"k{i}", "T_s": t, "H_m": h, "status": "optimal",
             "cruise_speed_m_s": 0.1 * i}
            for i, (t, h) in enumerate([(3, 1.0), (4, 1.0), (3, 1.5), (4, 1.5)])]
    fig, ax = _figure()
    plots.plot_heat_map(rows, "cruise_speed_m_s", ax=ax)
    assert any(isinstance(c, QuadMesh) for c in ax.collections) and len(fig.axes) == 2


@pytest.mark.parametrize("layout", ["grid", "one height", "scattered"])
def test_a_constant_column_is_written_out_not_coloured(layout: str) -> None:
    pts = {"grid": [(3, 1.0), (4, 1.0), (3, 1.5), (4, 1.5)],
           "one height": [(2.5, 1.25), (3.3, 1.25), (5.0, 1.25)],
           "scattered": [(3, 1.0), (4, 1.5), (5, 1.0)]}[layout]
    rows = [{"key": f"k{i}", "T_s": t, "H_m": h, "status": "optimal", "c_t_N_m": 20.0}
            for i, (t, h) in enumerate(pts)]
    fig, ax = _figure()
    plots.plot_heat_map(rows, "c_t_N_m", ax=ax)
    notes = [t.get_text() for t in ax.texts if "everywhere" in t.get_text()]
    assert notes == ["optimal spring stiffness c_t = 20 N/m everywhere"]
    assert len(fig.axes) == 1  # no colour bar for a single value
    assert not any(c.get_array() is not None and not isinstance(c, QuadMesh)
                   for c in ax.collections)


def test_constant_value_tolerates_rounding_only() -> None:
    assert plots.constant_value(np.array([20.0, 20.0 * (1 + 1e-12), math.nan])) == \
        pytest.approx(20.0, rel=1e-9)
    assert plots.constant_value(np.array([20.0, 20.1])) is None
    assert plots.constant_value(np.array([math.nan])) is None


def test_capture_width_map_labels_are_quantities_and_do_not_overlap(tmp_path) -> None:
    rows = [{"key": f"k{i}", "T_s": t, "H_m": h, "status": "optimal",
             "capture_width_ratio": v}
            for i, (t, h, v) in enumerate([(3.3, 1.0, 1.0e-4), (4.0, 1.0, 8.6e-6),
                                           (3.3, 1.5, 7.9e-5), (4.0, 1.5, 7.4e-6)])]
    for rs in (rows, _paper_case_rows("capture_width_ratio", (8.6e-6, 1e-4, 7.4e-6, 7.9e-6))):
        fig = Figure(figsize=(6.4, 4.6), dpi=110, layout="constrained")
        ax = fig.subplots()
        plots.plot_heat_map(rs, "capture_width_ratio", ax=ax)
        labels = [ax.get_ylabel()] + [a.get_ylabel() for a in fig.axes[1:]]
        assert any("capture width ratio" in lb and lb.endswith("(-)") for lb in labels)
        assert not _overlaps(fig), _overlaps(fig)
        assert not _outside(fig), _outside(fig)
    path = plots.heat_map(rows, "capture_width_ratio", "capture width ratio", "-",
                          tmp_path / "cw.png")
    assert path.is_file()


def test_hydrodynamics_labels_name_the_quantity_and_do_not_overlap(tmp_path) -> None:
    w = np.linspace(0.3, 6.0, 30)
    fake = {"omega_rad_s": w, "A33_kg": 2e4 / (1 + w), "B33_N_s_per_m": 2e4 * w * np.exp(-w),
            "X3_N_per_m": 1.6e5 * np.exp(-w), "RAO": 1.0 / (1 + w ** 2),
            "plate_force_N_per_m": 1e4 * np.ones_like(w)}
    curves = {"paper": fake, "default": {k: v * 1.1 for k, v in fake.items()}}
    captured = {}
    real = Figure.savefig

    def keep(fig, *a, **k):
        captured["fig"] = fig
        return real(fig, *a, **k)

    Figure.savefig = keep
    try:
        hydro_plots.plot_hydrodynamics(tmp_path / "h.png", curves, hydro_plots.case_marks())
    finally:
        Figure.savefig = real
    fig = captured["fig"]
    for ax in fig.axes:
        label = ax.get_ylabel()
        assert re.fullmatch(r"[a-z][^()]*\w[^()]* \([^()]+\)", label), label
    assert not _overlaps(fig), _overlaps(fig)


@pytest.fixture(scope="module")
def case2_speed():
    """Case 2, cruise speed, c_t = 0 (its bounds), a coarse mesh: the paper's published
    model."""
    case = wao.paper_case(2)
    return wao.optimize(case.sea, boat=case.paper_boat, intervals=16)  # 65 iterations


def test_verification_figure_does_not_claim_an_undetermined_plate_position(case2_speed
                                                                           ) -> None:
    assert case2_speed.c_t == 0.0
    v = wao.verify(case2_speed, surge=False)
    check = v.checks["zt_range"]
    assert check["c_t_N_m"] == 0.0 and "not determined" in check["note"]
    fig = Figure(figsize=(8, 6), layout="constrained")
    axes = fig.subplots(2, 1)
    wao.plot_verification(v, axes)
    assert "not compared" in axes[1].get_title() and "not determined" in axes[1].get_title()
    assert "not compared" in axes[0].get_title()  # the figure's verdict says it too
    # the stroke limits are drawn, so where each curve sits is visible
    flat = [ln.get_ydata()[0] for ln in axes[1].lines if len(set(ln.get_ydata())) == 1]
    assert min(flat) == pytest.approx(0.0, abs=1e-12) and \
        max(flat) == pytest.approx(case2_speed.boat.tank.stroke, rel=1e-12)


def test_zt_note_with_a_spring_or_tank_water() -> None:
    from wave_actuator_ocp.ocp.verify import zt_note
    tank = wao.Boat().tank
    assert "not determined" not in zt_note(tank.__class__(**{**vars(tank), "stiffness": 20.0}))
    water = tank.__class__(**{**vars(tank), "stiffness": 0.0, "tank_water_inertia": True})
    assert "weakly determined" in zt_note(water)


def test_speed_summary_names_the_objective(case2_speed) -> None:
    text = repr(case2_speed)
    assert "speed U = 0.6" in text and "where T = R(U) (maximised)" in text
    assert "objective speed =" not in text and len(text) < 300


def _number(pattern: str, text: str) -> float:
    m = re.search(pattern, text)
    assert m, (pattern, text)
    return float(m.group(1))


def test_thrust_summary_says_net_thrust_at_the_fixed_speed_with_its_parts() -> None:
    case = wao.paper_case(2)
    res = wao.optimize(case, case.paper_boat, objective="thrust", speed=1.5, intervals=20)
    text = repr(res)
    assert res.objective_summary() in text
    assert "net thrust T - R(U) at the fixed U = 1.5 m/s" in text and "(maximised" in text
    num = r"(-?\d+(?:\.\d+)?(?:e[-+]\d+)?)"
    net = _number(rf"at the fixed U = 1\.5 m/s: {num} N", text)
    thrust = _number(rf"mean thrust {num} N", text)
    drag = _number(rf"R\(U\) {num} N\)", text)
    # printed to 6 (net) and 4 (parts) significant digits: the rounding is the tolerance
    assert net == pytest.approx(res.mean_thrust_N - res.resistance_N, rel=1e-5)
    assert thrust == pytest.approx(res.mean_thrust_N, rel=1e-3) and thrust > 0.0
    assert drag == pytest.approx(res.resistance_N, rel=1e-3) and drag > 0.0
    assert len(text) < 300


def test_power_summary_names_what_was_maximised() -> None:
    case = wao.paper_case(2)
    power = wao.optimize(case, case.paper_boat, objective="power", speed=1.5, intervals=20)
    text = power.objective_summary()
    assert text.startswith("mean power absorbed by the plate at the fixed U = 1.5 m/s: ")
    assert _number(r": (\d+(?:\.\d+)?) W \(maximised\)", text) == \
        pytest.approx(power.absorbed_power_W, rel=1e-5)


def test_paper_variant_summary_is_a_crest_mean_at_the_forcing_speed() -> None:
    paper = wao.optimize(wao.paper_case(2), variant="paper", objective="thrust", intervals=20)
    text = repr(paper)
    assert "crest-mean jet force F_r at the forcing speed 2.058 m/s" in text
    assert " U = " not in text  # the paper variant's figure is not a boat speed
