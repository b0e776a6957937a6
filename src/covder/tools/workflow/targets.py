"""The one list of what the workflow builds: every figure, table, animation and
interactive view of ``snakemake`` (rule all), by figure or study.

Paths are relative to the results folder (config ``results``: ``results/`` for the paper,
``results/smoke/`` for config/smoke.yaml). Every table (``tables/*.csv``) also gets its
provenance sidecar (``tables/*.provenance.json``), which :func:`all_targets` adds. The
Snakefile's rule all, the paper-vs-ours table's inputs, the tests and README's table of
targets (checked by :func:`readme_targets`) all read this list.
"""

from __future__ import annotations

import re

__all__ = ["PRODUCTS", "VORTEX_RUNS", "products", "all_targets", "paper_table_inputs",
           "readme_targets", "sidecar"]

#: The vortex experiments of Figures 14-16 (config ``fluids.vortices``), one GIF each.
VORTEX_RUNS = ("fig14_torus_pair", "fig15_scan_pair", "fig16_colliding_pairs",
               "fig16_colliding_pairs_sphere", "fig16_triangle", "fig16_triangle_merge",
               "fig16_triangle_paper")

#: Figure or study -> its products (figures, tables, animations), relative to the
#: results folder. Tables listed here get a provenance sidecar too.
PRODUCTS: dict[str, tuple[str, ...]] = {
    "Figure 2": ("figures/fig02_geodesic_parallels.png", "tables/fig02_geodesic_parallels.csv"),
    "Figure 3": ("figures/fig03_sphere_convergence.png", "tables/fig03_sphere_convergence.csv",
                 "tables/fig03_slopes.csv"),
    "Figure 4": ("figures/fig04_ellipsoid_properties.png",
                 "tables/fig04_ellipsoid_properties.csv", "tables/fig04_slopes.csv"),
    "Figure 5": ("figures/fig05_killing.png", "tables/fig05_killing.csv"),
    "Figure 6": ("figures/fig06_parallel_transport.png", "tables/fig06_transport.csv",
                 "tables/lemma_checks.csv"),
    "Figure 7": ("figures/fig07_irregular_transport.png",
                 "tables/fig07_transport_smoothness.csv"),
    "Figure 8": ("figures/fig08_local_parameterization.png",
                 "tables/fig08_parameterization.csv"),
    "Figure 9": ("figures/fig09_oloid.png", "tables/fig09_oloid_geodesic.csv"),
    "Figure 10": ("figures/fig10_symmetry.png", "tables/fig10_symmetry.csv"),
    "Figure 11": ("figures/fig11_smoothest.png", "tables/fig11_smoothest.csv"),
    "Figure 12": ("figures/fig12_sphere.png", "tables/fig12_dirichlet_energy.csv",
                  "tables/fig12_n_scalar_sweep.csv"),
    "Fluid steady states": ("figures/fluid_steady_states.png", "tables/fluid_steady_states.csv",
                            "tables/fluid_steady_slopes.csv"),
    "Figure 13": ("figures/fig13_periodic.png", "animations/fig13_periodic.gif",
                  "tables/fig13_periodic.csv", "tables/fig13_periodic_frames.csv"),
    "Figures 14-16": ("figures/fig14_torus_pair.png", "figures/fig15_scan_pair.png",
                      "figures/fig16_vortex_structures.png", "tables/fig14_16_vortices.csv",
                      *(f"animations/{run}.gif" for run in VORTEX_RUNS)),
    "Shape operator": ("figures/beyond_shape_operator.png",
                       "tables/curvature_convergence.csv", "tables/curvature_slopes.csv"),
    "Connection Laplacian": ("figures/beyond_connection_laplacian.png",
                             "tables/connection_spectrum.csv",
                             "tables/connection_smoothing.csv"),
    "Full-resolution transport": ("figures/beyond_fullres_transport.png",
                                  "tables/fullres_transport.csv", "tables/fullres_slopes.csv",
                                  "tables/fullres_singularities.csv"),
    "Viscosity": ("figures/beyond_viscosity.png", "tables/beyond_viscosity.csv",
                  "tables/beyond_viscosity_rates.csv"),
    "Rough meshes": ("figures/rough_meshes.png", "tables/rough_meshes.csv"),
    "Open surfaces": ("figures/open_surfaces.png", "tables/open_surfaces.csv"),
    "Section 5.1 invariance": ("figures/invariance.png", "tables/invariance.csv"),
    "Interactive views": ("views/fig06_parallel_transport.html", "views/fig11_smoothest.html",
                          "views/fig15_scan_pair.html", "views/open_surfaces.html"),
    "Paper vs ours": ("tables/paper_vs_ours.csv", "tables/paper_vs_ours.md",
                      "report/tables.html"),
}

