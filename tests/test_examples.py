"""The three scripts in examples/ run (small, non-interactive: the Agg backend of conftest),
as ``__main__`` in this process, and produce their files."""
from __future__ import annotations

import re
import runpy
import sys
import tempfile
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


def test_solve_then_resimulate(tmp_path, capsys, monkeypatch) -> None:
    """Both scripts by their defaults: they write under the temporary directory (here
    ``tmp_path``), never into the working tree, and say where."""
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "wave_actuator_ocp_examples" / "case2"
    _run("solve_one_sea_state.py")
    for f in ("schedule.csv", "schedule.json", "solution.csv", "schedule_figure.png"):
        assert (out / f).is_file(), f
    text = capsys.readouterr().out
    assert "Verification(consistent, passed" in text and f"wrote {out}" in text
    # every check prints a figure it has: no "rel. error nan" for the checks without one
    assert not re.search(r"\bnan\b", text, re.IGNORECASE), text
    assert "periodic after" in text and "within the 0.5 m stroke" in text
    _run("resimulate_schedule.py")
    png = tmp_path / "wave_actuator_ocp_examples" / "resimulated" / "resimulated.png"
    assert png.is_file()
    text = capsys.readouterr().out
    assert "predicted speed" in text and f"wrote {png}" in text
    assert not re.search(r"\bnan\b", text, re.IGNORECASE), text
    # the period means are compared, the ripple is named as such
    m = re.search(r"over the last \(from [\d.]+ s; ([-+][\d.]+) % from the prediction", text)
    assert m and abs(float(m.group(1))) < 1.0, text  # 40 s of a surge that settles in minutes
    assert "ripples by" in text and "transient" not in text
    assert sorted(p.name for p in tmp_path.iterdir()) == ["wave_actuator_ocp_examples"]


def test_sweep_heat_map(tmp_path, capsys, monkeypatch) -> None:
    """The sweep example with its quick option (the paper's published model: the same script,
    study, sweep, matrix and heat map in seconds; the default boat's sweep runs in the
    gallery of ``make docs``)."""
    monkeypatch.setenv("WAVE_OCP_EXAMPLE_QUICK", "1")
    out = tmp_path / "grid"
    _run("sweep_heat_map.py", str(out))
    assert (out / "matrix.csv").is_file() and (out / "cruise_speed_heat_map.png").is_file()
    assert "4 sea states" in capsys.readouterr().out


@pytest.mark.parametrize("script", sorted(p.name for p in EXAMPLES.glob("*.py")))
def test_every_example_is_tested(script: str) -> None:
    assert script in {"solve_one_sea_state.py", "resimulate_schedule.py", "sweep_heat_map.py"}
