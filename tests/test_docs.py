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
from covder.tools.workflow.targets import PRODUCTS, products, readme_targets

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


def test_summaries_render_their_rows_and_columns_from_the_table(tmp_path):
    tables = tmp_path / "tables"
    write_table(tables, "rough_meshes", pd.DataFrame({
        "mesh": ["icosphere", "jittered_sphere", "jittered_ellipsoid"],
        "surface": ["sphere", "sphere", "ellipsoid"], "method": ["covder auto"] * 3,
        "transport_error": [4.6e-3, 6.83e-3, 9.9e-3], "seconds": [1.0, 2.0, 3.0]}))
    summary = dp.PAGES["rough_meshes"].summaries[0]
    text = dp.summary_section(tables, summary)
    assert "0.00683" in text and r"jittered\_sphere" in text
    assert "ellipsoid" not in text  # not a row of the sphere summary
    assert "seconds" not in text  # not one of its columns
    assert rst_problems(text) == []
    # a table without the summary's rows says so instead of an empty table
    write_table(tables, "fig07_transport_smoothness", pd.DataFrame({"other": [1]}))
    empty = dp.summary_section(tables, dp.PAGES["findings"].summaries[0])
    assert "has none of these rows or columns (the run's configuration" in empty
    missing = dp.summary_section(tables, dp.PAGES["findings"].summaries[1])
    assert "``results/tables/fig09_oloid_geodesic.csv`` is not there yet: ``make paper``" \
        in missing


def test_paper_table_is_split_by_figure(tmp_path):
    write_table(tmp_path, "paper_vs_ours", pd.DataFrame(
        {"claim": ["a", "b", "c"], "figure": ["Fig. 3", "Fig. 6", "Fig. 3"],
         "paper": [None, 0.9515, None], "ours": [1.33, 0.9997, 1.2]}))
    text = dp.table_section(tmp_path, "paper_vs_ours", group_by="figure")
    assert text.index("Fig. 3\n~~~~~~") < text.index("Fig. 6\n~~~~~~")
    fig3 = text[text.index("Fig. 3\n"):text.index("Fig. 6\n")]
    assert "1.33" in fig3 and "1.2" in fig3 and "paper" not in fig3  # its empty column
    assert rst_problems(text) == []
    page = dp.render_page(dp.PAGES["results"], tmp_path)
    assert "Fig. 6\n~~~~~~" in page and rst_problems(page) == []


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


def test_speed_page_sums_the_workflow_jobs_per_rule(tmp_path):
    bench = tmp_path / "benchmarks"
    header = "s\th:m:s\tmax_rss\tcpu_time\n"
    for rule, name, s, rss, cpu in (("make_mesh", "a", 2.0, 100.0, 1.5),
                                    ("make_mesh", "sub/b", 3.0, 150.0, 2.5),
                                    ("run_x", "c", 10.0, 90.0, 9.0)):
        path = bench / rule / f"{name}.tsv"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(header + f"{s}\t0:00:0{int(s)}\t{rss}\t{cpu}\n")
    table = dp.jobs_table(bench)
    assert table["rule"].tolist() == ["run_x", "make_mesh", "all rules"]
    mesh = table.iloc[1]
    assert (mesh["jobs"], mesh["wall_s"], mesh["longest_s"], mesh["cpu_s"],
            mesh["max_rss_mb"]) == (2, 5.0, 3.0, 4.0, 150.0)
    assert table.iloc[-1]["wall_s"] == 15.0 and table.iloc[-1]["jobs"] == 3
    page = dp.bench_page(tmp_path / "bench", None, bench)
    assert "The workflow's jobs" in page and "all rules" in page
    assert rst_problems(page) == []
    assert dp.jobs_table(tmp_path / "none") is None
    assert "``results/benchmarks/`` is not there yet: ``make paper``" in dp.jobs_section(
        tmp_path / "none")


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


def test_removed_names_are_read_from_the_library():
    """The docs' list of removed keywords and names is what the library raises: each
    row's message is the TypeError / AttributeError a call with it gives."""
    import covder

    df = dp.removed_names()
    keys = set(df["removed"])
    assert {"energy=", "gradient=", "convention=", "stabilise=", "curl=",
            "covder.covariant_derivative_matrix", "covder.fluids.track_vortices"} <= keys
    row = df[(df["removed"] == "energy=")
             & df["where"].str.contains("covder.design.smoothest_fields")].iloc[0]
    basis = covder.VectorBasis(covder.shapes.icosphere(1), 4, n_scalar=8)
    with pytest.raises(TypeError, match="energy=...\\) was removed") as err:
        covder.design.smoothest_fields(basis, energy="pointwise")
    assert row["replacement"] in str(err.value)
    with pytest.raises(AttributeError) as err:
        covder.full_resolution_nabla_u  # noqa: B018
    text = df[df["removed"] == "covder.full_resolution_nabla_u"]["replacement"].iloc[0]
    assert text in str(err.value)
    page = dp.removed_page()
    assert "``energy=``" in page and rst_problems(page) == []


