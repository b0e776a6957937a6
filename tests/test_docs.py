"""covder.tools.docpages (the documentation's pages generated from the results and the
API) and the doctest machinery: every ``Examples`` section of the public API runs as a
doctest in ``make test`` (pytest ``--doctest-modules`` over src/covder, pyproject.toml).

The site itself is built with warnings as errors by ``make docs`` (CI runs it); here the
generated pages are checked to be valid reStructuredText with docutils alone (fast).
"""

from __future__ import annotations

import io
import json
from pathlib import Path

import docutils.core
import pandas as pd
import pytest

from conftest import SMOKE_RESULTS
from covder.tools import docpages as dp
from covder.tools.workflow.targets import PRODUCTS

ROOT = Path(__file__).resolve().parents[1]
# Sphinx's roles and directives are not docutils'; their "unknown" messages are not errors
SPHINX_ONLY = ("Unknown interpreted text role", "No role entry", "Unknown directive type",
               "No directive entry", 'Trying "', "undefined label")


def rst_problems(text: str) -> list[str]:
    stream = io.StringIO()
    docutils.core.publish_doctree(text, settings_overrides={
        "report_level": 2, "halt_level": 5, "warning_stream": stream})
    return [line for line in stream.getvalue().splitlines()
            if any(w in line for w in ("WARNING", "ERROR", "SEVERE"))
            and not any(s in line for s in SPHINX_ONLY)]


def write_table(folder: Path, stem: str, df: pd.DataFrame, commit="0123456789abcdef",
                dirty=False) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    df.to_csv(folder / f"{stem}.csv", index=False)
    (folder / f"{stem}.provenance.json").write_text(json.dumps({
        "created": "2026-01-02T03:04:05+00:00", "versions": {"covder": "9.9"},
        "git": {"commit": commit, "dirty": dirty}}))


# --------------------------------------------------------------------------- tables
def test_rst_table_formats_numbers_and_transposes_wide_tables():
    df = pd.DataFrame({"mesh": ["a, b", 'say "x"'], "error": [1.23456789e-5, float("nan")],
                       "faces": [20480, 80], "ratio": [2.0, 0.5],
                       "claim": ["|ratio − analytic| of *one*", "ref_ `x"]})
    text = dp.rst_table(df)
    assert "1.235e-05" in text and "20480" in text and '"a, b"' in text
    assert r"\|ratio − analytic\| of \*one\*" in text  # a norm, not a substitution
    assert rst_problems(text) == []
    wide = pd.DataFrame([range(12)], columns=[f"c{i}" for i in range(12)])
    text = dp.rst_table(wide)
    lines = [line.strip() for line in text.splitlines() if line.strip().startswith("c")]
    assert lines[0] == "c0,0" and lines[-1] == "c11,11"  # one row per column
    assert rst_problems(text) == []


def test_missing_table_names_its_make_target(tmp_path):
    page = dp.render_page(dp.PAGES["rough_meshes"], tmp_path / "tables")
    assert "``results/tables/rough_meshes.csv`` is not there yet: ``make paper``" in page
    assert "snakemake --cores all results/tables/rough_meshes.csv" in page
    assert rst_problems(page) == []
    speed = dp.bench_page(tmp_path / "bench")
    assert "``make bench`` produces it (alone: ``covder bench --tasks eigensolvers``)" in speed
    assert rst_problems(speed) == []


def test_present_table_is_rendered_with_its_caption_and_provenance(tmp_path):
    tables = tmp_path / "tables"
    write_table(tables, "open_surfaces",
                pd.DataFrame({"surface": ["hemisphere", "disk"], "faces": [16384, 16384],
                              "neumann_error": [8.7123e-4, 4.1e-4]}), dirty=True)
    page = dp.render_page(dp.PAGES["open_surfaces"], tables)
    assert "not there yet" not in page
    assert "0.0008712" in page and "hemisphere" in page
    assert "covder 9.9, commit ``0123456789`` with uncommitted changes" in page
    assert dp.PAGES["open_surfaces"].intro in page
    assert rst_problems(page) == []


def test_paper_table_drops_the_config_column(tmp_path):
    write_table(tmp_path, "paper_vs_ours", pd.DataFrame(
        {"claim": ["x"], "paper": [1.0], "ours": [0.99], "config": ["fig03.levels=[3]"]}))
    text = dp.table_section(tmp_path, "paper_vs_ours")
    assert "0.99" in text and "fig03.levels" not in text


