"""The tables page of the Snakemake report (``make report`` → ``results/report.html``).

Snakemake's report shows the figures with their captions (``workflow/report/*.rst``);
this module renders every results table into one HTML page for it: the paper-vs-ours
table first, then each experiment's table with a caption saying what the paper shows
and what the table measures, and the provenance (covder version, git commit, library
versions, the config values) read from the table's ``.provenance.json`` sidecar.
"""

from __future__ import annotations

import html
import json
import os
from collections.abc import Iterable
from pathlib import Path

import pandas as pd

from covder.core.io import atomic_path
from covder.tools.provenance import sidecar_path

__all__ = ["TABLE_CAPTIONS", "render_tables_html"]

#: table stem -> (what the paper shows, what the table measures)
TABLE_CAPTIONS: dict[str, tuple[str, str]] = {
    "paper_vs_ours": (
        "Every number the paper states or plots, and its qualitative claims as numbers.",
        "One row per claim: the paper's value, the analytic value where one exists, ours, "
        "the peers' (potpourri3d, adobe-lagrange) where run, and the configuration; rows "
        "marked 'beyond the paper' measure the paper's future-work items."),
    "rough_meshes": (
        "Beyond the paper (issue 12): the paper's bases assume well-shaped triangles.",
        "Per badly shaped sphere or ellipsoid: its quality (obtuse faces, non-Delaunay "
        "edges, smallest angle) and, per basis construction (Hodge, the default P1) and "
        "peer, the transport, covariant-derivative, design, connection-spectrum and "
        "steady-state errors against the analytic answers."),
    "open_surfaces": (
        "Beyond the paper (issue 15): the paper treats closed surfaces only.",
        "Per open surface: its boundary loops; Neumann and Dirichlet eigenvalue errors, "
        "transport, Killing energy, connection spectrum and steady residual against the "
        "analytic answers; the wall-bounded Euler flow's energy drift and wall flux; the "
        "open scan's design energies and face-to-face variation."),
    "fig02_geodesic_parallels": (
        "Figure 2: on a surface of revolution the unit field e_φ has ∇_U U = 0 exactly on "
        "the geodesic parallels.",
        "Mean ‖∇̃_U U‖ on and away from the parallels, ours vs exact, and the RMSE."),
    "fig03_sphere_convergence": (
        "Figure 3: the RMSE of ∇̃_U V against the analytic covariant derivative on unit "
        "spheres decreases polynomially with the mesh size h.",
        "RMSE and relative RMSE per sphere level, field pair and N_f, with the slope."),
    "fig03_slopes": ("Figure 3: log-log convergence slopes.",
                     "Fitted slope per field pair and N_f, and the finest RMSE."),
    "fig04_ellipsoid_properties": (
        "Figure 4: Properties 3-7 of a covariant derivative (linearity, Leibniz rules, "
        "metric compatibility, torsion-freeness) converge on ellipsoids.",
        "RMSE of each property's defect per ellipsoid level, with the slope."),
    "fig04_slopes": ("Figure 4: convergence slopes of Properties 4-7.",
                     "Fitted slope per property and the finest RMSE."),
    "fig05_killing": (
        "Figure 5: as-Killing-as-possible fields: exact rotations on surfaces of "
        "revolution, approximate ones elsewhere.",
        "Killing energy of the smallest fields, and its ratio to a random field's."),
    "fig06_transport": (
        "Figure 6: parallel transport exp(t∇̃_U) of U along itself on the unit sphere "
        "against the exact answer.",
        "Angle error vs N_D, the best angle error in the basis, the norm ratio, expm vs "
        "expm_multiply agreement and times."),
    "lemma_checks": (
        "Lemma 4 and Section 4: ∇̃_U is antisymmetric for divergence-free U, and "
        "[U, U] = 0.",
        "Skew defect, largest real eigenvalue, bracket residual and null-space checks."),
    "fig07_transport_smoothness": (
        "Figure 7: transport on an irregular sphere along flow lines that merge stays "
        "smooth.",
        "Face variation of U, of the result and of the exact transport; angle error."),
    "fig08_parameterization": (
        "Figure 8: a field V designed to commute with U gives a local parameterization.",
        "Bracket and inner-product energies per λ, in the basis and on the mesh."),
    "fig09_oloid_geodesic": (
        "Figure 9: on the developable Oloid an as-gradient field flows along geodesics "
        "(the rulings).",
        "Energies and the windowed geodesic curvature of the flow lines, rulings included."),
    "fig10_symmetry": ("Figure 10: a symmetry term makes the designed field symmetric.",
                       "Objective, energies and asymmetry per symmetry weight."),
    "fig11_smoothest": ("Figure 11: smoothest fields on the torus and a scan.",
                        "Dirichlet energy and represented fraction of the smallest fields."),
    "fig12_dirichlet_energy": (
        "Figure 12: the smoothest field on the unit sphere: the paper reports 0.9515 (ours) "
        "and 1.0017 (Knöppel et al.); the analytic value is 1.",
        "Smallest energy per level for ours, potpourri3d and adobe-lagrange, and times."),
    "fig12_n_scalar_sweep": ("Figure 12: dependence of the six smallest energies on N_f.",
                             "Energies 0-5 per level and N_f."),
    "fluid_steady_states": (
        "Section 5.3: J∇Y_ℓ and Killing fields are steady states of Euler's equations.",
        "Residual ‖P_curl(∇̃_U U)‖/‖U‖ per level, N_f, field and curl variant."),
    "fluid_steady_slopes": ("Section 5.3: convergence of the steady-state residuals.",
                            "Fitted slopes per field and variant."),
    "fig13_periodic": (
        "Figure 13: a periodic flow on the sphere keeps ≥ 98 % of its energy and its "
        "vorticity histogram.",
        "Energy ratios, histogram distance and wall time per integrator."),
    "fig13_periodic_frames": ("Figure 13: the periodic flow over time.",
                              "Energy, enstrophy and pattern-rotation error per frame."),
    "fig14_16_vortices": (
        "Figures 14-16: point-vortex configurations on a torus and a scan.",
        "Energy and enstrophy ratios, vortex-pair rotation rate and speed per run."),
    # beyond the paper (issue 7)
    "curvature_convergence": (
        "Beyond the paper (future work): the shape operator from the covariant derivative "
        "of the normal field.",
        "Relative RMSE of the principal curvatures against the analytic ones per shape and "
        "level, reduced and full resolution, beside adobe-lagrange's, and times."),
    "curvature_slopes": ("Beyond the paper: convergence of the principal curvatures.",
                         "Fitted slope and finest relative RMSE per shape and method."),
    "connection_spectrum": (
        "Beyond the paper: the connection Laplacian ∇*∇ in the vector basis; on the unit "
        "sphere its spectrum is ℓ(ℓ+1) − 1 with multiplicity 2(2ℓ+1).",
        "The first eigenvalues: analytic, ours, potpourri3d's and adobe-lagrange's, times."),
    "connection_smoothing": ("Beyond the paper: heat-flow smoothing of a noisy field.",
                             "Relative error to the clean field per diffusion time."),
    "fullres_transport": (
        "Beyond the paper: transport with full-resolution sparse operators and "
        "expm_multiply (the paper's 'hat basis'), stabilised.",
        "Angle error and norm ratio of Γ_{U,2π}U per level and method, against the "
        "reduced-basis result, with time and memory."),
    "fullres_slopes": ("Beyond the paper: convergence of the full-resolution transport.",
                       "Fitted slopes per method."),
    "fullres_singularities": (
        "Beyond the paper: transport of fields with many singularities, where a reduced "
        "basis of 300 fields is not enough.",
        "Errors of the reduced and full-resolution transport."),
    "beyond_viscosity": (
        "Beyond the paper: viscosity through the Killing operator of Section 4.2.",
        "Energy, enstrophy, rotation and perturbation parts of the periodic flow per "
        "viscosity, operator and integrator, against the continuum solution."),
    "beyond_viscosity_rates": (
        "Beyond the paper: viscous decay of single modes on the sphere (analytic "
        "ν(ℓ(ℓ+1) − 2) for the deformation operator, νℓ(ℓ+1) for the Hodge one).",
        "Measured and analytic rates per degree, operator and integrator."),
}