#: The products of the paper-vs-ours table and the report's tables page (they read
#: every other table).
_PAPER_TABLE = "Paper vs ours"


def sidecar(table: str) -> str:
    """The provenance sidecar of a table path: ``tables/x.csv`` -> ``tables/x.provenance.json``.

    Parameters
    ----------
    table : str

    Returns
    -------
    str

    Examples
    --------
    >>> from covder.tools.workflow import sidecar
    >>> sidecar("tables/x.csv")
    'tables/x.provenance.json'
    """
    return re.sub(r"\.csv$", ".provenance.json", table)


def products(*groups: str) -> list[str]:
    """The products of ``groups`` (keys of :data:`PRODUCTS`; none: all), without sidecars.

    Parameters
    ----------
    *groups : str
        Keys of :data:`PRODUCTS`.

    Returns
    -------
    list of str
        Paths relative to the results folder.

    Examples
    --------
    >>> from covder.tools.workflow import products
    >>> products()[:2]
    ['figures/fig02_geodesic_parallels.png', 'tables/fig02_geodesic_parallels.csv']
    """
    unknown = set(groups) - set(PRODUCTS)
    if unknown:
        raise KeyError(f"unknown product group(s) {sorted(unknown)}; known: {list(PRODUCTS)}")
    return [p for g in (groups or PRODUCTS) for p in PRODUCTS[g]]


def all_targets(root: str = "results") -> list[str]:
    """Every target of rule all under ``root``: the products and each table's sidecar.

    Parameters
    ----------
    root : str, optional
        The results folder.

    Returns
    -------
    list of str

    Examples
    --------
    >>> from covder.tools.workflow import all_targets, products
    >>> targets = all_targets("out")
    >>> "out/tables/fig02_geodesic_parallels.provenance.json" in targets
    True
    >>> len(targets) > len(products())
    True
    """
    out = []
    for p in products():
        out.append(p)
        if p.startswith("tables/") and p.endswith(".csv"):
            out.append(sidecar(p))
    return [f"{root}/{p}" for p in out]


def paper_table_inputs(root: str = "results") -> list[str]:
    """Every table the paper-vs-ours table and the report's tables page read.

    All of them but the paper-vs-ours table's own.

    Parameters
    ----------
    root : str, optional
        The results folder.

    Returns
    -------
    list of str
        csv paths.

    Examples
    --------
    >>> from covder.tools.workflow import paper_table_inputs
    >>> tables = paper_table_inputs()
    >>> tables[0], any("paper_vs_ours" in t for t in tables)
    ('results/tables/fig02_geodesic_parallels.csv', False)
    """
    own = set(PRODUCTS[_PAPER_TABLE])
    return [f"{root}/{p}" for p in products() if p.startswith("tables/")
            and p.endswith(".csv") and p not in own]


# a backticked full path into one of the product folders, without placeholders or globs
_README_PATH = re.compile(r"`(results/(?:figures|tables|animations|report|views)/[\w.-]+)`")


def readme_targets(text: str) -> set[str]:
    """The products a README names, written out in full in backticks.

    Every backticked ``results/figures/…``, ``results/tables/…``, ``results/animations/…``,
    ``results/report/…`` or ``results/views/…`` path (paths with ``*``, ``{…}`` or
    ``<…>`` are not read). README's table of targets names each product this way, so the
    tests can compare it with :func:`products`.

    Parameters
    ----------
    text : str
        The README's text.

    Returns
    -------
    set of str

    Examples
    --------
    >>> from covder.tools.workflow import readme_targets
    >>> readme_targets("`results/figures/fig03_sphere_convergence.png` and `results/tables/*.csv`")
    {'results/figures/fig03_sphere_convergence.png'}
    """
    return set(_README_PATH.findall(text))
