"""Transcription checks of the paper's Tables 3-7 (models/paper_cases.py), no simulation."""
from __future__ import annotations

import numpy as np
import pytest

from wave_actuator_ocp.models.paper_cases import PAPER_CASES
from wave_actuator_ocp.studies.reproduce_data import published_consistency


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_table7_cruise_speed_is_mean_of_printed_columns(n):
    """Table 7's cruise speed = mean of the printed Mean V_drag columns, to its 3 decimals."""
    c = PAPER_CASES[n]
    mean = np.mean([col.mean_V_drag_m_s for col in c.columns])
    assert abs(mean - c.cruise_speed_m_s) <= 5e-4


def test_case1_lumped_column_counts_once():
    """Case 1: counting the lumped 12-15 column once (4.3123) fits Table 7's 4.312; four
    times gives 4.3131, which does not round to it."""
    c = PAPER_CASES[1]
    per_cycle = np.mean([col.mean_V_drag_m_s for _, col in c.per_cycle()])
    assert round(per_cycle, 3) != c.cruise_speed_m_s
    assert len(c.per_cycle()) == c.counted_cycles == 15


@pytest.mark.parametrize("n", [3, 4])
def test_eta_is_ratio_of_sums_where_consistent(n):
    """eta = sum P_c / sum P holds for Cases 3 and 4 (to the table's 0.1 %)."""
    chk = published_consistency()[n]
    assert abs(chk["eta_sum_columns_pct"] - PAPER_CASES[n].efficiency_pct) < 0.05


@pytest.mark.parametrize("n", [1, 2])
def test_eta_of_cases_1_2_is_not_the_ratio_of_sums(n):
    """Cases 1 and 2 print an eta that no column-sum reading gives (>= 0.5 pts away)."""
    chk = published_consistency()[n]
    eta = PAPER_CASES[n].efficiency_pct
    assert min(abs(chk["eta_sum_columns_pct"] - eta),
               abs(chk["eta_sum_per_cycle_pct"] - eta)) > 0.5


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_cycle_counts_and_spot_values(n):
    """N = 15/11/6/8 cycles; first-cycle values as printed (spot check of the transcription)."""
    first = {1: (9621.81, 83259.0, 4.282), 2: (22925.9, 79094.3, 6.127),
             3: (2923.52, 16700.1, 4.787), 4: (4542.35, 27125.891, 5.428)}[n]
    c = PAPER_CASES[n]
    assert len(c.per_cycle()) == c.counted_cycles == {1: 15, 2: 11, 3: 6, 4: 8}[n]
    col = c.columns[0]
    assert (col.Pc_W, col.P_W, col.mean_V_drag_m_s) == first