def _provenance(csv: Path) -> dict:
    try:
        return json.loads(sidecar_path(csv).read_text())
    except (OSError, ValueError):
        return {}


def _provenance_html(record: dict) -> str:
    if not record:
        return "<p class='prov'>no provenance sidecar</p>"
    git = record.get("git") or {}
    versions = ", ".join(f"{k} {v}" for k, v in (record.get("versions") or {}).items())
    commit = git.get("commit", "unknown")[:12] + (" (dirty)" if git.get("dirty") else "")
    config = html.escape(json.dumps(record.get("config", {}), ensure_ascii=False))
    return (f"<p class='prov'>commit {html.escape(commit)}; {html.escape(versions)}; "
            f"written {html.escape(str(record.get('created', '')))}</p>"
            f"<details><summary>config</summary><pre>{config}</pre></details>")


def render_tables_html(tables: Iterable[str | os.PathLike], out: str | os.PathLike,
                       max_rows: int = 200) -> None:
    """Write one HTML page with every table, its caption and its provenance.

    paper_vs_ours first; captions from :data:`TABLE_CAPTIONS`. Long tables show
    ``max_rows`` rows (the csv has all).

    Parameters
    ----------
    tables : iterable of path
        The csv files.
    out : str or os.PathLike
        The page written.
    max_rows : int, optional

    Returns
    -------
    None

    Examples
    --------
    >>> import os, tempfile
    >>> import pandas as pd
    >>> from covder.tools.report import render_tables_html
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     csv = os.path.join(tmp, "fig03_sphere_convergence.csv")
    ...     pd.DataFrame({"level": [1], "rmse": [0.1]}).to_csv(csv, index=False)
    ...     render_tables_html([csv], os.path.join(tmp, "tables.html"))
    ...     "fig03_sphere_convergence" in open(os.path.join(tmp, "tables.html")).read()
    True
    """
    paths = sorted((Path(p) for p in tables), key=lambda p: (p.stem != "paper_vs_ours", p.stem))
    parts = ["<html><head><meta charset='utf-8'><style>"
             "body{font-family:sans-serif;font-size:13px} table{border-collapse:collapse}"
             "td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}"
             ".prov{color:#666;font-size:11px}</style></head><body>",
             "<h1>covder: tables</h1>"]
    for p in paths:
        df = pd.read_csv(p)
        shown, extra = (df.head(max_rows), len(df) - max_rows) if len(df) > max_rows else (df, 0)
        paper, ours = TABLE_CAPTIONS.get(p.stem, ("", f"{p.name}: see the docs' Results page."))
        parts.append(f"<h2 id='{html.escape(p.stem)}'>{html.escape(p.name)}</h2>")
        parts.append(f"<p><b>Paper:</b> {html.escape(paper)} <b>Measured:</b> "
                     f"{html.escape(ours)}</p>" if paper else f"<p>{html.escape(ours)}</p>")
        parts.append(shown.to_html(index=False, float_format=lambda v: f"{v:.6g}",
                                   na_rep="", border=0))
        if extra:
            parts.append(f"<p>… {extra} more rows in {html.escape(p.name)}</p>")
        parts.append(_provenance_html(_provenance(p)))
    parts.append("</body></html>")
    with atomic_path(out) as tmp:
        Path(tmp).write_text("\n".join(parts), encoding="utf-8")
