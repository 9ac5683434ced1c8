"""The compiled superposition of a sea's components (simulation/sea_kernel.py) and the
vectorised segment lookup of the event-driven simulators (simulation/consistent.py)."""
from __future__ import annotations

import numpy as np
import pytest

from wave_actuator_ocp.simulation import sea_kernel
from wave_actuator_ocp.simulation.sea_kernel import MAX_INCREMENT, SeaPoint

needs_kernel = pytest.mark.skipif(not SeaPoint.available(), reason="no C compiler")


def _components(n: int, seed: int = 3):
    rng = np.random.default_rng(seed)
    w = np.sort(rng.uniform(0.3, 5.0, n))
    kc = w**2 / 9.81 * rng.uniform(-1.0, 1.0, n)
    phi = rng.uniform(0.0, 2.0 * np.pi, n)
    sine, cosine = rng.normal(size=(3, 7, n)), rng.normal(size=(3, 7, n))
    return w, kc, phi, sine, cosine


def _numpy_sum(w, kc, phi, sine, cosine, t, x, u, scale):
    th = w * t - kc * x + phi
    blocks = sine @ np.sin(th) + cosine @ np.cos(th)  # (3, 7)
    return scale * (blocks[0] + u * (blocks[1] + u * blocks[2]))


@needs_kernel
def test_the_kernel_equals_the_direct_sum_along_a_path_and_after_jumps():
    """Points along a path (rotation from the base), jumps back and forth in time (new
    bases) and a far time (phases of ~1e4 rad): the kernel equals the direct numpy sum to
    rounding, relative to the sum of the magnitudes (the rounding's scale)."""
    w, kc, phi, sine, cosine = _components(751)
    k = SeaPoint(w, kc, phi, sine, cosine)
    rng = np.random.default_rng(1)
    ts = list(np.arange(100.0, 104.0, 0.013)) + list(rng.uniform(0.0, 2000.0, 200))
    worst = 0.0
    for t in ts:
        x, u, scale = 0.14 * t + 0.01 * rng.normal(), 0.14 + 0.01 * rng.normal(), 0.7
        got = k(t, x, u, scale)
        ref = _numpy_sum(w, kc, phi, sine, cosine, t, x, u, scale)
        size = scale * np.array([1, u, u * u]) @ (np.abs(sine) + np.abs(cosine)).sum(axis=2)
        worst = max(worst, float(np.max(np.abs(got - ref) / size)))
    # rounding of the phases omega t (~1e4 rad): about 1e-16 * 1e4 relative to the sum
    assert worst < 1e-11
    assert 0 < k.rebases < len(ts)


@needs_kernel
def test_a_point_within_the_increment_reuses_the_base_and_one_beyond_makes_a_new_one():
    w, kc, phi, sine, cosine = _components(50)
    k = SeaPoint(w, kc, phi, sine, cosine)
    k(10.0, 1.0)
    assert k.rebases == 1
    dt = 0.9 * MAX_INCREMENT / np.max(w)
    k(10.0 + dt, 1.0)
    assert k.rebases == 1
    k(10.0 + 1.2 * MAX_INCREMENT / np.max(w), 1.0)
    assert k.rebases == 2
    k(10.0, 1.0 + 1.2 * MAX_INCREMENT / np.max(np.abs(kc)))  # a move in x alone
    assert k.rebases == 3


@needs_kernel
def test_weights_of_the_wrong_shape_are_refused():
    w, kc, phi, sine, cosine = _components(20)
    with pytest.raises(ValueError, match="shape"):
        SeaPoint(w, kc, phi, sine[:, :, :10], cosine)
    too_many = np.zeros((3, sea_kernel.R_MAX, 20))
    with pytest.raises(ValueError, match="P M <="):
        SeaPoint(w, kc, phi, too_many, too_many)


