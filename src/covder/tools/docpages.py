"""The documentation's generated pages: measured numbers rendered from the results, the
removed names read from the library, and the API reference's list of public names
(``make docs``; docs/conf.py calls :func:`write_pages`).

No measured number is typed into the documentation's prose or README (tests/test_docs.py
checks both with :func:`measured_numbers`): the results, findings, speed, rough-mesh and
open-surface pages are rendered here from ``results/tables/*.csv``, ``results/bench/*.csv``
and Snakemake's ``results/benchmarks/`` each time the site is built, with each table's
caption (:data:`covder.tools.report.TABLE_CAPTIONS`) and provenance (covder version, git
commit, date: the table's ``.provenance.json``). A page's :class:`Summary` views pick
rows and columns of a table and say, in words, how to read them; the paper-vs-ours table
is split by figure. A table that is not there yet is replaced by a note naming the
``make`` target (and the single Snakemake target) that produces it. The interactive
views (``results/views/*.html``) are copied beside the pages and linked.

:func:`removed_names` reads the removed keywords and names, with what replaces them,
from the messages the library raises; :func:`api_page` lists every public name of
``covder`` (``covder.__all__``: the top-level names and, for each module path of the
public API, its ``__all__``) for Sphinx's autosummary. Both follow the API as it is.
"""

from __future__ import annotations

import csv
import importlib
import inspect
import io
import json
import math
import os
import re
import shutil
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from covder.core.io import atomic_path
from covder.tools.bench.report import TABLE_TITLES as BENCH_TITLES
from covder.tools.report import TABLE_CAPTIONS
from covder.tools.workflow.targets import PRODUCTS, products

__all__ = ["Summary", "Page", "PAGES", "MEASURED", "measured_numbers", "rst_table",
           "table_section", "summary_section", "render_page", "bench_page", "jobs_table",
           "jobs_section", "views_page", "api_names", "api_page", "removed_names",
           "removed_page", "write_pages", "numpy_sections", "docstring_coverage"]

#: Tables with more columns than this (and fewer rows) are shown transposed.
WIDE = 10

#: What a measured number looks like in prose: a speed or size ratio (``4.6×``), a time
#: (``0.043 s``, ``12 ms``, ``3 min``), a memory size (``243 MiB``), a value with three
#: or more decimals or in exponent notation with a decimal mantissa (``0.0177``,
#: ``5.03e-4``; not a DOI's ``10.1145/…``), an angle in radians (``0.02 rad``) or a
#: percentage with decimals (``0.056 %``). Settings and definitions (``N_f = 100``,
#: ``1e-10``, ``20·4^L``) do not match.
MEASURED = re.compile(
    r"(?<![\w.])(?:"
    r"\d+(?:\.\d+)?\s?×"
    r"|\d+(?:\.\d+)?\s?(?:ms|s|min|h)\b(?![-'’])"
    r"|\d+(?:[.,]\d+)?\s?(?:KiB|MiB|GiB|kB|MB|GB)\b"
    r"|\d+\.\d+e[-+−]?\d+"
    r"|\d*\.\d{3,}(?![\d/])"
    r"|\d+(?:\.\d+)?\s?rad\b"
    r"|\d+\.\d+\s?%"
    r")")


def measured_numbers(text: str) -> list[str]:
    """The measured-looking numbers (:data:`MEASURED`) in the prose of ``text``: fenced
    code blocks (Markdown ````` ```) and inline code (backticks) are skipped, since
    commands and their settings are not measurements.

    Examples
    --------
    >>> measured_numbers("covder is 11× faster: 0.043 s against 0.49 s.")
    ['11×', '0.043 s', '0.49 s']
    >>> measured_numbers("`make bench` writes results/bench/; N_f = 100 by default.")
    []
    """
    prose = re.sub(r"^```.*?^```", "", text, flags=re.MULTILINE | re.DOTALL)
    prose = re.sub(r"`[^`\n]*`", "", prose)
    return [m.group(0) for m in MEASURED.finditer(prose)]


@dataclass(frozen=True)
class Summary:
    """A compact view of one table, rendered from it at build time: the rows whose
    ``rows`` columns hold one of the listed values and whose ``require`` columns hold a
    value, the ``columns`` among them that the table has, and a text saying what the
    view measures and how to read it (no numbers: they are the table's)."""

    title: str
    stem: str
    columns: tuple[str, ...]
    text: str
    rows: tuple[tuple[str, tuple], ...] = ()
    require: tuple[str, ...] = ()


