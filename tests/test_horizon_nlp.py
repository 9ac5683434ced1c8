"""One interval builder for the horizon and window NLPs (ocp.horizon_nlp)."""
import ast
from pathlib import Path

import numpy as np

from wave_actuator_ocp.models import Boat
from wave_actuator_ocp.models.dynamics import consistent_model, tank_vector

OCP = Path(__file__).resolve().parents[1] / "ocp"


def _calls(path: Path) -> set[str]:
    """Names of the functions and methods ``path`` calls."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Call):
            f = node.func
            out.add(f.attr if isinstance(f, ast.Attribute) else getattr(f, "id", ""))
    return out


def test_the_horizon_and_window_nlps_are_built_in_one_place():
    """Neither module writes the collocation of an interval or creates its IPOPT solver
    itself: both go through ocp.horizon_nlp (whose solvers carry the stop callback)."""
    for name in ("horizon.py", "horizon_window.py"):
        calls = _calls(OCP / name)
        assert not calls & {"forced_smooth", "nlpsol", "ipopt_options", "Function"}, name
        assert {"banded_nlp", "create_solver", "solve_banded"} <= calls, name
    assert {"forced_smooth", "nlpsol"} <= _calls(OCP / "horizon_nlp.py")

    from wave_actuator_ocp.ocp.horizon import _solver
    from wave_actuator_ocp.ocp.horizon_window import _window_solver
    boat = Boat.paper()
    model, tank = consistent_model(boat), tuple(tank_vector(boat.tank))
    n, d, stroke = 3, 2, boat.tank.stroke
    hor = _solver(model, tank, stroke, n, d, 0.1, True, 5, 1e-6, 0)
    win, _ = _window_solver(model, tank, stroke, n, d, 0.1, (1, 3), 5, 1e-6)
    assert hor._stop_callback is not None and win._stop_callback is not None
    nf, nv = 7 * n * d, n * (3 + 2 * d)
    assert hor.size1_in("x0") == win.size1_in("x0") == nv
    # p = [U, forcing, z_t(0), z_t(T)] and [U at the points, forcing, z_t(0), two caps]
    assert hor.size1_in("p") == 1 + nf + 2 and win.size1_in("p") == d * n + nf + 1 + 2
    # rows: 2d per interval, n continuity/closing rows, then fixed start (horizon) or
    # z_t(T), fixed start and the caps (window)
    assert hor.size1_out("g") == 2 * d * n + n + 1
    assert win.size1_out("g") == 2 * d * n + (n - 1) + 1 + 1 + 2


def test_interval_at_a_held_speed_is_the_same_with_a_speed_per_point():
    """The window's interval (U at every collocation point) given one U everywhere is the
    horizon's (one U): same rows, end value and thrust, to rounding (the same expression
    graph evaluated: rtol 1e-12)."""
    from wave_actuator_ocp.ocp.horizon_nlp import interval_function
    boat = Boat.paper()
    model, tank = consistent_model(boat), tuple(tank_vector(boat.tank))
    d, h, u = 3, 0.05, 1.2
    one = interval_function(model, tank, d, h, False, "one")
    per = interval_function(model, tank, d, h, True, "per")
    rng = np.random.default_rng(4)
    z0, zc = 0.2, 0.2 + 0.01 * rng.standard_normal(d)
    wc, uk = rng.standard_normal(d), np.array([0.7, 0.1])
    fk = rng.standard_normal((7, d)) * np.array([[0.3, 1, 1, 0.1, 0.3, 1, 50.0]]).T
    a = one(z0, zc, wc, uk, fk, u)
    b = per(z0, zc, wc, uk, fk, np.full(d, u))
    for x, y in zip(a, b):
        np.testing.assert_allclose(np.asarray(x), np.asarray(y), rtol=1e-12, atol=1e-12)
    assert np.all(np.isfinite(np.asarray(a[0]))) and np.abs(np.asarray(a[0])).max() > 0


def test_fixed_openings_fix_only_the_openings():
    """variable_bounds: z_t in [0, stroke], |w| <= 50 m/s, openings in [0, 1] or fixed."""
    from wave_actuator_ocp.ocp.horizon_nlp import W_BOUND, interval_layout, variable_bounds
    n, d, stroke = 4, 3, 0.5
    lay = interval_layout(d)
    fo = np.column_stack([np.linspace(0, 1, n), np.linspace(1, 0, n)])
    lb, ub = (b.reshape(n, lay.size) for b in variable_bounds(n, d, stroke, fo))
    free_lb, free_ub = (b.reshape(n, lay.size) for b in variable_bounds(n, d, stroke))
    su, sw = lay.slice("u"), lay.slice("wc")
    assert np.array_equal(lb[:, su], ub[:, su]) and np.array_equal(lb[:, su], fo)
    assert np.all(free_lb[:, su] == 0.0) and np.all(free_ub[:, su] == 1.0)
    assert np.all(ub[:, lay.index("z0")] == stroke) and np.all(ub[:, sw] == W_BOUND)
    assert np.array_equal(lb[:, :su.start], free_lb[:, :su.start])
    assert lay.size == 3 + 2 * d
