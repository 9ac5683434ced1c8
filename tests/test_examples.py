"""The three scripts in examples/ run (small, non-interactive: the Agg backend of conftest),
as ``__main__`` in this process, and produce their files."""
from __future__ import annotations

import runpy
import sys
from pathlib import Path

import matplotlib.pyplot as plt
import pytest

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def _run(script: str, *args: str) -> None:
    old = sys.argv
    sys.argv = [str(EXAMPLES / script), *args]
    try:
        runpy.run_path(str(EXAMPLES / script), run_name="__main__")
    finally:
        sys.argv = old
        plt.close("all")


def test_solve_then_resimulate(tmp_path, capsys) -> None:
    out = tmp_path / "case2"
    _run("solve_one_sea_state.py", str(out))
    for f in ("schedule.csv", "schedule.json", "solution.csv", "schedule_figure.png"):
        assert (out / f).is_file(), f
    _run("resimulate_schedule.py", str(out), str(tmp_path / "sim"))
    assert (tmp_path / "sim" / "resimulated.png").is_file()
    text = capsys.readouterr().out
    assert "Verification(consistent, passed" in text and "predicted speed" in text


def test_sweep_heat_map(tmp_path, capsys) -> None:
    out = tmp_path / "grid"
    _run("sweep_heat_map.py", str(out))
    assert (out / "matrix.csv").is_file() and (out / "cruise_speed_heat_map.png").is_file()
    assert "4 sea states" in capsys.readouterr().out


@pytest.mark.parametrize("script", sorted(p.name for p in EXAMPLES.glob("*.py")))
def test_every_example_is_tested(script: str) -> None:
    assert script in {"solve_one_sea_state.py", "resimulate_schedule.py", "sweep_heat_map.py"}