@dataclass(frozen=True)
class Page:
    """A page rendered from tables: its title, an introduction (what the tables measure
    and where the method is described; no numbers), compact :class:`Summary` views,
    and the table stems it shows in full (``group``: (stem, column) pairs, each table
    split into one sub-table per value of its column)."""

    title: str
    intro: str
    tables: tuple[str, ...]
    summaries: tuple[Summary, ...] = ()
    group: tuple[tuple[str, str], ...] = ()


def _all_tables() -> tuple[str, ...]:
    stems = [Path(p).stem for p in products() if p.startswith("tables/") and p.endswith(".csv")]
    first = "paper_vs_ours"
    return (first, *[s for s in stems if s != first])


#: The sphere rows of the rough-meshes table: the methods compared on each mesh.
_ROUGH_SPHERES = ("icosphere", "jittered_sphere", "flipped_sphere", "uv_sphere",
                  "graded_sphere")

#: The pages rendered from ``results/tables`` (file stem -> page).
PAGES: dict[str, Page] = {
    "results": Page(
        "Results: every table",
        "Every table the workflow writes, the paper-vs-ours table first, split by figure: "
        "one row per number the paper states or plots, beside the analytic value, ours "
        "and the peers'. Each table's caption says what the paper shows and what the "
        "table measures; the figures are in the report (``make report``) and the "
        "gallery. :doc:`findings` reads the figures whose outcome the paper's words do "
        "not settle.",
        _all_tables(),
        group=(("paper_vs_ours", "figure"),)),
    "rough_meshes": Page(
        "Badly shaped meshes",
        "Unit spheres and ellipsoids with obtuse, non-Delaunay and sliver triangles "
        "(``covder.shapes.jittered_sphere`` and its siblings), vertices exactly on the "
        "surface so the analytic references apply: the paper's Hodge bases against the "
        "default ``construction=\"auto\"`` (P1 on these meshes) and the peers, for "
        "transport, the covariant derivative, design, the connection spectrum and the "
        "fluids' steady states (see :doc:`../conventions`, *Bases on any mesh*).",
        ("rough_meshes",),
        summaries=(
            Summary(
                "The unit spheres at a glance", "rough_meshes",
                ("mesh", "obtuse_pct", "non_delaunay_edges", "method", "construction",
                 "transport_error", "norm_ratio", "dirichlet_e1", "connection_error",
                 "steady_residual", "steady_residual_low"),
                "Per mesh (its share of obtuse faces and its non-Delaunay edges), the "
                "paper's Hodge bases (``covder hodge``: on a bad mesh the "
                "barycentric-dual fallback) against the default (``covder auto``) and "
                "the peers: the transport's mean angle error and norm ratio, the "
                "smoothest field's Dirichlet energy (analytic 1; blank where design "
                "refuses a spurious mode), the connection spectrum's largest relative "
                "error (ℓ = 1, 2) and a Killing field's steady residual at two N_f. "
                "On the icosphere and the graded sphere every cotan weight is positive, "
                "so ``auto`` keeps the Hodge bases there.",
                rows=(("mesh", _ROUGH_SPHERES),)),
            Summary(
                "The ellipsoids", "rough_meshes",
                ("mesh", "obtuse_pct", "method", "construction", "dirichlet_e1",
                 "connection_l1", "connection_l2"),
                "The ellipsoid (1, 0.85, 0.7) has no closed-form spectrum: a good basis "
                "on a bad triangulation gives the acute ellipsoid's values, which the "
                "first rows hold, and the peers' beside them.",
                rows=(("surface", ("ellipsoid",)),)),
        )),
    "open_surfaces": Page(
        "Open surfaces",
        "Meshes with boundary: a hemisphere (regular and jittered), a flat disk and an "
        "annulus against their analytic answers, and pymeshlab's open bunny scan (design, "
        "transport, a wall-bounded Euler flow); P1 bases with the tangential boundary "
        "condition (see :doc:`../conventions`, *Open surfaces*).",
        ("open_surfaces",),
        summaries=(
            Summary(
                "Analytic checks", "open_surfaces",
                ("surface", "faces", "loops", "obtuse_fraction", "neumann_error",
                 "dirichlet_error", "transport_error", "transport_best",
                 "transport_norm_ratio", "killing_ratio"),
                "Neumann and Dirichlet eigenvalues against ℓ(ℓ + 1) on the hemisphere "
                "(multiplicities ℓ + 1 and ℓ) and the Bessel zeros on the disk; the "
                "transport of the axial rotation for one turn against the sphere's "
                "holonomy, beside the basis's best approximation of the exact answer; "
                "the axial rotation's Killing energy over a random field's.",
                require=("neumann_error",)),
            Summary(
                "Connection spectrum and the peers", "open_surfaces",
                ("surface", "connection_error_bochner", "connection_error_pointwise",
                 "peer_first_potpourri3d", "peer_first_lagrange",
                 "neumann_error_potpourri3d", "neumann_error_lagrange",
                 "harmonic_correlation"),
                "The hemisphere's connection spectrum with tangential fields is 1, 5, "
                "11: the Bochner form (the default there) takes the boundary term "
                "−∮κ_g\\|V\\|² through the boundary's turning angles, where the pointwise "
                "Jacobian in a Neumann scalar basis converges slowly (ambient "
                "components odd across the rim). The peers' connection Laplacians take "
                "the free boundary condition, a different problem, so their first "
                "eigenvalue is not 1; their cotan Laplacians give covder's Neumann "
                "eigenvalues (the same P1 pencil). The annulus's harmonic field is "
                "compared with e_θ / r.",
                require=("surface",)),
            Summary(
                "Fluids with a wall", "open_surfaces",
                ("surface", "steady_residual", "steady_residual_closed",
                 "energy_drift_skew", "energy_drift_rk45", "wall_flux"),
                "The no-penetration wall (stream functions from a Dirichlet P1 basis): "
                "the axial rotation's steady residual against the closed sphere's, the "
                "energy drift of an Euler flow (exponential-skew: round-off; RK45) and "
                "the flow through the rim.",
                require=("energy_drift_skew",)),
            Summary(
                "The open bunny scan", "open_surfaces",
                ("surface", "smoothest_variation", "killing_variation",
                 "as_gradient_variation", "transport_variation", "transport_norm_ratio",
                 "smoothest_boundary_normal", "aligned_boundary_normal",
                 "smoothest_energy", "aligned_energy"),
                "Designed fields on a raw open scan (five holes): their face-to-face "
                "variation, the most Killing field transported along itself, and the "
                "boundary-alignment term (``alignment=``) turning the smoothest field "
                "along the boundary (∮⟨V, ν⟩² before and after, and the energy it costs).",
                require=("smoothest_variation",)),
        )),
    "findings": Page(
        "Findings: what the measurements say",
        "The figures whose outcome the paper's words do not settle, read from their "
        "tables: what was asked, what the rows show, and the measured cause where a bar "
        "is not reached. Every number is in the tables below and on :doc:`results`.",
        (),
        summaries=(
            Summary(
                "Figure 7: transport along merging flow lines",
                "fig07_transport_smoothness",
                ("mesh", "field", "faces", "n_d", "n_scalar", "t", "variation_U",
                 "variation_result", "variation_basis_last", "norm_ratio", "sinks_U",
                 "half_lines"),
                "The raw cow's most Killing field U, whose discrete flow lines merge "
                "(``sinks_U`` of ``half_lines`` end in a sink), transported along itself "
                "for one turn. Asked: the face-to-face variation of Γ̃_{U,2π}(U) within "
                "one and a half times U's. Not reached, and a correct transport of this U "
                "cannot reach it: parallel transport turns U by the geodesic curvature accumulated "
                "along each flow line, which differs from line to line, so the exact "
                "answer is rougher than U — on the unit sphere too, where it is known, "
                "and the flow-line transport it replaces is rougher still. Flying the "
                "norm separately by D̃_U (as the paper does on the sphere), fewer fields, "
                "the skew part alone or a larger N_f were measured (issue 24's note) and "
                "do not change this."),
            Summary(
                "Figure 9: geodesic fields on the Oloid", "fig09_oloid_geodesic",
                ("field", "smoothness", "norm_weight", "window_curvature",
                 "median_window_curvature", "norm_deviation", "iterations", "floor_ratio"),
                "The paper minimises the as-gradient energy alone, which vanishes on "
                "every gradient field; the plain minimisers' flow lines bend because \\|V\\| "
                "varies across them (for a gradient field ∇_V V = ½∇\\|V\\|²). Pottmann et "
                "al.'s geodesic fields are gradients of constant norm, so "
                "``design.constant_norm_fields`` adds μ·dist²(V, {\\|V\\| = c}) and "
                "alternates the pointwise renormalisation with one linear solve. "
                "``floor_ratio`` is the windowed geodesic curvature over the exact "
                "rulings' on this mesh (the floor); a large μ buys norm with curl, so "
                "the curvature rises again past the best weight."),
            Summary(
                "Figures 14–16: vortices", "fig14_16_vortices",
                ("run", "kind", "n_faces", "n_vector", "n_scalar", "t_end",
                 "energy_ratio_min", "enstrophy_ratio_end", "separation_min",
                 "separation_max", "side_ratio_min", "side_ratio_end", "cores_min",
                 "merges", "separations"),
                "Vortex cores are tracked as distinct vorticity maxima "
                "(``covder.fluids.track_cores``), so a merge shows as fewer cores and a "
                "side ratio of 0. The triangle's merges come from the ground: where the "
                "bunny's flank bends the triangle stretches and two wide cores overlap "
                "into one maximum, and as it turns on they part (``merges``, "
                "``separations``). The colliding pairs on the flank swap partners but "
                "have no room to turn by 90°: the new pairs need about three separations "
                "of flat ground; on the unit sphere (the control) the same "
                "configuration turns by 90° (``fig16_colliding_pairs_sphere``)."),
            Summary(
                "Section 5.1: invariance", "invariance",
                ("deformation", "surface", "faces", "h", "construction", "gradient",
                 "n_scalar", "quantity", "change"),
                "Rigid motions (the mesh rotated and shifted, every basis recomputed on "
                "the moved mesh) and an isometric bending (a flat strip folded onto a "
                "polygonal cylinder, every triangle congruent). The paper expects a loss "
                "of invariance with a truncated basis under rigid motions; it does not "
                "occur here, since the scalar eigenbasis is intrinsic and projecting the "
                "ambient components on it commutes with the rotation (what is left is "
                "the eigensolver's round-off). Under bending the averaging A leaves a "
                "first-order change at full resolution that vanishes with h, and a "
                "truncated basis's change falls with N_f, as the paper says."),
        )),
}


