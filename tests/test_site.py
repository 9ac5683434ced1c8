"""Site records (models.site) and the scatter diagram (models.scatter)."""
import gzip
import math

import numpy as np
import pytest
from scipy.special import gamma as gamma_fn

from wave_actuator_ocp.models.errors import InputError
from wave_actuator_ocp.models.scatter import scatter_diagram
from wave_actuator_ocp.models.site import (SHIPPED_RECORD, energy_period, period_ratio,
                                           read_ndbc_stdmet, read_occurrence_table, read_site)

HEADER = ("#YY  MM DD hh mm WDIR WSPD GST  WVHT   DPD   APD MWD   PRES  ATMP  WTMP  DEWP  VIS  TIDE\n"
          "#yr  mo dy hr mn degT m/s  m/s     m   sec   sec degT   hPa  degC  degC  degC  nmi    ft\n")


def _row(h="1.00", dpd="8.00", apd="6.00", hour=0, day=1):
    return (f"2012 01 {day:02d} {hour:02d} 50 316  4.8  6.0  {h} {dpd} {apd} 999 1008.1   6.8"
            "   8.1   6.8 99.0 99.00\n")


def test_the_shipped_buoy_year_reads_with_its_missing_records_counted():
    """NDBC 44005, 2012: 8347 hourly records, 29 without a wave height or period (99.00),
    in increasing time, one hour each; the heights and periods of a Gulf of Maine year."""
    r = read_ndbc_stdmet(SHIPPED_RECORD)
    assert r.hm0_m.size + r.missing == 8347 and r.missing == 29
    assert np.all(np.diff(r.time) > np.timedelta64(0, "s"))
    assert r.total_hours == pytest.approx(r.hm0_m.size * 1.0)
    assert 0.1 < r.hm0_m.min() and r.hm0_m.max() < 12.0
    assert 1.0 < r.te_s.min() and r.te_s.max() < 25.0
    assert 1e3 < r.mean_energy_flux_W_per_m < 3e4  # W/m: a moderate site
    # the average period read instead gives another T_e from the same year
    a = read_ndbc_stdmet(SHIPPED_RECORD, period="apd")
    assert a.hm0_m.size + a.missing == 8347 and "APD" in a.period_source


def test_period_ratios_are_the_closed_forms_of_the_pierson_moskowitz_spectrum():
    """gamma = 1: m_n ~ (5/4)^((n-4)/4) Gamma((4-n)/4) T_p^(4-n), so T_e / T_p =
    (5/4)^(-1/4) Gamma(5/4) = 0.8572 and T_z / T_p = ((5/4)^(-1/2) / sqrt(pi))^(1/2) =
    0.7104 (to the band's truncation, 1e-4); JONSWAP gamma = 3.3 gives the 0.90 of IEC TS
    62600-101."""
    assert period_ratio("te", 1.0) == pytest.approx(1.25**-0.25 * gamma_fn(1.25), rel=2e-4)
    assert period_ratio("tm02", 1.0) == pytest.approx(
        math.sqrt(1.25**-0.5 / math.sqrt(math.pi)), rel=2e-4)
    assert period_ratio("te", 3.3) == pytest.approx(0.90, abs=0.005)
    assert energy_period(8.0, "tp", 3.3) == pytest.approx(8.0 * period_ratio("te", 3.3))
    tz = 6.0
    assert energy_period(tz, "tm02", 1.0) == pytest.approx(
        tz * period_ratio("te", 1.0) / period_ratio("tm02", 1.0))


def test_missing_codes_and_a_gzipped_copy(tmp_path):
    text = HEADER + _row() + _row("99.00", hour=1) + _row(dpd="MM", hour=2) + _row(hour=3)
    plain, packed = tmp_path / "b.txt", tmp_path / "b.txt.gz"
    plain.write_text(text)
    packed.write_bytes(gzip.compress(text.encode()))
    a, b = read_ndbc_stdmet(plain), read_ndbc_stdmet(packed)
    assert a.hm0_m.size == 2 and a.missing == 2
    assert np.array_equal(a.te_s, b.te_s) and np.array_equal(a.time, b.time)
    # the missing DPD does not matter where the average period is read
    assert read_ndbc_stdmet(plain, period="apd").missing == 1
    # records two hours apart stand for two hours each
    sparse = tmp_path / "s.txt"
    sparse.write_text(HEADER + _row(hour=0) + _row(hour=2) + _row(hour=4))
    assert read_ndbc_stdmet(sparse).hours.tolist() == [2.0, 2.0, 2.0]


@pytest.mark.parametrize("text, field", [
    ("", "b.txt"),
    ("#YY MM DD hh mm WDIR\n2012 01 01 00 50 316\n", "b.txt line 1"),
    (HEADER + _row("x.xx"), "b.txt line 3 WVHT"),
    (HEADER + _row("45.0"), "b.txt line 3 WVHT"),
    (HEADER + _row().replace(" 316", ""), "b.txt line 3"),
    (HEADER + _row().replace("2012 01 01", "2012 02 31"), "b.txt line 3"),
    (HEADER + _row(hour=5) + _row(hour=4), "b.txt"),
    (HEADER + _row("99.00"), "b.txt"),
])
def test_a_bad_buoy_file_is_one_error_naming_the_line_and_field(tmp_path, text, field):
    f = tmp_path / "b.txt"
    f.write_text(text)
    with pytest.raises(InputError) as e:
        read_ndbc_stdmet(f)
    assert e.value.field == field


