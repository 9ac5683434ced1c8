"""Irregular seas and the frequencies a BEM hull resolves: the components a hull database
does not resolve at the start speed are cut when they carry at most ``max_unresolved_energy``
of the sea's m0 (reported), the sea is refused when they carry more, and the paper's
constants (no database) are unaffected."""
import json
import math

import numpy as np
import pytest
from scipy.integrate import quad

from wave_actuator_ocp.cli import main
from wave_actuator_ocp.models import InputError
from wave_actuator_ocp.models.hull import (DEFAULT_MAX_UNRESOLVED_ENERGY, hull_for,
                                           resolve_irregular, resolved_omega_max,
                                           resolved_range_report, resolved_speed_max)
from wave_actuator_ocp.models.spectra import SpectralSea, spectral_shape
from wave_actuator_ocp.simulation.irregular_io import read_sea_csv

G = 9.81
U0 = 0.5  #: the irregular simulator's start speed, m/s
#: JONSWAP H_m0 1 m, T_p 4 s (the README's sea) on 400 bins (df = 1.5625e-3 Hz): a record of
#: 20 s after a 5 s ramp keeps each run well under a second
SEA = ["--spectrum", "jonswap", "--hs", "1.0", "--tp", "4.0", "--seed", "7", "--components",
       "400"]
SHORT = ["--duration", "20", "--ramp", "5", "--pilot", "0", "--policy", "check-valve"]


def _run(tmp_path, capsys, *argv):
    out = tmp_path / "D"
    code = main(["simulate", *argv, "--out", str(out)])
    cap = capsys.readouterr()
    return code, out, cap.out, cap.err.strip().splitlines()


def _head_sea_cut_frequency(w_max: float, speed: float) -> float:
    """f (Hz) of the head-sea component met at omega_e = omega + omega^2 U / g = w_max."""
    w = (math.sqrt(1.0 + 4.0 * speed * w_max / G) - 1.0) * G / (2.0 * speed)
    return w / (2.0 * math.pi)


def test_jonswap_above_the_default_hulls_range_is_cut_by_the_spectrums_tail(tmp_path, capsys):
    """The fraction reported is the spectrum's m0 above the frequency met at the database's
    omega_max at 0.5 m/s: the integral of S(f) over the bins' span above f_c, / m0. Its
    midpoint sum differs from the integral by the bin at f_c falling on one side (at most
    S(f_c) df of energy) and O(df^2) elsewhere: tolerance S(f_c) df / m0."""
    code, out, stdout, err = _run(tmp_path, capsys, *SEA, *SHORT)
    assert code == 0, err
    s = json.loads((out / "summary.json").read_text())
    hull = hull_for("bem", "pressure")  # the default boat's (the command line's) hull
    w_max = resolved_omega_max(hull)
    sea = SpectralSea("jonswap", 1.0, 4.0, seed=7, duration_s=20.0, components_n=400)
    d = sea.discretisation
    f_c = _head_sea_cut_frequency(w_max, U0)
    lo, hi = d.frequency_hz[0] - 0.5 * d.df_hz, d.frequency_hz[-1] + 0.5 * d.df_hz

    def shape(f):
        return float(spectral_shape(f, 4.0, sea.gamma))
    m0 = quad(shape, lo, hi, points=[0.25], limit=400)[0]
    tail = quad(shape, f_c, hi, limit=400)[0] / m0
    frac = s["energy_fraction_cut"]
    assert 0.0 < frac <= DEFAULT_MAX_UNRESOLVED_ENERGY
    assert abs(frac - tail) <= shape(f_c) * d.df_hz / m0
    assert s["resolved_range"]["cut_at_speed_m_s"] == pytest.approx(U0, rel=1e-12)
    assert s["resolved_range"]["omega_max_rad_s"] == pytest.approx(w_max, rel=1e-12)
    # a one-line note on stdout says what went
    notes = [ln for ln in stdout.splitlines() if ln.startswith("note: cut")]
    assert len(notes) == 1 and f"{100 * frac:.3g} %" in notes[0]
    # sea.csv holds the kept components, the same realisation's (phases, amplitudes: not
    # rescaled), every one met resolved at the start speed
    kept = read_sea_csv(out / "sea.csv").components
    full = sea.components
    n_cut = s["resolved_range"]["components_cut"]
    assert kept.size == full.size - n_cut and n_cut > 0
    assert np.array_equal(kept.phase_rad, full.phase_rad[:kept.size])
    assert np.array_equal(kept.amplitude_m, full.amplitude_m[:kept.size])
    assert np.all(kept.resolved(w_max, U0))
    assert not np.any(full.resolved(w_max, U0)[kept.size:])
    # the sea-state figures stay the spectrum's: H_m0 = 4 sqrt(m0) of every bin
    assert s["sea_state"]["hm0_spectral_m"] == pytest.approx(1.0, rel=1e-12)
    same = dict(rel=1e-12)  # the same figure written in two places (JSON round trip)
    assert s["sea_state"]["energy_fraction_cut"] == pytest.approx(frac, **same)
    # the policy file says it too, and is read back as a --policy-file
    pol = json.loads((out / "policy.json").read_text())
    assert pol["energy_fraction_cut"] == pytest.approx(frac, **same)
    assert pol["left_resolved_range"] is False
    code, _, _, err = _run(tmp_path / "again", capsys, *SEA, "--duration", "20", "--ramp",
                           "5", "--pilot", "0", "--policy-file", str(out / "policy.json"))
    assert code == 0, err


