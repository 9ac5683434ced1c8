"""The documentation site builds without a warning, and the front door stays a front door.

* the Sphinx site in docs/ builds with warnings as errors (as ``make docs`` does, but with the
  gallery's scripts not executed: tests/test_examples.py runs them), its API reference
  documents every public name of ``wave_actuator_ocp``, its gallery has a page per example and
  its results page includes the main job's fragment when there is one and says how to make
  one when there is not;
* README.md is at most 150 lines and names the two quick-start commands;
* no Markdown file in the repository links outside it (or names the workspace beside it) or
  to a file that is not there;
* every Python block of the README and the site compiles;
* the reference pages list every column, study key and status the code writes.
"""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
README = ROOT / "README.md"
#: Folders that hold no documentation of the repository (environments, outputs, builds).
SKIP_PARTS = {"_build", "build", "results", "example_output", "node_modules", "_generated",
              "auto_examples"}
LINK = re.compile(r"\]\(([^)\s]+)\)|^\s*\[[^\]]+\]:\s*(\S+)|(?:href|src)=\"([^\"]+)\"", re.M)
#: A path to the workspace beside the repository (spelled in two parts so that this file,
#: which test_docs_links also scans, does not contain it).
SHARED = "/".join(("..", "shared"))
PYTHON_BLOCK = re.compile(r"^```python\n(.*?)^```", re.M | re.S)
#: The build's wall-time budget, s (without executing the gallery; it takes 8-25 s on the
#: shared 2-core machine).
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


def _site_copy(tmp_path: Path) -> Path:
    """docs/ copied without what a build generates, beside a link to examples/, so that the
    build writes nothing into the work tree (sphinx-gallery writes into its source)."""
    root = tmp_path / "repo"
    root.mkdir()
    (root / "examples").symlink_to(ROOT / "examples", target_is_directory=True)
    shutil.copytree(DOCS, root / "docs", ignore=shutil.ignore_patterns(
        "_build", "_generated", "auto_examples", "sg_execution_times.rst", "__pycache__"))
    return root / "docs"


def _fake_results(folder: Path) -> Path:
    """A main-job fragment made by its writer from two fake rows, with one figure."""
    import matplotlib.pyplot as plt

    from wave_actuator_ocp.studies.results_page import results_page
    folder.mkdir()
    rows = [{"key": "case2", "label": "Case 2", "status": "optimal", "verified": True,
             "cruise_speed_m_s": 0.16281, "baseline_speed_m_s": 0.1511}]
    facts = {"cores": "2", "platform": "Linux x86_64", "python": "3.11.0", "numpy": "2.0.0"}
    (folder / "ablation" / "case2").mkdir(parents=True)
    plt.imsave(folder / "ablation" / "case2" / "ablation.png", [[0.0, 1.0], [1.0, 0.0]])
    text = results_page(rows, [{**rows[0], "cruise_speed_m_s": 0.68021}],
                        command="python -m wave_actuator_ocp.studies.main_job --out "
                                "fake_results_dir",
                        facts=facts, date="2026-12-20 12:00 UTC",
                        figures=[("fake ablation figure", "ablation/case2/ablation.png")])
    (folder / "results.md").write_text(text, encoding="utf-8")
    return folder


