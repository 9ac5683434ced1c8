"""The value-of-prediction study's bookkeeping (studies/prediction.py): settings validated,
runs resumed and never mixed with another study's, like-for-like differences of the same
waves, the tables and the plot written. The simulations are faked here (the study's own
figures are measured by ``make prediction``)."""
import json
import math

import numpy as np
import pytest

from wave_actuator_ocp.models.errors import InputError
from wave_actuator_ocp.studies import prediction as pr

SMALL = dict(seeds=(7, 8), duration_s=60.0, tune_seeds=(101,), tune_duration_s=20.0,
             max_evals=2, laws=("paper-rule", "check-valve"))


@pytest.fixture
def fakes(monkeypatch):
    calls = {"tune": 0, "eval": 0, "nc": 0}
    speed = {"paper-rule": 0.10, "check-valve": 0.12}

    def tune(st, name):
        calls["tune"] += 1
        return {"law": name, "policy": name, "parameters": {}, "c_t_N_per_m": 5e6,
                "cruise_speed_m_s": speed[name]}

    def series(u, seed):
        rng = np.random.default_rng(seed)
        return u + 0.001 * rng.standard_normal(200)

    def evaluate(st, tuned, seed):
        calls["eval"] += 1
        u = speed[tuned["law"]] + 0.001 * seed
        return ({"mean_speed_m_s": u, "mean_speed_stderr_m_s": 0.001, "capture_width_m": 0.01,
                 "energy_audit_error_rel": 1e-10}, series(u, seed))

    def non_causal(st, tuned, seed):
        calls["nc"] += 1
        u = speed[tuned["law"]] + 0.001 * seed + 0.005
        return ({"mean_speed_m_s": u, "mean_speed_stderr_m_s": 0.001, "status": "optimal",
                 "capture_width_m": 0.01}, series(u, seed))
    monkeypatch.setattr(pr, "_tune", tune)
    monkeypatch.setattr(pr, "_evaluate", evaluate)
    monkeypatch.setattr(pr, "_non_causal", non_causal)
    return calls


def test_runs_resume_and_differences_are_like_for_like(fakes, tmp_path):
    st = pr.PredictionSettings(**SMALL)
    data = pr.run_prediction_study(tmp_path, st, progress=lambda s: None)
    assert fakes == {"tune": 2, "eval": 4, "nc": 2}
    laws = data["laws"]
    assert laws["check-valve"]["mean_speed_m_s"] == pytest.approx(0.12 + 0.0075)
    assert laws[pr.NON_CAUSAL]["mean_speed_m_s"] == pytest.approx(0.125 + 0.0075)
    # two realisations: the standard error of the mean of their means
    assert laws["check-valve"]["stderr_between_m_s"] == pytest.approx(
        np.std([0.127, 0.128], ddof=1) / math.sqrt(2))
    pair = next(p for p in data["paired"] if p["a"] == pr.NON_CAUSAL and p["b"] == "check-valve")
    # the same waves (the fakes' same noise per seed): the difference is the offset exactly
    assert pair["mean_difference_m_s"] == pytest.approx(0.005, abs=1e-12)
    for name in ("prediction.json", "prediction.md", "prediction.png"):
        assert (tmp_path / name).stat().st_size > 0
    assert "| non-causal |" in (tmp_path / "prediction.md").read_text()
    again = pr.run_prediction_study(tmp_path, st, progress=lambda s: None)
    assert fakes == {"tune": 2, "eval": 4, "nc": 2}  # nothing simulated again
    assert again["laws"] == json.loads(json.dumps(data["laws"]))


def test_a_folder_of_other_settings_is_refused(fakes, tmp_path):
    pr.run_prediction_study(tmp_path, pr.PredictionSettings(**SMALL), progress=lambda s: None)
    other = pr.PredictionSettings(**{**SMALL, "duration_s": 120.0})
    with pytest.raises(InputError, match="tune-paper-rule.json"):
        pr.run_prediction_study(tmp_path, other, progress=lambda s: None)


def test_series_of_other_spacings_are_compared_at_the_coarser_times():
    t_fine, t_coarse = np.linspace(0, 10, 201), np.linspace(0, 10, 101)
    m, _ = pr._paired(np.sin(t_fine) + 1.0, np.sin(t_coarse))
    assert m == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize("bad, field", [(dict(seeds=()), "seeds"),
                                        (dict(seeds=(7, 7)), "seeds"),
                                        (dict(tune_seeds=(7,)), "tune_seeds"),
                                        (dict(laws=("no-such-law",)), "laws"),
                                        (dict(hm0_m=-1.0), "hm0_m"),
                                        (dict(duration_s=float("nan")), "duration_s"),
                                        (dict(max_evals=0), "max_evals")])
def test_bad_settings_are_refused(bad, field):
    with pytest.raises(InputError, match=field):
        pr.PredictionSettings(**bad)