def test_bad_arguments_are_refused(tmp_path):
    with pytest.raises(InputError) as e:
        read_ndbc_stdmet(tmp_path / "none.txt")
    assert e.value.field == "record"
    with pytest.raises(InputError) as e:
        read_ndbc_stdmet(SHIPPED_RECORD, period="wpd")
    assert e.value.field == "period"
    with pytest.raises(InputError) as e:
        read_ndbc_stdmet(SHIPPED_RECORD, gamma=0.5)
    assert e.value.field == "gamma"
    with pytest.raises(InputError):
        read_ndbc_stdmet(tmp_path)  # a directory


def test_an_occurrence_table_in_hours_or_probabilities(tmp_path):
    f = tmp_path / "site.csv"
    f.write_text("hm0_m,tp_s,probability\n1.0,8.0,0.25\n2.0,10.0,0.75\n")
    r = read_site(f)
    assert r.time is None and r.total_hours == pytest.approx(8766.0)
    assert r.te_s.tolist() == pytest.approx([8.0 * period_ratio("te", 3.3),
                                             10.0 * period_ratio("te", 3.3)])
    g = tmp_path / "hours.csv"
    g.write_text("hm0_m,te_s,hours\n1.0,7.0,100\n")
    assert read_occurrence_table(g).te_s.tolist() == [7.0]
    bad = tmp_path / "bad.csv"
    bad.write_text("hm0_m,te_s,probability\n1.0,7.0,0.5\n")
    with pytest.raises(InputError) as e:
        read_occurrence_table(bad)
    assert e.value.field == "bad.csv probability"
    bad.write_text("hm0_m,period,hours\n1.0,7.0,5\n")
    with pytest.raises(InputError) as e:
        read_occurrence_table(bad)
    assert e.value.field == "bad.csv line 1"
    bad.write_text("hm0_m,te_s,hours\n1.0,-7.0,5\n")
    with pytest.raises(InputError) as e:
        read_occurrence_table(bad)
    assert e.value.field == "bad.csv line 2 te_s"
    for text, field in (("hm0_m,te_s,hours\n1.0,7.0,5,9\n", "bad.csv line 2"),  # a cell more
                        ("hm0_m,te_s,hours\n1.0,7.0\n", "bad.csv line 2"),  # a cell fewer
                        ("hm0_m,te_s,te_s,hours\n1,7,8,5\n", "bad.csv line 1"),  # twice
                        ("hm0_m,te_s,tp_s,hours\n1,7,8,5\n", "bad.csv line 1"),  # both periods
                        ("hm0_m,te_s,hours,probability\n1,7,5,1\n", "bad.csv line 1")):
        bad.write_text(text)
        with pytest.raises(InputError) as e:
            read_occurrence_table(bad)
        assert e.value.field == field, text


def test_the_scatter_diagram_keeps_every_hour_and_the_energy_flux():
    """The shipped year: probabilities sum to 1 over the counted rows, hours counted plus
    hours not counted are every record's hours, and the bins' mean energy flux is the
    record's (each bin's representative sea state keeps its records' energy flux)."""
    r = read_ndbc_stdmet(SHIPPED_RECORD)
    d = scatter_diagram(r)
    counted = [b for b in d.bins if b.counted]
    assert sum(b.probability for b in counted) == pytest.approx(1.0, abs=1e-12)
    assert d.hours_counted + d.hours_breaking + d.hours_out_of_range == \
        pytest.approx(d.hours_total)
    assert sum(b.records for b in d.bins) == r.hm0_m.size
    assert d.mean_energy_flux_W_per_m == pytest.approx(d.record_mean_energy_flux_W_per_m,
                                                       rel=1e-12)
    assert d.record_mean_energy_flux_W_per_m == pytest.approx(r.mean_energy_flux_W_per_m)
    assert d.hours_matrix().sum() == pytest.approx(d.hours_counted + d.hours_breaking)
    for b in d.bins:  # each representative lies in its bin
        assert b.hm0_lo_m <= b.hm0_m <= b.hm0_hi_m and b.te_lo_s <= b.te_s <= b.te_hi_s


def test_calms_breaking_and_out_of_range_are_counted_and_named(tmp_path):
    f = tmp_path / "site.csv"
    f.write_text("hm0_m,te_s,hours\n0.05,5.0,10\n1.0,6.0,30\n3.0,2.0,5\n1.2,30.0,7\n")
    r = read_occurrence_table(f)
    d = scatter_diagram(r, te_edges=[0, 2, 4, 6, 8, 10])
    status = {b.status: b for b in d.bins}
    assert status["calm"].hours == 10 and status["calm"].counted
    assert status["breaking"].hours == 5 and not status["breaking"].counted
    assert d.hours_out_of_range == 7.0  # T_e 30 s beyond the last edge
    assert d.hours_counted == 40.0
    assert status["calm"].probability == pytest.approx(0.25)
    assert status["sea"].probability == pytest.approx(0.75)
    assert status["breaking"].probability == 0.0
    with pytest.raises(InputError) as e:
        scatter_diagram(r, hm0_edges=[0.0, 1.0, 0.5])
    assert e.value.field == "hm0_edges"
    with pytest.raises(InputError) as e:
        scatter_diagram(r, te_edges=[1.0])
    assert e.value.field == "te_edges"
    with pytest.raises(InputError) as e:
        scatter_diagram(r, calm_hm0_m=-1)
    assert e.value.field == "calm_hm0_m"
