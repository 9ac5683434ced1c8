"""Sphinx configuration of the wave-actuator-ocp documentation site.

Build it with ``make docs`` (``sphinx-build -W --keep-going -b html docs docs/_build/html``);
the pages are Markdown (MyST) except the index and the API reference, whose entries autodoc
takes from the numpy-style docstrings of ``wave_actuator_ocp``'s public names.
"""
from __future__ import annotations

import ast
import re
from pathlib import Path

from docutils.parsers.rst import Directive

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
]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "Thumbs.db", ".DS_Store"]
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


class ExampleGallery(Directive):
    """``.. example-gallery::``: one section per ``examples/*.py``, its docstring as text
    (reStructuredText) followed by the script itself. Nothing is executed: the examples
    solve optimal-control problems and are run by the test suite (tests/test_examples.py)."""

    has_content = False

    def run(self):
        from docutils import nodes
        from docutils.statemachine import StringList

        lines: list[str] = []
        for path in sorted((ROOT / "examples").glob("*.py")):
            text = path.read_text(encoding="utf-8")
            tree = ast.parse(text)
            doc = ast.get_docstring(tree) or ""
            first = tree.body[0].end_lineno + 1 if doc else 1  # the code after the docstring
            self.state.document.settings.env.note_dependency(str(path))
            title = f"``examples/{path.name}``"
            lines += [title, "-" * len(title), ""]
            lines += doc.splitlines() + [""]
            lines += [f".. literalinclude:: /../examples/{path.name}",
                      "   :language: python", f"   :lines: {first}-", ""]
        container = nodes.section()
        container.document = self.state.document
        self.state.nested_parse(StringList(lines, source="examples/"), self.content_offset,
                                container, match_titles=True)
        return list(container.children)


#: ``|w|`` (an absolute value in a docstring or a ``#:`` comment) outside a literal.
_ABS = re.compile(r"(?<![`|\w])\|([^|`\s][^|`]*?)\|(?![`|\w])")


def literal_absolute_values(app, what, name, obj, options, lines) -> None:
    """Show ``|x|`` in docstrings as literal text: reStructuredText would read it as a
    substitution reference (an error). Table rows (lines starting with ``|``) are left."""
    for i, line in enumerate(lines):
        if "|" in line and not line.lstrip().startswith("|"):
            lines[i] = _ABS.sub(r"``|\1|``", line)


def setup(app):
    """Register the gallery directive and the docstring filter."""
    app.add_directive("example-gallery", ExampleGallery)
    app.connect("autodoc-process-docstring", literal_absolute_values, priority=400)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
