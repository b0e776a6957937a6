"""Sphinx configuration of covder's documentation (``make docs``).

At build time this file renders the generated pages (covder.tools.docpages) into
``_generated/``: the results, speed, rough-mesh and open-surface pages from the results
folder (``COVDER_RESULTS``, default ``results/``; missing tables give notes naming the
``make`` target), the interactive figures' page, and the API reference's list of every
public name. sphinx-gallery runs ``examples/`` (each with ``--out`` into the build tree)
and shows the figures each one writes.
"""

from __future__ import annotations

import inspect
import os
import shutil
import sys
from pathlib import Path

import covder
from covder.tools.docpages import write_pages

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
RESULTS = Path(os.environ.get("COVDER_RESULTS", ROOT / "results"))
# autosummary's stubs are regenerated every build: a name gone from the API leaves none
shutil.rmtree(DOCS / "_generated" / "generated", ignore_errors=True)
write_pages(RESULTS, DOCS / "_generated")
sys.path.insert(0, str(DOCS))  # gallery_scraper
from gallery_scraper import ExampleArgv, ExampleOutputs  # noqa: E402

project = "covder"
author = "The covder contributors"
copyright = "2025-2026, the covder contributors"
release = version = covder.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinx_gallery.gen_gallery",
]

exclude_patterns = ["_build", "gallery/*.ipynb", "gallery/*.py", "gallery/*.zip",
                    "gallery/*.md5", "gallery/*.codeobj.json", "_generated/extra"]
templates_path = ["_templates"]  # a class page: its docstring and members, no tables

# the API reference: a page per public name, numpy-style docstrings, signatures with
# their type hints in the description
autosummary_generate = True
autosummary_imported_members = True
autodoc_default_options = {"members": True, "undoc-members": False, "show-inheritance": True}
autodoc_typehints = "description"
autodoc_member_order = "bysource"
napoleon_numpy_docstring = True
napoleon_google_docstring = False
napoleon_use_rtype = False

# examples/ as a gallery: run as scripts (argv: --out into the build tree), each
# example's written figures shown
sphinx_gallery_conf = {
    "examples_dirs": str(ROOT / "examples"),
    "gallery_dirs": "gallery",
    "filename_pattern": r".*\.py",
    "reset_argv": ExampleArgv(),
    "image_scrapers": (ExampleOutputs(),),
    "download_all_examples": False,
    "remove_config_comments": True,
    "abort_on_example_error": True,
    "only_warn_on_example_error": False,
    "show_memory": False,
    "plot_gallery": "True",
}

html_theme = "pydata_sphinx_theme"
html_title = f"covder {release}"
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "footer_start": ["copyright"],
    "footer_end": ["sphinx-version"],
}
html_static_path = ["_static"]
html_css_files = ["covder.css"]
# the interactive views (copied by write_pages) served at <site>/views/
html_extra_path = [str(DOCS / "_generated" / "extra")]
html_show_sourcelink = False

# The aliases of the public API (covder.VectorBasis and covder.basis.VectorBasis are one
# object, documented under both names) make type cross-references ambiguous: either
# target is right.
suppress_warnings = ["ref.python"]
napoleon_use_ivar = True  # an Attributes section as fields, not a second description

# Every docstring must be valid reStructuredText (the build runs with -W).
# COVDER_DOCS_STRICT=0 shows an invalid one preformatted instead of failing the build,
# listed in _build/docstrings-preformatted.txt (to see them all at once while editing).
STRICT = os.environ.get("COVDER_DOCS_STRICT", "1") != "0"
PREFORMATTED: dict[str, str] = {}
_SPHINX_ONLY = ("Unknown interpreted text role", "No role entry", "Unknown directive type",
                "No directive entry", 'Trying "', "undefined label")


def _rst_problems(text: str, env) -> list[str]:
    """docutils' warnings and errors for ``text`` alone (Sphinx's own roles ignored)."""
    import io

    import docutils.core

    stream = io.StringIO()
    docutils.core.publish_doctree(text, settings_overrides={
        "report_level": 2, "halt_level": 5, "warning_stream": stream, "env": env,
        "file_insertion_enabled": False, "raw_enabled": False})
    return [line for line in stream.getvalue().splitlines()
            if ("WARNING" in line or "ERROR" in line or "SEVERE" in line)
            and not any(s in line for s in _SPHINX_ONLY)]


def _home_attr_doc(name: str, obj) -> list[str]:
    """The ``#:`` comment documenting the module-level value ``name`` (``covder.shapes.SHAPES``)
    where it is defined: the public module re-exports it, so autodoc finds no comment
    there and would show the docstring of the value's type (``dict``'s) instead."""
    import importlib
    import pkgutil

    from sphinx.pycode import ModuleAnalyzer

    modname, _, attr = name.rpartition(".")
    home = covder.MODULES.get(modname.removeprefix("covder."), modname)
    package = importlib.import_module(home)
    names = [home] + [m.name for m in pkgutil.walk_packages(
        getattr(package, "__path__", []), home + ".")]
    for candidate in names:
        mod = importlib.import_module(candidate)
        if getattr(mod, attr, None) is obj:
            docs = ModuleAnalyzer.for_module(candidate).find_attr_docs()
            if ("", attr) in docs:
                return list(docs["", attr])
    return []


def _data_docstring(app, what, name, obj, options, lines):
    type_doc = inspect.cleandoc(type(obj).__doc__ or "")
    if what in ("data", "attribute") and type_doc and "\n".join(lines).strip() == type_doc:
        lines[:] = _home_attr_doc(name, obj)


def _preformat_invalid(app, what, name, obj, options, lines):
    problems = _rst_problems("\n".join(lines), app.env) if lines else []
    if problems and not STRICT:
        PREFORMATTED[name] = problems[0]
        # the summary line stays text where it is valid (autosummary's tables show it)
        cut = lines.index("") if "" in lines else len(lines)
        head = lines[:cut] if not _rst_problems("\n".join(lines[:cut]), app.env) else []
        rest = lines[len(head):]
        lines[:] = [*head, "", "::", ""] + [f"    {line}" for line in rest] + [""]


def _list_preformatted(app, exception):
    if exception is None:
        path = Path(app.outdir).parent / "docstrings-preformatted.txt"
        path.write_text("".join(f"{n}\t{p}\n" for n, p in sorted(PREFORMATTED.items())))
        if PREFORMATTED:
            from sphinx.util import logging

            logging.getLogger(__name__).info(
                f"{len(PREFORMATTED)} docstrings are not valid RST yet and are shown "
                f"preformatted (listed in {path})")


#: pages other branches add (docs/performance.rst, scans.rst, mutation.rst): listed in
#: index.rst where they belong, and left out of its toctrees while their file is not
#: there, so the strict build passes whichever branch lands first
OPTIONAL_PAGES = ("performance", "scans", "mutation")


def _drop_missing_pages(app, docname, source):
    if docname == "index":
        for page in OPTIONAL_PAGES:
            if not (DOCS / f"{page}.rst").is_file():
                source[0] = source[0].replace(f"\n   {page}\n", "\n")


def setup(app):
    app.connect("source-read", _drop_missing_pages)
    app.connect("autodoc-process-docstring", _data_docstring, priority=100)
    app.connect("autodoc-process-docstring", _preformat_invalid, priority=900)
    app.connect("build-finished", _list_preformatted)
