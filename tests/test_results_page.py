"""The main job's results fragment (``results/results.md``, studies/results_page.py) is made
from its rows: fake rows in, the tables, the date, the machine and the command out, written
atomically, with only the figures that exist. The main job itself is not run here."""
from __future__ import annotations

import csv
import math
import re

from wave_actuator_ocp.studies.results_page import (PAGE, machine_facts, results_page,
                                                    write_results_page)

ROWS = [{"key": "case1", "label": "Case 1", "status": "optimal", "verified": True,
         "cruise_speed_m_s": 0.34113, "baseline_speed_m_s": 0.26851,
         "upper_bound_branch_speed_m_s": 0.34201, "branch_gap_pct": 0.258, "c_t_N_m": 0.0},
        {"key": "case2", "label": "Case 2", "status": "unverified", "verified": False,
         "cruise_speed_m_s": math.nan, "baseline_speed_m_s": 0.1511}]
PAPER_ROWS = [{"key": "case1", "label": "Case 1", "status": "optimal", "verified": True,
               "cruise_speed_m_s": 1.23, "baseline_speed_m_s": 0.0025}]
FACTS = {"cores": "2", "platform": "Linux x86_64", "python": "3.11.9", "casadi": "3.7.2",
         "numpy": "2.3.5"}
COMMAND = "python -m wave_actuator_ocp.studies.main_job --out results --workers 2"


def _table_rows(text: str, first_cell: str) -> list[list[str]]:
    return [[c.strip() for c in line.strip("|").split("|")] for line in text.splitlines()
            if line.startswith(f"| {first_cell} ")]


def test_the_page_holds_the_rows_the_date_the_machine_and_the_command() -> None:
    hydro = [{"case": 1, "hydrodynamics": "bem", "status": "optimal", "rao": 0.3712,
              "plate_force_N": 4830.0, "cruise_speed": 0.34113, "rule_speed": 0.26851,
              "timing": {"outlet": (0.4, 167.2), "inlet": (181.0, 350.0)}}]
    ablation = {2: [{"configuration": "columns", "c_t_mode": "optimised", "status": "optimal",
                     "cruise_speed_m_s": "0.6905", "periodic_speed_m_s": "0.6905",
                     "c_t_N_m": "7.0e6"}]}
    text = results_page(ROWS, PAPER_ROWS, command=COMMAND, facts=FACTS,
                        date="2026-12-20 17:00 UTC", hydro=hydro, ablation=ablation,
                        table7=[{"case": "2", "cruise_speed_paper_m_s": "6.098",
                                 "cruise_speed_model_m_s": "6.0981",
                                 "cruise_speed_error_pct": "0.01", "eta_paper_pct": "67.9",
                                 "eta_model_pct": "70.1"}],
                        figures=[("ablation, Case 2", "ablation/case2/ablation.png")],
                        timings={"optimisation study": 12.34})
    assert text.startswith("## Measured by the main job")
    assert "2026-12-20 17:00 UTC" in text and f"`{COMMAND}`" in text
    assert "on 2 cores (Linux x86_64), Python 3.11.9, casadi 3.7.2, numpy 2.3.5" in text
    assert "optimisation study 12.3 s" in text
    # the headline rows, the figures rounded to 4 decimals (m/s); a NaN is an empty cell
    case1, case1_paper = _table_rows(text, "Case 1")
    assert case1 == ["Case 1", "optimal", "yes", "0.3411", "0.2685", "0.3420", "0.26", "0"]
    assert case1_paper[:5] == ["Case 1", "optimal", "yes", "1.2300", "0.0025"]
    assert _table_rows(text, "Case 2")[0][:4] == ["Case 2", "unverified", "no", ""]
    assert _table_rows(text, "1")[0] == ["1", "bem", "optimal", "0.371", "4.83", "0.3411",
                                         "0.2685", "0–167°", "181–350°"]
    assert "### Ablation of the hydraulic effects, Case 2" in text
    assert _table_rows(text, "columns")[0] == ["columns", "optimised", "optimal", "0.6905",
                                               "0.6905", "7e+06"]
    assert _table_rows(text, "2")[0][:4] == ["2", "6.098", "6.098", "+0.0"]
    assert "![ablation, Case 2](ablation/case2/ablation.png)" in text
    # every table row has as many cells as its header (a stray "|" would break one)
    for block in re.findall(r"(?:^\|.*\n)+", text + "\n", re.M):
        widths = {line.count("|") - line.count("\\|") for line in block.splitlines()}
        assert len(widths) == 1, block


def test_write_results_page_reads_what_the_run_left_and_writes_atomically(tmp_path) -> None:
    case3 = tmp_path / "ablation" / "case3"
    case3.mkdir(parents=True)
    with (case3 / "ablation.csv").open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["configuration", "c_t_mode", "status", "cruise_speed_m_s",
                    "periodic_speed_m_s", "c_t_N_m"])
        w.writerow(["quasi-steady", "0", "optimal", "0.3889", "0.3889", "0"])
    (case3 / "ablation.png").write_bytes(b"png")
    path = write_results_page(tmp_path, ROWS, PAPER_ROWS, command=COMMAND,
                              ablation_cases=(1, 3))
    assert path == tmp_path / PAGE
    text = path.read_text("utf-8")
    assert "### Ablation of the hydraulic effects, Case 3" in text and "Case 1\n" not in text
    assert _table_rows(text, "quasi-steady")[0][:4] == ["quasi-steady", "0", "optimal",
                                                        "0.3889"]
    # only the figures that were drawn; no reproduction table without reproduce/table7.csv
    assert re.findall(r"!\[[^\]]*\]\(([^)]+)\)", text) == ["ablation/case3/ablation.png"]
    assert "Table 7" not in text
    assert re.search(r"Measured \d{4}-\d\d-\d\d \d\d:\d\d UTC", text)
    assert f"Python {machine_facts()['python']}" in text
    leftovers = [p.name for p in tmp_path.iterdir() if p.name not in (PAGE, "ablation")]
    assert leftovers == []