def test_more_energy_outside_than_allowed_is_refused_in_one_line(tmp_path, capsys):
    """T_p = 3 s: 3.8 % of m0 is met above the default hull's range at 0.5 m/s, more than the
    default 2 %; the README's sea (0.4 %) with the option at 0.001."""
    short = ["--spectrum", "jonswap", "--hs", "0.5", "--tp", "3.0", "--components", "200"]
    for argv in ([*short, *SHORT], [*SEA, *SHORT, "--max-unresolved-energy", "0.001"]):
        code, out, _, err = _run(tmp_path, capsys, *argv)
        assert code == 2 and len(err) == 1, err
        assert err[0].startswith("wave-ocp: error: sea: ") and "--max-unresolved-energy" in err[0]
        w_max = resolved_omega_max(hull_for("bem", "pressure"))
        assert f"{w_max:.4g} rad/s" in err[0] and "% of m0 outside" in err[0]
        assert not out.exists()  # refused before anything is written


def test_option_zero_refuses_any_energy_outside_and_accepts_a_resolved_sea(tmp_path, capsys):
    code, out, _, err = _run(tmp_path, capsys, *SEA, *SHORT, "--max-unresolved-energy", "0")
    assert code == 2 and len(err) == 1 and err[0].startswith("wave-ocp: error: sea: ")
    # T_p = 8 s: the band's top (3 / T_p) is met at 2.6 rad/s at 0.5 m/s, nothing to cut
    code, out, stdout, err = _run(tmp_path, capsys, "--spectrum", "jonswap", "--hs", "1.0",
                                  "--tp", "8.0", "--components", "100", *SHORT,
                                  "--max-unresolved-energy", "0")
    assert code == 0, err
    s = json.loads((out / "summary.json").read_text())
    assert s["resolved_range"]["components_cut"] == 0 and "note: cut" not in stdout
    assert s["energy_fraction_cut"] < 1e-300  # nothing cut: an empty sum


@pytest.mark.parametrize("value", ["1", "-0.1", "x", "nan"])
def test_option_out_of_range_is_one_line(value, tmp_path, capsys):
    code, out, _, err = _run(tmp_path, capsys, *SEA, *SHORT, "--max-unresolved-energy", value)
    assert code == 2 and len(err) == 1
    assert err[0].startswith("wave-ocp: error: max-unresolved-energy: must be")
    assert not out.exists()


def test_paper_hull_is_unaffected(tmp_path, capsys):
    """No database, no limit: the T_p = 3 s sea runs with the option at 0, whole."""
    code, out, stdout, err = _run(tmp_path, capsys, "--spectrum", "jonswap", "--hs", "0.5",
                                  "--tp", "3.0", "--components", "200", *SHORT,
                                  "--hydrodynamics", "paper", "--plate-force", "hull",
                                  "--max-unresolved-energy", "0")
    assert code == 0, err
    s = json.loads((out / "summary.json").read_text())
    assert not {"energy_fraction_cut", "left_resolved_range", "resolved_range"} & set(s)
    assert "note:" not in stdout
    full = SpectralSea("jonswap", 0.5, 3.0, seed=0, duration_s=20.0, components_n=200)
    kept = read_sea_csv(out / "sea.csv").components
    assert np.array_equal(kept.frequency_hz, full.components.frequency_hz)
    sea, cut = resolve_irregular(hull_for("paper", "hull"), full, U0, 0.0)
    assert sea is full and cut is None


