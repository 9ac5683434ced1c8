"""The documentation site builds without a warning, and the front door stays a front door.

* the Sphinx site in docs/ builds with warnings as errors (as ``make docs`` does), and its API
  reference documents every public name of ``wave_actuator_ocp``;
* README.md is at most 150 lines and names the two quick-start commands;
* no Markdown file in the repository links outside it (or names the workspace beside it) or
  to a file that is not there;
* every Python block of the README and the site compiles;
* the reference pages list every column, study key and status the code writes.
"""
from __future__ import annotations

import os
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
README = ROOT / "README.md"
#: Folders that hold no documentation of the repository (environments, outputs, builds).
SKIP_PARTS = {"_build", "build", "results", "example_output", "node_modules"}
LINK = re.compile(r"\]\(([^)\s]+)\)|^\s*\[[^\]]+\]:\s*(\S+)|(?:href|src)=\"([^\"]+)\"", re.M)
#: A path to the workspace beside the repository (spelled in two parts so that this file,
#: which test_docs_links also scans, does not contain it).
SHARED = "/".join(("..", "shared"))
PYTHON_BLOCK = re.compile(r"^```python\n(.*?)^```", re.M | re.S)
#: The build's wall-time budget, s (it takes 8-25 s on the shared 2-core machine).
BUILD_BUDGET_S = 120.0


def _markdown_files() -> list[Path]:
    out = []
    for p in sorted(ROOT.rglob("*.md")):
        parts = p.relative_to(ROOT).parts[:-1]
        if any(s.startswith(".") or s in SKIP_PARTS or s.endswith(".egg-info") for s in parts):
            continue
        out.append(p)
    return out


def _links(md: Path) -> list[str]:
    return [next(g for g in m.groups() if g) for m in LINK.finditer(md.read_text("utf-8"))]


def _site_pages() -> list[Path]:
    return [p for p in sorted(DOCS.rglob("*.md")) if "_build" not in p.parts]


def test_site_builds_with_warnings_as_errors(tmp_path) -> None:
    pytest.importorskip("sphinx", reason="sphinx is not installed (the 'docs' extra; "
                                         "`make test` installs it)")
    html = tmp_path / "html"
    env = {**os.environ, "MPLBACKEND": "Agg"}
    t0 = time.perf_counter()
    run = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b",
                          "html", "-d", str(tmp_path / "doctrees"), str(DOCS), str(html)],
                         capture_output=True, text=True, env=env, timeout=600)
    wall = time.perf_counter() - t0
    assert run.returncode == 0, run.stderr[-4000:]
    assert wall < BUILD_BUDGET_S, f"the docs build took {wall:.0f} s"
    pages = {p.relative_to(html).as_posix() for p in html.rglob("*.html")}
    expected = {"index.html", "getting_started.html", "model.html", "formats.html",
                "statuses.html", "results.html", "api.html", "gallery.html",
                "guide/one_sea_state.html", "guide/schedules.html", "guide/sweeps.html",
                "guide/irregular.html", "guide/hulls.html"}
    assert expected <= pages, sorted(expected - pages)
    import wave_actuator_ocp
    api = (html / "api.html").read_text("utf-8")
    missing = [n for n in wave_actuator_ocp.__all__ if f'id="wave_actuator_ocp.{n}"' not in api]
    assert missing == [], f"public names without an API entry (add them to docs/api.rst): {missing}"
    gallery = (html / "gallery.html").read_text("utf-8")
    for example in sorted((ROOT / "examples").glob("*.py")):
        assert f"examples/{example.name}" in gallery, example.name


def test_readme_is_a_front_door() -> None:
    text = README.read_text("utf-8")
    assert len(text.splitlines()) <= 150
    for command in ("make run", "make test", "make docs", "docs/_build/html/index.html"):
        assert command in text, command


def test_markdown_links_stay_inside_the_repository() -> None:
    outside, broken = [], []
    for md in _markdown_files():
        text = md.read_text("utf-8")
        if SHARED in text:
            outside.append(f"{md.relative_to(ROOT)}: {SHARED}")
        for target in _links(md):
            if re.match(r"^(https?:|mailto:|#)", target):
                continue
            path = target.split("#")[0]
            resolved = (md.parent / path).resolve()
            if path.startswith("/") or re.match(r"^[a-z]+:", path) \
                    or not resolved.is_relative_to(ROOT):
                outside.append(f"{md.relative_to(ROOT)} -> {target}")
            elif not resolved.exists():
                broken.append(f"{md.relative_to(ROOT)} -> {target}")
    assert outside == [] and broken == []


def test_python_blocks_compile() -> None:
    blocks = [(md, b) for md in [README, *_site_pages()]
              for b in PYTHON_BLOCK.findall(md.read_text("utf-8"))]
    assert len(blocks) >= 5
    for md, block in blocks:
        compile(block, str(md.relative_to(ROOT)), "exec")


def test_reference_pages_list_what_the_code_writes() -> None:
    from wave_actuator_ocp.ocp.schedule_io import COLUMNS as SCHEDULE_COLUMNS
    from wave_actuator_ocp.studies import study as regular
    from wave_actuator_ocp.studies.matrix import COLUMNS, SOLVED
    from wave_actuator_ocp.studies.spectral import SPECTRAL_COLUMNS
    from wave_actuator_ocp.studies.spectral_study import SEA_KEYS
    formats = (DOCS / "formats.md").read_text("utf-8")
    assert ",".join(SCHEDULE_COLUMNS) in formats
    keys = [*COLUMNS, *SPECTRAL_COLUMNS, *SEA_KEYS, *regular._STUDY_KEYS, *regular._OCP_KEYS,
            *regular._TANK_KEYS, *regular._GRID_KEYS, *regular._SEA_KEYS]
    assert [k for k in keys if f"`{k}`" not in formats and f"{k} =" not in formats] == []
    statuses = (DOCS / "statuses.md").read_text("utf-8")
    words = [*SOLVED, "breaking", "timeout", "error", "simulated"]
    assert [w for w in words if f"`{w}`" not in statuses] == []