def test_site_builds_with_warnings_as_errors(tmp_path) -> None:
    pytest.importorskip("sphinx", reason="sphinx is not installed (the 'docs' extra; "
                                         "`make test` installs it)")
    pytest.importorskip("sphinx_gallery", reason="sphinx-gallery is not installed (the "
                                                 "'docs' extra; `make test` installs it)")
    html = tmp_path / "html"
    src = _site_copy(tmp_path)
    env = {**os.environ, "MPLBACKEND": "Agg",
           "WAVE_OCP_RESULTS_DIR": str(_fake_results(tmp_path / "results"))}
    t0 = time.perf_counter()
    run = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b",
                          "html", "-D", "plot_gallery=0", "-d", str(tmp_path / "doctrees"),
                          str(src), str(html)],
                         capture_output=True, text=True, env=env, timeout=600)
    wall = time.perf_counter() - t0
    assert run.returncode == 0, run.stderr[-4000:]
    assert wall < BUILD_BUDGET_S, f"the docs build took {wall:.0f} s"
    pages = {p.relative_to(html).as_posix() for p in html.rglob("*.html")}
    expected = {"index.html", "getting_started.html", "model.html", "formats.html",
                "statuses.html", "results.html", "api.html", "gallery.html",
                "auto_examples/index.html", "guide/one_sea_state.html", "guide/schedules.html",
                "guide/sweeps.html", "guide/irregular.html", "guide/hulls.html"}
    assert expected <= pages, sorted(expected - pages)
    import wave_actuator_ocp
    api = (html / "api.html").read_text("utf-8")
    missing = [n for n in wave_actuator_ocp.__all__ if f'id="wave_actuator_ocp.{n}"' not in api]
    assert missing == [], f"public names without an API entry (add them to docs/api.rst): {missing}"
    assert "auto_examples/index.html" in (html / "gallery.html").read_text("utf-8")
    gallery = (html / "auto_examples" / "index.html").read_text("utf-8")
    for example in sorted((ROOT / "examples").glob("*.py")):
        assert f"auto_examples/{example.stem}.html" in pages, example.name
        assert f"{example.stem}.html" in gallery, example.name
        page = (html / "auto_examples" / f"{example.stem}.html").read_text("utf-8")
        title = example.read_text("utf-8").split("\n", 1)[0].strip('"')
        assert title in page and ">argv<" in page, example.name  # its title and its code
    results = (html / "results.html").read_text("utf-8")
    for words in ("Measured by the main job", "2026-12-20 12:00 UTC", "0.1628", "0.6802",
                  "fake_results_dir", "Earlier measurements (not regenerated)"):
        assert words in results, words
    assert "No measured results are present" not in results
    assert [p.name for p in (html / "_images").glob("ablation*.png")], "the figure is missing"
    assert not (ROOT / "docs" / "_generated" / "results.md").is_file() or \
        "fake_results_dir" not in (ROOT / "docs" / "_generated" / "results.md").read_text("utf-8")


def _conf():
    """docs/conf.py as a module (its Sphinx hooks are not run by importing it)."""
    import importlib.util
    pytest.importorskip("sphinx_gallery", reason="sphinx-gallery is not installed")
    spec = importlib.util.spec_from_file_location("docs_conf", DOCS / "conf.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_results_page_says_how_to_measure_when_there_is_no_fragment(tmp_path) -> None:
    conf = _conf()
    target = tmp_path / "generated"
    target.mkdir()
    (target / "stale.png").write_bytes(b"old")
    assert conf.stage_results(tmp_path / "no_results", target) is False
    text = (target / "results.md").read_text("utf-8")
    assert "No measured results are present" in text
    assert "make run" in text and "make docs" in text
    assert sorted(p.name for p in target.iterdir()) == ["results.md"]  # the stale file is gone


def test_results_page_copies_the_fragment_and_only_its_own_figures(tmp_path) -> None:
    conf = _conf()
    source = tmp_path / "results"
    (source / "ablation").mkdir(parents=True)
    (source / "ablation" / "a.png").write_bytes(b"png")
    (source / "unlinked.png").write_bytes(b"png")
    (tmp_path / "outside.png").write_bytes(b"png")
    (source / "results.md").write_text("## Measured\n\n![a](ablation/a.png)\n\n"
                                       "![b](../outside.png) ![c](missing.png)\n", "utf-8")
    target = tmp_path / "generated"
    assert conf.stage_results(source, target) is True
    copied = sorted(p.relative_to(target).as_posix() for p in target.rglob("*") if p.is_file())
    assert copied == ["ablation/a.png", "results.md"]
    assert (target / "results.md").read_text("utf-8").startswith("## Measured")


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
