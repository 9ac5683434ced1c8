"""A non-editable install exposes one top-level package, ``wave_actuator_ocp``, carries the
study TOML files and the BEM databases, and a user's own ``models/`` and ``ocp/`` packages in
the working directory change nothing; the library call agrees with ``wave-ocp optimize --case
2`` (run from the same install, with the paper hydrodynamics the library's ``case.boat`` has;
the command's own default is the BEM hull) to 1e-9.

What this proves and what not: the wheel is built once (``pip wheel --no-deps
--no-build-isolation``) and its file list is what ``pip install`` puts into site-packages
(plus the ``wave-ocp`` script). Instead of a new venv (which would install the dependencies
again), the wheel is unpacked into a folder and a fresh interpreter started with ``-S`` (no
site-packages processing, so the editable install of the test venv is not active) gets that
folder and, after it, the test venv's site-packages (numpy, CasADi, ...) on PYTHONPATH; it
runs in a directory holding decoy ``models/`` and ``ocp/`` packages, first on sys.path as a
notebook's working directory is.
"""
from __future__ import annotations

import json
import os
import shutil
import site
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SOURCES = ("pyproject.toml", "README.md", "wave_ocp", "models", "ocp", "simulation", "studies")

SNIPPET = """
import numpy as np
import wave_actuator_ocp as wao
case = wao.paper_case(2)
res = wao.optimize(case.sea, boat=case.paper_boat)
res.write("out"); assert wao.verify("out").passed
out, inl = res.schedule.sample(phase_deg=np.linspace(0, 360, 721))
import json, sys
from wave_actuator_ocp.cli import main  # the installed command, in the same interpreter
# the library call passes the paper's published model (its hydrodynamics, hull force, the
# quasi-steady tank: a quick solve); the command's default is the BEM hull with the plate
# pressure and the whole tank, so the configuration is pinned
assert main(["optimize", "--case", "2", "--hydrodynamics", "paper", "--plate-force", "hull",
             "--tank", "quasi-steady", "--out", "cli"]) == 0
from wave_actuator_ocp.models.hydro_database import shipped_path
bem = wao.hull_for("bem", "pressure")  # the shipped database comes with the wheel
print(json.dumps({"file": wao.__file__, "n": int(out.size),
                  "models": sys.modules["wave_actuator_ocp.models"].__file__,
                  "database": str(shipped_path("default")), "mass": bem.mass}))
"""


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    tmp = tmp_path_factory.mktemp("wheel")
    src = tmp / "src"
    src.mkdir()
    for name in SOURCES:  # a clean copy: building leaves build/ and *.egg-info behind
        p = ROOT / name
        if p.is_dir():
            shutil.copytree(p, src / name, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy2(p, src / name)
    build = subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps",
                            "--no-build-isolation", "-w", str(tmp / "dist"), str(src)],
                           capture_output=True, text=True)
    if build.returncode:  # e.g. setuptools < 77 (install the test extra: pip install .[test])
        pytest.fail("building the wheel failed:\n" + build.stderr[-2000:])
    (whl,) = (tmp / "dist").glob("wave_actuator_ocp-*.whl")
    return whl


def test_wheel_has_one_top_level_package_and_the_studies(wheel: Path) -> None:
    names = zipfile.ZipFile(wheel).namelist()
    top = {n.split("/")[0] for n in names}
    assert {t for t in top if not t.endswith(".dist-info")} == {"wave_actuator_ocp"}
    for sub in ("models", "ocp", "simulation", "studies"):
        assert f"wave_actuator_ocp/{sub}/__init__.py" in names
    assert {"wave_actuator_ocp/studies/paper_cases.toml",
            "wave_actuator_ocp/studies/regular_grid.toml",
            "wave_actuator_ocp/models/data/box.nc",
            "wave_actuator_ocp/models/data/default.nc"} <= set(names)
    shipped = {f"wave_actuator_ocp/models/data/{p.name}" for p in (ROOT / "models" / "data")
               .glob("*.nc")}  # every BEM database the hulls may read
    shipped |= {"wave_actuator_ocp/models/data/ndbc_44005h2012.txt.gz"}  # the site record
    assert shipped <= set(names)
    (ep,) = [n for n in names if n.endswith("entry_points.txt")]
    assert "wave-ocp = wave_actuator_ocp.cli:main" in zipfile.ZipFile(wheel).read(ep).decode()


def test_decoy_packages_change_nothing_and_api_equals_cli(wheel: Path, tmp_path) -> None:
    site_dir = tmp_path / "site"
    zipfile.ZipFile(wheel).extractall(site_dir)
    work = tmp_path / "work"
    for pkg in ("models", "ocp"):  # a user's own packages, importable from the cwd
        (work / pkg).mkdir(parents=True)
        (work / pkg / "__init__.py").write_text(f"raise ImportError('decoy {pkg} imported')\n")
    (work / "models" / "errors.py").write_text("")
    deps = [p for p in site.getsitepackages() if Path(p).is_dir()]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(site_dir), *deps]),
           "MPLBACKEND": "Agg"}
    run = subprocess.run([sys.executable, "-S", "-c", SNIPPET], cwd=work, env=env,
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr[-2000:]
    info = json.loads(run.stdout.strip().splitlines()[-1])
    assert Path(info["file"]).is_relative_to(site_dir)
    assert Path(info["models"]).is_relative_to(site_dir) and info["n"] == 721
    assert Path(info["database"]).is_relative_to(site_dir) and info["mass"] > 4000
    api = json.loads((work / "out" / "schedule.json").read_text())
    cli = json.loads((work / "cli" / "schedule.json").read_text())
    for key in ("cruise_speed_m_s", "period_s"):
        assert api[key] == pytest.approx(cli[key], rel=1e-9, abs=0.0)
    for key in ("c_t", "nozzle_radius_m"):
        assert api["parameters"][key] == pytest.approx(cli["parameters"][key], rel=1e-9,
                                                       abs=1e-12)
    assert len(api["timing"]) == len(cli["timing"])
    for a, c in zip(api["timing"], cli["timing"]):
        assert a["valve"] == c["valve"]
        assert a["open_deg"] == pytest.approx(c["open_deg"], abs=1e-9)
        assert a["close_deg"] == pytest.approx(c["close_deg"], abs=1e-9)
