"""The sweep's progress line of a row (studies.sweep._detail): what the boat reaches is
printed only when it is known."""
import math

from wave_actuator_ocp.studies.sweep import _detail


def test_the_progress_detail_prints_no_nan():
    assert _detail({"cruise_speed_m_s": 0.25}) == "U=0.25 m/s"
    unverified = _detail({"cruise_speed_m_s": math.nan, "periodic_speed_m_s": 0.2,
                          "reached_speed_m_s": math.nan})
    assert unverified == "periodic U=0.2 m/s" and "nan" not in unverified
    assert _detail({"periodic_speed_m_s": 0.2, "reached_speed_m_s": 0.05}) == \
        "periodic U=0.2 m/s, reached from rest 0.05 m/s"
    assert _detail({"status": "timeout"}) == ""