def test_bench_page_and_scaling_image(tmp_path):
    bench = tmp_path / "bench"
    bench.mkdir()
    pd.DataFrame({"faces": [5120], "covder_s": [0.32]}).to_csv(bench / "eigensolvers.csv",
                                                                 index=False)
    (bench / "scaling.png").write_bytes(b"\x89PNG fake")
    out = tmp_path / "out"
    out.mkdir()
    page = dp.bench_page(bench, out)
    assert "0.32" in page and ".. image:: scaling.png" in page
    assert (out / "scaling.png").read_bytes() == b"\x89PNG fake"
    assert page.count("not there yet") == len(dp.BENCH_TITLES) - 1


def test_views_page_copies_and_links_the_views(tmp_path):
    views = tmp_path / "views"
    views.mkdir()
    (views / "fig06_parallel_transport.html").write_text("<html>x</html>")
    page = dp.views_page(views, tmp_path / "site" / "views")
    assert "`Open fig06_parallel_transport.html <../views/fig06_parallel_transport.html>`__" \
        in page
    assert (tmp_path / "site/views/fig06_parallel_transport.html").read_text() == "<html>x</html>"
    assert page.count("not there yet") == len(PRODUCTS["Interactive views"]) - 1
    assert rst_problems(page) == []


# --------------------------------------------------------------------------- API
def test_api_page_lists_every_public_name_once():
    import covder

    sections = dp.api_names()
    assert sections["covder"] and "Mesh" in sections["covder"]
    assert set(covder.MODULES) == {s.removeprefix("covder.") for s in sections} - {"covder"}
    page = dp.api_page(sections)
    for section, names in sections.items():
        assert f".. currentmodule:: {section}" in page
        for name in names:
            assert f"   {name}\n" in page or f".{name}\n" in page, (section, name)
    # covder.Mesh is covder.mesh.Mesh: one page (under its module), linked from the top
    assert "   ~mesh.Mesh\n" in page


def test_write_pages_writes_each_page_once(tmp_path):
    out = tmp_path / "gen"
    written = dp.write_pages(tmp_path / "no-results", out)
    names = {p.name for p in written}
    assert names == {"results.rst", "rough_meshes.rst", "open_surfaces.rst", "speed.rst",
                     "interactive.rst", "api.rst"}
    stamp = {p: p.stat().st_mtime_ns for p in written}
    dp.write_pages(tmp_path / "no-results", out)  # unchanged pages are not rewritten
    assert {p: p.stat().st_mtime_ns for p in written} == stamp
    assert (out / "extra").is_dir()


def test_numpy_sections():
    doc = """Summary.

    Parameters
    ----------
    x : int
        A number.

    Examples
    --------
    >>> 1 + 1
    2
    """
    parts = dp.numpy_sections(doc)
    assert set(parts) == {"Parameters", "Examples"} and ">>> 1 + 1" in parts["Examples"]
    assert dp.numpy_sections(None) == {}


def test_every_examples_section_is_a_doctest():
    """An ``Examples`` section of a public docstring holds ``>>>`` lines, so that
    ``--doctest-modules`` runs it (pyproject's addopts: every Examples runs in make test)."""
    cov = dp.docstring_coverage()
    assert len(cov) > 150  # every public object, each once
    without = cov[cov["examples"] & ~cov["doctest"]]["name"].tolist()
    assert not without, f"Examples without doctest: {without}"


def test_doctests_are_collected_from_the_library():
    """pyproject.toml runs the docstrings' examples: src/covder is a test path and
    --doctest-modules is on."""
    import tomllib

    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["pytest"]["ini_options"]
    assert "src/covder" in cfg["testpaths"] and "--doctest-modules" in cfg["addopts"]


# --------------------------------------------------------------------------- smoke tables
@pytest.mark.workflow
def test_pages_from_the_smoke_tables(smoke_run, tmp_path):
    wd, proc = smoke_run
    assert proc.returncode == 0, proc.stdout[-5000:]
    results = wd / SMOKE_RESULTS
    dp.write_pages(results, tmp_path)
    for name in ("results", "rough_meshes", "open_surfaces", "interactive"):
        text = (tmp_path / f"{name}.rst").read_text()
        assert "not there yet" not in text, name
        assert rst_problems(text) == [], name
    rough = pd.read_csv(results / "tables/rough_meshes.csv")
    text = (tmp_path / "rough_meshes.rst").read_text()
    assert dp.rst_table(rough).strip() in text
    for product in PRODUCTS["Interactive views"]:
        assert (tmp_path / "extra" / product).is_file()
