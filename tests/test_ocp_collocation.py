"""Collocation coefficients and the bang-bang timing helpers (no NLP solves)."""
import numpy as np
import pytest

from wave_actuator_ocp.ocp import bangbang as bb
from wave_actuator_ocp.ocp.collocation import collocation


@pytest.mark.parametrize("scheme,exact", [("radau", lambda d: 2 * d - 2),
                                          ("legendre", lambda d: 2 * d - 1)])
@pytest.mark.parametrize("degree", [1, 2, 3, 4])
def test_quadrature_exactness(scheme, exact, degree):
    c = collocation(degree, scheme)
    assert c.B[0] == pytest.approx(0.0, abs=1e-12)
    for k in range(exact(degree) + 1):
        assert float(np.dot(c.B[1:], c.tau[1:] ** k)) == pytest.approx(1.0 / (k + 1), rel=1e-10)
    # one degree more is not exact: the test can fail
    k = exact(degree) + 1
    assert abs(float(np.dot(c.B[1:], c.tau[1:] ** k)) - 1.0 / (k + 1)) > 1e-6


@pytest.mark.parametrize("scheme", ["radau", "legendre"])
def test_differentiation_and_continuity(scheme):
    c = collocation(3, scheme)
    assert c.D.sum() == pytest.approx(1.0, abs=1e-12)
    # derivative of a cubic through the nodes is exact at the collocation points
    f = c.tau**3 - 2 * c.tau
    for j in range(1, 4):
        assert float(c.C[:, j] @ f) == pytest.approx(3 * c.tau[j] ** 2 - 2, abs=1e-10)
    assert float(c.D @ f) == pytest.approx(-1.0, abs=1e-10)


def test_valve_events_keep_open_time():
    n = 20
    u = np.zeros(n)
    u[5:10] = 1.0
    u[4], u[10] = 0.3, 0.2  # fractional neighbours add open time
    ev, s0 = bb.valve_events(u)
    assert s0 == 0 and [s for _, s in ev] == [1, 0]
    (o, _), (c, _) = ev
    assert c - o == pytest.approx((5 + 0.5) / n, abs=1e-12)


def test_valve_events_wrap_and_constant():
    u = np.ones(10)
    u[3:6] = 0.0
    ev, s0 = bb.valve_events(u)
    assert s0 == 1 and sorted(s for _, s in ev) == [0, 1]
    assert bb.valve_events(np.zeros(8)) == ([], 0)
    assert bb.valve_events(np.ones(8)) == ([], 1)


def test_stages_round_trip():
    u = np.zeros((40, 2))
    u[2:18, 1] = 1.0
    u[22:38, 0] = 1.0
    t = bb.timing_from_relaxed(u)
    stages, durs = bb.stages_from_timing(t, 40)
    assert durs.sum() == pytest.approx(1.0)
    assert [s[1] for s in stages] == [(0.0, 0.0), (0.0, 1.0), (0.0, 0.0), (1.0, 0.0), (0.0, 0.0)]
    back = bb.timing_from_stages(stages, durs)
    for a, b in zip(back.events, t.events):
        assert [x for x, _ in a] == pytest.approx([x for x, _ in b])


BOTH, OUT, IN, SHUT = (1.0, 1.0), (1.0, 0.0), (0.0, 1.0), (0.0, 0.0)


def _timing(seq):
    stages, durs = bb.stages_from_sequence(seq, 100)
    return bb.timing_from_stages(stages, durs)


def test_vanished_interior_stage_is_removed_and_neighbours_merge():
    seq = [(BOTH, 0.2), (IN, 0.3), (SHUT, 1e-5), (IN, 0.2), (OUT, 0.3)]
    stages, durs = bb.stages_from_sequence(seq, 100)
    out = bb.without_vanished_stages(stages, durs, 1e-3)
    assert [u for u, _ in out] == [BOTH, IN, OUT]
    assert [d for _, d in out] == pytest.approx([0.2, 0.5, 0.3], abs=1e-5)
    assert bb.without_vanished_stages(stages, durs, 1e-6) is None  # nothing that short


def test_vanished_end_stage_lets_a_switch_cross_zero():
    """The last stage vanishing means the switch into it passed tau = 1: the sequence then
    starts with a zero-length copy of the new last stage, the timing unchanged but for the
    vanished stage, and that switch can move on past tau = 0."""
    seq = [(BOTH, 0.2), (IN, 0.35), (OUT, 0.45 - 1e-6), (BOTH, 1e-6)]
    stages, durs = bb.stages_from_sequence(seq, 100)
    out = bb.without_vanished_stages(stages, durs, 1e-4)
    assert [u for u, _ in out] == [OUT, BOTH, IN, OUT]
    assert out[0][1] == 0.0 and sum(d for _, d in out) == pytest.approx(1.0)
    before, after = _timing(seq), _timing(out)
    for tau in np.linspace(0.01, 0.99, 50):
        assert before.state_at(tau) == after.state_at(tau)
    # and the mirror case: the first stage vanishing appends a copy of the new first one
    seq = [(BOTH, 1e-6), (IN, 0.35), (OUT, 0.45), (BOTH, 0.2 - 1e-6)]
    stages, durs = bb.stages_from_sequence(seq, 100)
    out = bb.without_vanished_stages(stages, durs, 1e-4)
    assert [u for u, _ in out] == [IN, OUT, BOTH, IN]
    assert out[-1][1] == 0.0