_MARKUP = re.compile(r"([\\*|`_])")


def _fmt(value) -> str:
    """One table cell: numbers to 4 significant digits (integers whole), NaN blank, text
    with reStructuredText's inline markup characters escaped (``|x|`` is a norm here,
    not a substitution)."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    if isinstance(value, bool | int):
        return str(value)
    if isinstance(value, float):
        return f"{value:.0f}" if value.is_integer() and abs(value) < 1e6 else f"{value:.4g}"
    return _MARKUP.sub(r"\\\1", str(value))


def rst_table(df: pd.DataFrame, *, transpose: bool | None = None) -> str:
    """``df`` as an RST ``csv-table`` (numbers to 4 significant digits, NaN blank); wide
    tables (more than :data:`WIDE` columns, fewer rows than columns) are transposed,
    one column per row of ``df``, unless ``transpose`` says otherwise."""
    if transpose is None:
        transpose = df.shape[1] > WIDE and df.shape[0] < df.shape[1]
    if transpose:
        header = ["", *[f"{i + 1}" for i in range(len(df))]]
        rows = [[_fmt(str(c)), *[_fmt(v) for v in df[c].tolist()]] for c in df.columns]
    else:
        header = [_fmt(str(c)) for c in df.columns]
        rows = [[_fmt(v) for v in row] for row in df.itertuples(index=False)]
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerows([header, *rows])
    body = "\n".join("   " + line for line in buf.getvalue().splitlines())
    return (".. csv-table::\n   :header-rows: 1\n   :class: covder-table\n\n" + body + "\n")


def _provenance(csv_path: Path) -> str:
    side = csv_path.with_suffix(".provenance.json")
    if not side.is_file():
        return "no provenance sidecar"
    record = json.loads(side.read_text())
    git = record.get("git") or {}
    commit = git.get("commit", "")[:10] or "unknown commit"
    dirty = " with uncommitted changes" if git.get("dirty") else ""
    version = (record.get("versions") or {}).get("covder", "?")
    return f"covder {version}, commit ``{commit}``{dirty}, written {record.get('created', '?')}"


def _title(text: str, char: str) -> str:
    return f"{text}\n{char * len(text)}\n"


def _missing(path: str, make: str, single: str) -> str:
    return (f".. note::\n   ``{path}`` is not there yet: ``{make}`` produces it"
            f"{single}, and the next ``make docs`` shows it here.\n")


def _read(tables: Path, stem: str) -> pd.DataFrame | None:
    path = tables / f"{stem}.csv"
    return pd.read_csv(path) if path.is_file() else None


def _missing_table(stem: str, label: str) -> str:
    single = (f" (alone: ``.venv/bin/snakemake --cores all {label}/{stem}.csv``)"
              if label == "results/tables" else "")
    return _missing(f"{label}/{stem}.csv", "make paper", single)


#: RST section underlines, outermost first (a page's title is ``=``)
_LEVELS = "-~^"


def table_section(tables: Path, stem: str, *, label: str = "results/tables",
                  group_by: str | None = None, level: int = 0) -> str:
    """One table's section (its heading underlined with ``_LEVELS[level]``): caption,
    the table (``group_by``: one sub-table per value of that column, in the order they
    first appear), its provenance; or the note saying which target produces it."""
    path = tables / f"{stem}.csv"
    paper, measures = TABLE_CAPTIONS.get(stem, ("", ""))
    out = [_title(f"{stem}.csv", _LEVELS[level])]
    if paper or measures:
        out.append(" ".join(t for t in (paper, measures) if t) + "\n")
    df = _read(tables, stem)
    if df is None:
        out.append(_missing_table(stem, label))
        return "\n".join(out)
    if "config" in df.columns:  # the paper table's long config column: the csv has it
        df = df.drop(columns="config")
    if group_by is not None and group_by in df.columns:
        for value, part in df.groupby(group_by, sort=False, dropna=False):
            out.append(_title(_fmt(value) or "(none)", _LEVELS[level + 1]))
            out.append(rst_table(part.drop(columns=group_by).dropna(axis=1, how="all")))
    else:
        out.append(rst_table(df))
    out.append(f"*From* ``{label}/{stem}.csv`` *({_provenance(path)}).*\n")
    return "\n".join(out)


def summary_section(tables: Path, summary: Summary) -> str:
    """One :class:`Summary`: its heading and text, then its rows and columns of the
    table, rendered now; or the note naming the target when the table (or every row or
    column it asks for) is not there."""
    out = [_title(summary.title, "-"), summary.text + "\n"]
    df = _read(tables, summary.stem)
    if df is None:
        out.append(_missing_table(summary.stem, "results/tables"))
        return "\n".join(out)
    for column, values in summary.rows:
        if column in df.columns:
            df = df[df[column].isin(values)]
    for column in summary.require:
        if column in df.columns:
            df = df[df[column].notna()]
    columns = [c for c in summary.columns if c in df.columns]
    if df.empty or not columns:
        out.append(f".. note::\n   ``results/tables/{summary.stem}.csv`` has none of these "
                   f"rows or columns (the run's configuration has none; ``make paper`` "
                   f"runs the full set).\n")
        return "\n".join(out)
    out.append(rst_table(df[columns], transpose=False))
    out.append(f"*From* ``results/tables/{summary.stem}.csv`` "
               f"*({_provenance(tables / f'{summary.stem}.csv')}).*\n")
    return "\n".join(out)


def render_page(page: Page, tables: str | os.PathLike) -> str:
    """The RST of one table page, from the tables in the folder ``tables``: the
    introduction, the summaries, then each table in full."""
    tables = Path(tables)
    groups = dict(page.group)
    parts = [_title(page.title, "="), page.intro + "\n"]
    parts += [summary_section(tables, s) for s in page.summaries]
    if page.summaries and page.tables:
        parts.append(_title("The tables in full", "-"))
    level = 1 if page.summaries and page.tables else 0
    parts += [table_section(tables, stem, group_by=groups.get(stem), level=level)
              for stem in page.tables]
    return "\n".join(parts)


def jobs_table(benchmarks: str | os.PathLike) -> pd.DataFrame | None:
    """The workflow's jobs per rule, from Snakemake's ``benchmark:`` files
    (``results/benchmarks/<rule>/….tsv``): jobs, wall seconds (total and the longest
    job), CPU seconds and the largest resident memory (MB), the rules with the most
    wall time first and a total row last; None when there are no such files."""
    rows = []
    for path in sorted(Path(benchmarks).glob("*/**/*.tsv")):
        df = pd.read_csv(path, sep="\t")
        if not df.empty and "s" in df.columns:
            rule = path.relative_to(benchmarks).parts[0]
            rows.append({"rule": rule, "s": float(df["s"].iloc[-1]),
                         "cpu_time": float(df.get("cpu_time", pd.Series([math.nan])).iloc[-1]),
                         "max_rss": float(df.get("max_rss", pd.Series([math.nan])).iloc[-1])})
    if not rows:
        return None
    jobs = pd.DataFrame(rows)
    out = jobs.groupby("rule").agg(jobs=("s", "size"), wall_s=("s", "sum"),
                                   longest_s=("s", "max"), cpu_s=("cpu_time", "sum"),
                                   max_rss_mb=("max_rss", "max"))
    out = out.sort_values("wall_s", ascending=False).reset_index()
    total = {"rule": "all rules", "jobs": int(out["jobs"].sum()),
             "wall_s": out["wall_s"].sum(), "longest_s": out["longest_s"].max(),
             "cpu_s": out["cpu_s"].sum(), "max_rss_mb": out["max_rss_mb"].max()}
    return pd.concat([out, pd.DataFrame([total])], ignore_index=True)


def jobs_section(benchmarks: str | os.PathLike) -> str:
    """The speed page's section on ``make paper``'s own cost (:func:`jobs_table`), or
    the note naming the target that writes the benchmark files."""
    parts = [_title("The workflow's jobs", "-"),
             "What each rule of the last ``make paper`` cost, summed over its jobs from "
             "Snakemake's ``benchmark:`` files. The wall times depend on the machine's "
             "load while the run went (jobs run two at a time on two cores): compare runs "
             "by their CPU seconds, or time two versions in one sitting.\n"]
    table = jobs_table(benchmarks)
    if table is None:
        parts.append(_missing("results/benchmarks/", "make paper", ""))
    else:
        parts += [rst_table(table, transpose=False),
                  "*From* ``results/benchmarks/*/*.tsv``.\n"]
    return "\n".join(parts)


def bench_page(bench: str | os.PathLike, images: str | os.PathLike | None = None,
               benchmarks: str | os.PathLike | None = None) -> str:
    """The speed page: every ``covder bench`` table in ``bench`` (``results/bench``) with
    its heading, ``scaling.png`` (copied into ``images``, the page's folder) and, given
    ``benchmarks`` (``results/benchmarks``), the workflow's own job times."""
    bench = Path(bench)
    parts = [_title("Speed and memory", "="),
             "The benchmarks of ``make bench`` (``covder bench``; ``covder bench --help`` "
             "lists the tasks): covder against adobe-lagrange and potpourri3d and against "
             "the textbook calls, one process per measurement, with peak memory. The "
             "method (timers, repeats, memory, machine) is in ``results/bench/README.md`` "
             "beside the tables and in :mod:`covder.tools.bench`.\n"]
    found = False
    for key, title in BENCH_TITLES.items():
        path = bench / f"{key}.csv"
        parts.append(_title(title, "-"))
        if path.is_file():
            found = True
            parts.append(rst_table(pd.read_csv(path)))
            parts.append(f"*From* ``results/bench/{key}.csv``.\n")
        else:
            parts.append(_missing(f"results/bench/{key}.csv", "make bench",
                                  f" (alone: ``covder bench --tasks {key}``)"))
    scaling = bench / "scaling.png"
    if found and scaling.is_file() and images is not None:
        shutil.copy2(scaling, Path(images) / "scaling.png")
        parts += [_title("Scaling", "-"), ".. image:: scaling.png\n   :width: 100%\n"]
    if benchmarks is not None:
        parts.append(jobs_section(benchmarks))
    return "\n".join(parts)


def views_page(views: str | os.PathLike, copy_to: str | os.PathLike | None = None) -> str:
    """The interactive figures: each view of ``results/views`` linked (and copied into
    ``copy_to``, served as ``views/`` at the site's root), or a note saying how to
    build it."""
    views = Path(views)
    parts = [_title("Interactive figures", "="),
             "Self-contained HTML pages of the fields on the meshes: turn and zoom with "
             "the mouse, \\|V\\| in colour, arrows along the field, and a slider (with play) "
             "over the transport's and the vortex run's saved frames or the design's "
             "fields. plotly.js is embedded, so each page opens offline and can be sent "
             "as one file. They are drawn from the experiments' saved arrays "
             "(``covder.plots.interactive``, rules in ``workflow/rules/views.smk``); any "
             "vortex run of Figures 14–16 has one on demand "
             "(``.venv/bin/snakemake --cores 1 results/views/fig14_torus_pair.html``).\n"]
    for product in PRODUCTS["Interactive views"]:
        name = Path(product).name
        path = views / name
        parts.append(_title(Path(product).stem, "-"))
        if path.is_file():
            if copy_to is not None:
                dest = Path(copy_to)
                dest.mkdir(parents=True, exist_ok=True)
                shutil.copy2(path, dest / name)
            size = path.stat().st_size / 1e6
            parts.append(f"`Open {name} <../views/{name}>`__ ({size:.1f} MB).\n")
        else:
            parts.append(_missing(f"results/{product}", "make paper",
                                  f" (alone: ``.venv/bin/snakemake --cores all "
                                  f"results/{product}``)"))
    return "\n".join(parts)


def api_names() -> dict[str, list[str]]:
    """The public API by section: ``"covder"`` -> the top-level names that are not
    modules, then each module path of ``covder.__all__`` (``"covder.fluids"``, …) -> its
    ``__all__`` (or its public names defined there, for a module without one)."""
    import covder

    top, modules = [], []
    for name in covder.__all__:
        if name.startswith("_"):
            continue
        value = getattr(covder, name)
        (modules if isinstance(value, type(covder)) else top).append(name)
    out = {"covder": top}
    for name in modules:
        mod = importlib.import_module(f"covder.{name}")
        names = getattr(mod, "__all__", None)
        if names is None:
            names = [n for n, v in vars(mod).items() if not n.startswith("_")
                     and getattr(v, "__module__", None) == mod.__name__]
        out[f"covder.{name}"] = list(names)
    return out


def api_page(sections: dict[str, Sequence[str]] | None = None) -> str:
    """The API reference's RST: per section an ``autosummary`` with a page per name."""
    sections = api_names() if sections is None else sections
    parts = [_title("API reference", "="),
             "Generated from the docstrings of every public name: the top-level names of "
             "``covder``, then each module path of the public API (the modules' layered "
             "homes are given on each page). ``import covder`` is light; names load on "
             "first use.\n"]
    home = _module_homes(sections)
    for section, names in sections.items():
        if not names:
            continue
        parts.append(_title(f"``{section}``", "-"))
        if section != "covder":
            parts.append(f".. automodule:: {section}\n   :no-members:\n   :no-index:\n")
        parts.append(f".. currentmodule:: {section}\n")
        own = [n for n in names if (section, n) not in home]
        if own:
            parts.append(_autosummary(own, toctree=True))
        elsewhere = [f"~{home[section, n]}.{n}" for n in names if (section, n) in home]
        if elsewhere:  # the same objects, documented on their module's page
            parts.append("Documented under their module paths:\n")
            parts.append(_autosummary(elsewhere, toctree=False))
    return "\n".join(parts)


def _autosummary(entries: Sequence[str], *, toctree: bool) -> str:
    options = "   :toctree: generated\n" if toctree else ""
    return (".. autosummary::\n" + options + "   :nosignatures:\n\n"
            + "\n".join(f"   {e}" for e in entries) + "\n")


def _module_homes(sections: dict[str, Sequence[str]]) -> dict[tuple[str, str], str]:
    """(``"covder"``, name) -> the module section (relative to covder: ``"mesh"``) that
    documents the same object, for the top-level names that a module section also
    lists: each object gets one page (two would describe it twice)."""
    import covder

    out = {}
    for name in sections.get("covder", ()):
        obj = getattr(covder, name)
        for section, names in sections.items():
            if section != "covder" and name in names:
                mod = importlib.import_module(section)
                if getattr(mod, name, None) is obj:
                    out["covder", name] = section.removeprefix("covder.")
                    break
    return out


def _removed_keywords(func) -> list[tuple[str, str]]:
    """(keyword, what replaces it) of every ``covder.core.checks.removed_keywords``
    wrapper around ``func`` (read from the wrappers' closures: the messages a call with
    the keyword raises)."""
    out = []
    while callable(func):
        try:
            free = inspect.getclosurevars(func).nonlocals
        except TypeError:
            break
        if not ("replacements" in free and "func" in free):
            break
        out += list(free["replacements"].items())
        func = free["func"]
    return out


def removed_names() -> pd.DataFrame:
    """Every removed keyword and name of the public API and what replaces it, read from
    the library itself (the messages it raises), so the documentation's list cannot
    drift from the code: one row per removed keyword or name, with the public callables
    that refuse it (``where``) and the replacement's text."""
    import covder

    rows: dict[tuple[str, str], list[str]] = {}
    seen = set()

    def visit(qual: str, obj) -> None:
        func = getattr(obj, "__func__", obj)
        if id(func) in seen:
            return
        seen.add(id(func))
        for key, text in _removed_keywords(func):
            rows.setdefault((f"{key}=", text), []).append(qual.removesuffix(".__init__"))

    for section, names in api_names().items():
        mod = importlib.import_module(section)
        for name in names:
            obj = getattr(mod, name)
            visit(f"{section}.{name}", obj)
            if inspect.isclass(obj):
                for attr, member in vars(obj).items():
                    if not attr.startswith("_") or attr == "__init__":
                        visit(f"{section}.{name}.{attr}", member)
        # a module path's removed names are its layered home's (its __getattr__ raises)
        home = (covder if section == "covder" else
                importlib.import_module(covder.MODULES[section.removeprefix("covder.")]))
        removed = getattr(home, "REMOVED", None)
        if isinstance(removed, dict):
            for name, text in removed.items():
                rows.setdefault((f"{section}.{name}", text), []).append("")
    return pd.DataFrame([{"removed": key, "where": ", ".join(w for w in where if w),
                          "replacement": text} for (key, text), where in rows.items()])


def removed_page() -> str:
    """The removed keywords and names (:func:`removed_names`) as an RST list-table, to
    be included by docs/discretisations.rst."""
    df = removed_names()
    lines = [".. list-table::", "   :header-rows: 1", "   :widths: 18 32 50", "",
             "   * - removed", "     - refused by", "     - what replaces it"]
    for row in df.itertuples(index=False):
        where = (", ".join(f"``{w}``" for w in row.where.split(", ")) if row.where
                 else "the name (an ``AttributeError``)")
        lines += [f"   * - ``{row.removed}``", f"     - {where}",
                  f"     - {_fmt(row.replacement)}"]
    return "\n".join(lines) + "\n"


_SECTION = re.compile(r"^\s*(Parameters|Returns|Yields|Raises|Examples|Notes|See Also|"
                      r"Attributes|References)\s*\n\s*-{3,}\s*$", re.MULTILINE)


def numpy_sections(doc: str | None) -> dict[str, str]:
    r"""The numpy-style sections of a docstring (``"Parameters"``, ``"Examples"``, …) ->
    their text.

    Examples
    --------
    >>> numpy_sections("Sum.\n\nReturns\n-------\nint\n    The sum.")
    {'Returns': '\nint\n    The sum.'}
    """
    if not doc:
        return {}
    doc = inspect.cleandoc(doc)
    marks = list(_SECTION.finditer(doc))
    return {m.group(1): doc[m.end():marks[i + 1].start() if i + 1 < len(marks) else None]
            for i, m in enumerate(marks)}


def docstring_coverage() -> pd.DataFrame:
    """One row per public object of :func:`api_names` (each object once, by its first
    public name): its kind and which of the numpy sections ``Parameters``, ``Returns``
    and ``Examples`` its docstring has (``Returns`` also counts ``Yields``; a class's
    ``Parameters`` may sit in ``__init__``), and whether its ``Examples`` hold doctests."""
    rows, seen = [], set()
    for section, names in api_names().items():
        mod = importlib.import_module(section)
        for name in names:
            obj = getattr(mod, name)
            if id(obj) in seen or isinstance(obj, (int, float, str, tuple, dict, frozenset)):
                continue
            seen.add(id(obj))
            doc = inspect.getdoc(obj) or ""
            parts = numpy_sections(doc)
            if inspect.isclass(obj):
                parts = {**numpy_sections(inspect.getdoc(obj.__init__)), **parts}
            kind = ("class" if inspect.isclass(obj) else "function" if callable(obj)
                    else "data")
            rows.append({"name": f"{section}.{name}", "kind": kind, "docstring": bool(doc),
                         "parameters": "Parameters" in parts,
                         "returns": "Returns" in parts or "Yields" in parts,
                         "examples": "Examples" in parts,
                         "doctest": ">>>" in parts.get("Examples", "")})
    return pd.DataFrame(rows)


def _write(path: Path, text: str) -> None:
    """Write ``text`` unless the file already holds it (Sphinx rebuilds what changed)."""
    if path.is_file() and path.read_text() == text:
        return
    with atomic_path(path) as tmp:
        Path(tmp).write_text(text)


def write_pages(results: str | os.PathLike, out: str | os.PathLike, *,
                pages: Iterable[str] | None = None) -> list[Path]:
    """Render every generated page into the folder ``out`` from the results folder
    ``results`` (its ``tables/``, ``bench/`` and ``views/``; missing ones give notes):
    the :data:`PAGES`, ``speed.rst``, ``interactive.rst`` (views copied to
    ``out/extra/views``: docs/conf.py serves ``out/extra`` at the site's root) and
    ``api.rst``. The paths written."""
    results, out = Path(results), Path(out)
    (out / "extra").mkdir(parents=True, exist_ok=True)
    written = []
    for key in (pages if pages is not None else PAGES):
        written.append(out / f"{key}.rst")
        _write(written[-1], render_page(PAGES[key], results / "tables"))
    for name, text in (("speed", bench_page(results / "bench", out, results / "benchmarks")),
                       ("interactive", views_page(results / "views", out / "extra" / "views")),
                       ("api", api_page())):
        written.append(out / f"{name}.rst")
        _write(written[-1], text)
    # included by discretisations.rst, not a page of its own (hence not .rst)
    written.append(out / "removed_names.inc")
    _write(written[-1], removed_page())
    return written