def test_write_pages_writes_each_page_once(tmp_path):
    out = tmp_path / "gen"
    written = dp.write_pages(tmp_path / "no-results", out)
    names = {p.name for p in written}
    assert names == {"results.rst", "rough_meshes.rst", "open_surfaces.rst", "findings.rst",
                     "speed.rst", "interactive.rst", "api.rst", "removed_names.inc"}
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
    for name in ("results", "rough_meshes", "open_surfaces", "findings", "interactive"):
        text = (tmp_path / f"{name}.rst").read_text()
        assert "not there yet" not in text, name
        assert rst_problems(text) == [], name
    rough = pd.read_csv(results / "tables/rough_meshes.csv")
    text = (tmp_path / "rough_meshes.rst").read_text()
    assert dp.rst_table(rough).strip() in text
    spheres = dp.summary_section(results / "tables", dp.PAGES["rough_meshes"].summaries[0])
    assert spheres in text and "has none of these" not in spheres  # smoke's two spheres
    for product in PRODUCTS["Interactive views"]:
        assert (tmp_path / "extra" / product).is_file()


# --------------------------------------------------------------------------- README
README = (ROOT / "README.md").read_text()
#: README sections that other helpers own (issue 25: the mutation-testing section is
#: rewritten by its own branch), left out of the measured-number check
FOREIGN_SECTIONS = ("### Mutation testing",)
#: the hand-written pages of the site (the generated ones are checked through PAGES;
#: performance.rst, scans.rst and mutation.rst belong to other branches)
OWN_PAGES = ("index", "getting_started", "library", "conventions", "discretisations",
             "workflow", "robustness", "layout", "citing")


def _without_sections(text: str, headings) -> str:
    out, skip = [], None
    for line in text.splitlines():
        level = len(line) - len(line.lstrip("#")) if line.startswith("#") else 0
        if skip is not None and level and level <= skip:
            skip = None
        if line.strip() in headings:
            skip = level
        if skip is None:
            out.append(line)
    return "\n".join(out)


def test_readme_is_short():
    """Issue 25: README is what covder is, the commands, the library in five lines, the
    API table, the selectors, the figure list and links; the rest is in the docs."""
    assert len(README.splitlines()) <= 200, len(README.splitlines())


def test_measured_numbers_are_recognised():
    """The check below can fail: the measured prose README had before issue 25 (speed
    ratios, seconds, memory, errors) is caught, settings and definitions are not."""
    before = ("full-resolution ∇̃_U assembly: 0.043 s against 0.49 s, 11× faster; peak "
              "memory 1,183 MiB; mean angle error 0.0177 rad, RMSE 5.03e-4, the "
              "connection spectrum 0.056 % off; `make paper` took 262 s (0.61×)")
    assert dp.measured_numbers(before) == ["0.043 s", "0.49 s", "11×", "1,183 MiB",
                                           "0.0177", "5.03e-4", "0.056", "262 s", "0.61×"]
    settings = ("reduced N_f = 100 by default; compares to 1e-10 relative; `covder bench "
                "--tasks eigensolvers`; icosphere(L) has 20·4^L faces; Figs. 14–16, "
                "eq. 12, Python ≥ 3.11, (m, 3) arrays, k × k matrices, doi 10.1145/2723158")
    assert dp.measured_numbers(settings) == []
    # literals and code blocks are commands, not prose
    assert dp.measured_numbers("`0.5 s`\n```\nsleep 0.5s 2×\n```\n") == []


def test_readme_has_no_measured_number():
    """Measured numbers live in the tables and the pages rendered from them (issue 25):
    none is typed into README's prose (its code blocks and literals are commands)."""
    found = dp.measured_numbers(_without_sections(README, FOREIGN_SECTIONS))
    assert not found, f"measured numbers in README: {found}"
    assert "### Mutation testing" in README  # the foreign section is still where it was


def test_docs_prose_has_no_measured_number(tmp_path):
    """Neither the generated pages' own text (introductions, summaries; the speed and
    views pages without their results) nor the hand-written pages carry a measured
    number: they come from the tables."""
    texts = {key: [page.intro, *[s.text for s in page.summaries]]
             for key, page in dp.PAGES.items()}
    texts["speed"] = [dp.bench_page(tmp_path / "bench", None, tmp_path / "benchmarks")]
    texts["interactive"] = [dp.views_page(tmp_path / "views")]
    texts.update({name: [(ROOT / "docs" / f"{name}.rst").read_text()] for name in OWN_PAGES})
    found = {k: dp.measured_numbers("\n".join(v).replace("``", "`")) for k, v in texts.items()}
    assert not any(found.values()), {k: v for k, v in found.items() if v}


def test_docs_workflow_page_lists_every_product():
    """The docs' table of targets (docs/workflow.rst) names every product of PRODUCTS
    with its rule, as README's figure list does."""
    named = readme_targets((ROOT / "docs" / "workflow.rst").read_text())
    assert named == {f"results/{p}" for p in products()}


def test_readme_api_table_names_one_path_per_name():
    """README's API table shows each public name by one path: no name appears both as
    ``covder.X`` and as ``covder.<module>.X`` of the same object."""
    import importlib
    import re

    import covder

    table = README[README.index("## Public API"):README.index("## Selector keywords")]
    paths = set(re.findall(r"`(covder(?:\.\w+)+)", table))
    by_object: dict[int, set[str]] = {}
    for path in paths:
        parts = path.split(".")
        for cut in range(len(parts) - 1, 0, -1):
            try:
                obj = importlib.import_module(".".join(parts[:cut]))
            except ImportError:
                continue
            for attr in parts[cut:]:
                obj = getattr(obj, attr)
            break
        if not isinstance(obj, type(covder)):
            by_object.setdefault(id(obj), set()).add(path)
    twice = [sorted(p) for p in by_object.values() if len(p) > 1]
    assert not twice, f"one object under two paths in README: {twice}"
    assert len(by_object) > 30
