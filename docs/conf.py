"""Sphinx configuration of the wave-actuator-ocp documentation site.

Build it with ``make docs`` (``sphinx-build -W --keep-going -b html docs docs/_build/html``);
the pages are Markdown (MyST) except the index and the API reference, whose entries autodoc
takes from the numpy-style docstrings of ``wave_actuator_ocp``'s public names.

Two pages are made from what the repository runs:

* the gallery (sphinx-gallery): every ``examples/*.py`` is executed and its page shows the
  script, what it prints and the figures it draws (into ``auto_examples/``, generated);
  ``-D plot_gallery=0`` builds the pages without running the scripts (the docs test does;
  ``tests/test_examples.py`` runs them);
* the results page includes ``results.md``, the fragment the main job (``make run``) writes
  with its own measurements, copied with its figures into ``_generated/`` at the start of the
  build from ``results/`` or from the folder named by the environment variable
  ``WAVE_OCP_RESULTS_DIR``; without one the page says that no measured results are present.
"""
from __future__ import annotations

import os
import re
import shutil
from pathlib import Path

from sphinx_gallery.sorting import ExplicitOrder

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent

project = "wave-actuator-ocp"
author = "the wave-actuator-ocp authors"
copyright = "2026, " + author
try:
    from wave_actuator_ocp import __version__ as release
except ImportError:  # the API page then fails, with autodoc's warning naming the import
    release = "0.1.0"
version = release

extensions = [
    "sphinx.ext.autodoc",
    "numpydoc",
    "myst_parser",
    "sphinx_gallery.gen_gallery",
]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
# _generated/ holds the main job's results fragment, included by results.md (not a page).
exclude_patterns = ["_build", "_generated", "Thumbs.db", ".DS_Store"]
# Nothing is fetched at build time: no intersphinx, no remote images.
suppress_warnings: list[str] = []

# MyST: heading anchors make `[text](model.md#7-schedule-files)` links resolve.
myst_heading_anchors = 4
myst_enable_extensions = ["deflist"]

# autodoc + numpydoc: the public API as the package exports it.
autodoc_member_order = "bysource"
autodoc_typehints = "signature"
autodoc_default_options = {"undoc-members": False}
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

html_theme = "furo"
html_title = f"wave-actuator-ocp {release}"
html_static_path: list[str] = []
html_show_sourcelink = False
html_copy_source = False

# sphinx-gallery: examples/ executed in this order (resimulate_schedule.py reads what
# solve_one_sea_state.py wrote), one page each with its output and figures.
EXAMPLE_ORDER = ("solve_one_sea_state.py", "resimulate_schedule.py", "sweep_heat_map.py")
sphinx_gallery_conf = {
    "examples_dirs": str(ROOT / "examples"),
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"\.py$",  # execute every example, not only plot_*.py
    "within_subsection_order": ExplicitOrder(EXAMPLE_ORDER),
    "abort_on_example_error": True,
    "download_all_examples": False,
    "backreferences_dir": None,
    "image_scrapers": ("matplotlib",),
    "line_numbers": False,
    "remove_config_comments": True,
    "show_memory": False,
    "show_signature": False,
    "min_reported_time": 1,
}

#: The environment variable naming the folder that holds the main job's ``results.md``.
RESULTS_ENV = "WAVE_OCP_RESULTS_DIR"
#: Where the results fragment and its figures are copied for the build (not in git).
GENERATED = DOCS / "_generated"
#: A Markdown image or link target in the fragment: ``![text](path)`` / ``[text](path)``.
_TARGET = re.compile(r"\]\(([^)\s]+)\)")
NO_RESULTS = """## No measured results are present

This build found no `results.md` from the main job ({where}), so this page shows no
measured figure of the current code. To produce them, run the main job and rebuild the site:

```sh
make run     # the main job into results/ (several minutes); it writes results/results.md
make docs    # this site, with the results page made from results/results.md
```
"""


def stage_results(source: Path, target: Path = GENERATED) -> bool:
    """Copy ``source/results.md`` and the local files it links to into ``target`` (replaced).

    Parameters
    ----------
    source : Path
        The main job's output folder (``results/``).
    target : Path
        The folder ``results.md`` includes from; emptied first.

    Returns
    -------
    bool
        True if a fragment was found; otherwise ``target/results.md`` says that there are no
        measured results and how to produce them.
    """
    if target.is_dir():
        shutil.rmtree(target)
    target.mkdir(parents=True)
    fragment = source / "results.md"
    if not fragment.is_file():
        where = "results/" if source == ROOT / "results" else f"${RESULTS_ENV} = {source}"
        (target / "results.md").write_text(NO_RESULTS.format(where=f"looked in {where}"),
                                           encoding="utf-8")
        return False
    text = fragment.read_text(encoding="utf-8")
    root = source.resolve()
    for link in _TARGET.findall(text):
        if re.match(r"^[a-z]+:|^#|^/", link):
            continue
        path = (source / link.split("#")[0]).resolve()
        if path.is_file() and path.is_relative_to(root):
            dest = target / path.relative_to(root)
            dest.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(path, dest)
    (target / "results.md").write_text(text, encoding="utf-8")
    return True


def results_source() -> Path:
    """The folder the results page is made from: ``$WAVE_OCP_RESULTS_DIR`` or ``results/``."""
    named = os.environ.get(RESULTS_ENV, "").strip()
    return Path(named).expanduser().resolve() if named else ROOT / "results"


def _stage_results(app, config) -> None:
    stage_results(results_source(), Path(app.srcdir) / "_generated")


#: ``|w|`` (an absolute value in a docstring or a ``#:`` comment) outside a literal.
_ABS = re.compile(r"(?<![`|\w])\|([^|`\s][^|`]*?)\|(?![`|\w])")


def literal_absolute_values(app, what, name, obj, options, lines) -> None:
    """Show ``|x|`` in docstrings as literal text: reStructuredText would read it as a
    substitution reference (an error). Table rows (lines starting with ``|``) are left."""
    for i, line in enumerate(lines):
        if "|" in line and not line.lstrip().startswith("|"):
            lines[i] = _ABS.sub(r"``|\1|``", line)


def setup(app):
    """Stage the results fragment and register the docstring filter."""
    app.connect("config-inited", _stage_results)
    app.connect("autodoc-process-docstring", literal_absolute_values, priority=400)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
