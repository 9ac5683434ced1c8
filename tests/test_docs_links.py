"""The repository documents its own model: no file points outside the repository (to a
reference text a user of the repository cannot read), and every relative link in the
documentation and in a generated report resolves."""
from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FOLDERS = ("models", "ocp", "simulation", "studies", "wave_ocp", "examples", "benchmarks",
           "tests", "docs")
OUTSIDE = re.compile(r"\.\./shared|shared/spec|spec §|spec section|\bthe spec\b|spec's")
LINK = re.compile(r"\]\(([^)\s]+)\)")


def _files():
    yield from (ROOT / n for n in ("README.md", "pyproject.toml", "Makefile"))
    for d in FOLDERS:
        for p in sorted((ROOT / d).rglob("*")):
            if p.suffix in (".py", ".md", ".toml") and p.name != Path(__file__).name:
                yield p


def _local_links(md: Path) -> list[str]:
    return [t for t in LINK.findall(md.read_text(encoding="utf-8"))
            if not re.match(r"^(https?:|mailto:|#)", t)]


def test_nothing_points_outside_the_repository() -> None:
    hits = [f"{p.relative_to(ROOT)}:{i}" for p in _files()
            for i, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1)
            if OUTSIDE.search(line)]
    assert hits == []


def test_documentation_links_resolve() -> None:
    mds = [ROOT / "README.md", *sorted(ROOT.glob("*/README.md")), *sorted(ROOT.glob("docs/*.md"))]
    broken = [f"{md.relative_to(ROOT)} -> {t}" for md in mds for t in _local_links(md)
              if not (md.parent / t.split("#")[0]).exists()]
    assert (ROOT / "docs" / "model.md").is_file() and broken == []


def test_sweep_report_links_only_its_own_files(tmp_path) -> None:
    from wave_actuator_ocp.studies.matrix import write_matrix
    from wave_actuator_ocp.studies.report import write_report
    rows = [{"key": f"H{h}_f{f}", "H_m": h, "f_hz": f, "T_s": 1.0 / f, "status": "optimal",
             "verified": True, "cruise_speed_m_s": 0.5 * h * f} for h in (1.0, 1.5)
            for f in (0.25, 0.3)]
    write_matrix(tmp_path / "matrix.csv", rows)
    report = write_report(tmp_path)
    links = _local_links(report)
    assert links and all((tmp_path / t).is_file() for t in links)
    assert not OUTSIDE.search(report.read_text(encoding="utf-8"))