def test_summary_says_when_the_mean_speed_left_the_resolved_range():
    """Cut at 0.5 m/s, the kept components are met resolved up to resolved_speed_max (just
    above 0.5 m/s): a mean speed above it is ``left_resolved_range`` with the energy met
    unresolved there; below it is not."""
    hull = hull_for("bem", "pressure", "default")
    sea0 = SpectralSea("jonswap", 1.0, 4.0, seed=7, duration_s=20.0, components_n=400)
    sea, cut = resolve_irregular(hull, sea0, U0)
    u_res = resolved_speed_max(hull, sea)
    assert U0 <= u_res < 1.0
    slow = resolved_range_report(hull, sea, cut, 0.3)
    assert slow["left_resolved_range"] is False
    assert slow["resolved_speed_max_m_s"] == pytest.approx(u_res, rel=1e-12)
    assert slow["resolved_range"]["energy_fraction_unresolved_at_mean_speed"] < 1e-300
    fast = resolved_range_report(hull, sea, cut, 1.0)
    assert fast["left_resolved_range"] is True
    # the kept energy met above omega_max at 1 m/s: the spectrum's between the cut
    # frequencies at 1 and at 0.5 m/s, as a fraction of the kept m0 (the same bins: the sums
    # of the same terms, rounding only)
    d = sea0.discretisation
    f1, f05 = (_head_sea_cut_frequency(cut.omega_max_rad_s, u) for u in (1.0, U0))
    band = (d.frequency_hz > f1) & (d.frequency_hz <= f05)
    expect = float(d.density[band].sum() / d.density[sea.kept].sum())
    assert fast["resolved_range"]["energy_fraction_unresolved_at_mean_speed"] == \
        pytest.approx(expect, rel=1e-12)
    assert fast["energy_fraction_cut"] == pytest.approx(cut.energy_fraction_cut, rel=1e-12)


def test_a_cut_spectrum_is_the_same_realisation_and_recuts_idempotently():
    hull = hull_for("bem", "pressure", "box")
    sea0 = SpectralSea.from_energy_period("jonswap", 1.77, 3.33, seed=2, duration_s=60.0)
    sea, cut = resolve_irregular(hull, sea0, U0)
    again, cut2 = resolve_irregular(hull, sea, U0)
    assert again == sea  # the same cut (omega_max, speed): the same sea
    assert cut2.energy_fraction_cut == pytest.approx(cut.energy_fraction_cut, rel=1e-12)
    # the fraction is of the spectrum's m0 (the bins' a_i^2 / 2), the kept amplitudes its own
    a0 = sea0.components.amplitude_m  # two sums of the same terms: rounding only
    assert cut.energy_fraction_cut == pytest.approx(
        1.0 - float(np.sum(sea.components.amplitude_m**2) / np.sum(a0**2)), abs=1e-12)
    # a spectrum still: the record and the sea-state figures are the spectrum's
    assert sea.duration_s == sea0.duration_s
    assert sea.te_s == pytest.approx(sea0.te_s, rel=1e-12)
    with pytest.raises(InputError, match="max_unresolved_energy"):
        resolve_irregular(hull, sea0, U0, 1.0)


def test_spectral_study_carries_the_option_in_its_fingerprint_and_rows(tmp_path):
    from wave_actuator_ocp.studies.spectral import run_spectral_sweep
    from wave_actuator_ocp.studies.spectral_study import parse_spectral_study, spectral_study
    base = dict(seeds=[0], duration_s=20.0, ramp_s=5.0, pilot_s=0.0, components=200)
    a = spectral_study("jonswap", [1.0], [4.0], "tp", **base)
    b = spectral_study("jonswap", [1.0], [4.0], "tp", max_unresolved_energy=0.01, **base)
    assert a.max_unresolved_energy == DEFAULT_MAX_UNRESOLVED_ENERGY
    assert a.fingerprint() != b.fingerprint()  # a resumed study does not mix them
    doc = {"sea": {"spectrum": "jonswap", "hm0_m": [1.0], "tp_s": [4.0],
                   "max_unresolved_energy": 0.01, **base}}
    assert parse_spectral_study(doc).fingerprint() == b.fingerprint()
    for bad in (1.0, -0.5, "0.1", True):
        doc["sea"]["max_unresolved_energy"] = bad
        with pytest.raises(InputError, match=r"^sea\.max_unresolved_energy"):
            parse_spectral_study(doc)
    run_spectral_sweep(b, tmp_path / "S", progress=False)
    row = json.loads(next((tmp_path / "S").glob("Hs*/row.json")).read_text())
    assert row["status"] == "simulated" and 0.0 < row["energy_fraction_cut"] <= 0.01
    assert row["left_resolved_range"] is False
    header = (tmp_path / "S" / "matrix.csv").read_text().splitlines()[0].split(",")
    assert "energy_fraction_cut" in header
    # above the study's option the sea state is an error row naming it, not a crash
    c = spectral_study("jonswap", [1.0], [4.0], "tp", max_unresolved_energy=0.001, **base)
    run_spectral_sweep(c, tmp_path / "T", progress=False)
    row = json.loads(next((tmp_path / "T").glob("Hs*/row.json")).read_text())
    assert row["status"] == "error" and "max-unresolved-energy" in row["message"]