@needs_kernel
def test_the_whole_tank_forcing_is_the_same_with_and_without_the_kernel():
    """The irregular whole-tank simulator's forcing at one point (t, x, U) through the
    kernel and through its numpy sum (the path where nothing compiles), ramp included."""
    from wave_actuator_ocp.models import Boat
    from wave_actuator_ocp.models.spectra import SpectralSea
    from wave_actuator_ocp.simulation.irregular_tank import _PointForcing
    boat = Boat().with_tank(stiffness=5.0e6)
    sea = SpectralSea("jonswap", 1.0, 4.0, gamma=3.3, seed=7, duration_s=300.0)
    f = _PointForcing(boat, sea, 20.0)
    f.refresh(0.0, 0.13)
    pts = [(t, 0.13 * t, 0.13 + 0.001 * np.sin(t)) for t in np.arange(0.0, 300.0, 0.37)]
    with_kernel = np.array([f.point(*p) for p in pts])
    assert f._kernel is not None
    f._kernel = None
    direct = np.array([f.point(*p) for p in pts])
    scale = np.max(np.abs(direct), axis=0)
    assert np.max(np.abs(with_kernel - direct) / scale) < 1e-11


def test_the_segment_lookup_equals_the_last_listed_segment_holding_each_time():
    """Segments in time order (with zero-length ones and shared ends) take the vectorised
    lookup; any other order the loop; both give the last listed segment holding each time."""
    from wave_actuator_ocp.simulation.consistent import _Integrator, _Segment

    class Segs(_Integrator):
        def __init__(self, segments):  # only the lookup is used
            self.segments = segments

    def loop(segments, t):
        out = np.full(t.shape, -1)
        for k, s in enumerate(segments):
            out[(t >= s.t0) & (t <= s.t1)] = k
        return out

    edges = [0.0, 0.5, 0.5, 1.25, 2.0, 2.0, 2.0, 3.0]
    ordered = [_Segment(a, b, (1.0, 0.0), 0.0) for a, b in zip(edges[:-1], edges[1:])]
    t = np.concatenate([np.linspace(-1.0, 4.0, 101), np.array(edges)])
    assert np.array_equal(Segs(ordered).segment_at(t), loop(ordered, t))
    shuffled = [ordered[i] for i in (3, 0, 5, 1, 6, 2, 4)]
    assert np.array_equal(Segs(shuffled).segment_at(t), loop(shuffled, t))
    assert np.array_equal(Segs([]).segment_at(t), np.full(t.shape, -1))


@needs_kernel
def test_a_damaged_cached_library_is_built_again(tmp_path):
    """A truncated or zero-filled library in the cache (loading one crashes the process) does
    not match the digest written beside it: it is built again. Run in fresh processes with
    their own cache, as a new session would."""
    import os
    import subprocess
    import sys
    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path)}
    env.pop("WAVE_OCP_NO_JIT", None)
    probe = ("from wave_actuator_ocp.simulation.sea_kernel import SeaPoint; "
             "import numpy as np; k = SeaPoint(np.ones(3), np.zeros(3), np.zeros(3), "
             "np.ones((1, 1, 3)), np.zeros((1, 1, 3))); print(float(k(0.0, 0.0)[0]))")

    def run() -> float:
        out = subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True,
                             text=True, timeout=120)
        assert out.returncode == 0, out.stderr[-500:]
        return float(out.stdout.strip())

    assert run() == pytest.approx(0.0, abs=1e-12)  # sin(0) weighted
    jit = tmp_path / "wave-actuator-ocp" / "jit"
    libs = list(jit.glob("sea_point_*.so"))
    tag = libs[0].with_name(libs[0].name + ".sha256")
    assert len(libs) == 1 and tag.is_file()
    good = libs[0].read_bytes()
    for damaged in (good[:3000], good[: len(good) // 2] + bytes(len(good) - len(good) // 2)):
        libs[0].write_bytes(damaged)
        assert run() == pytest.approx(0.0, abs=1e-12)
        import hashlib
        assert tag.read_text().strip() == hashlib.sha256(libs[0].read_bytes()).hexdigest()
        assert libs[0].read_bytes() != damaged
