"""The smoothest tangent vector field on your own mesh, for ParaView and as a picture.
===================================================================================

The minimiser of the Dirichlet energy ∫‖∇V‖² / ∫|V|² over a reduced VectorBasis
(covder.design.smoothest_fields). Writes smoothest.vtu (the mesh with the field as cell
data ``smoothest`` and its norm ``norm``: open it in ParaView, Glyph filter) and
smoothest.png, and prints the field's energy (1 / length²; 1 on the unit sphere).

Usage::

    python examples/smoothest_field.py [MESH] [--out DIR] [--size N] [--energy E]

MESH is any closed triangle mesh pymeshlab reads; by default covder.shapes.torus(2)
(3,328 faces). The energy is "pointwise" (the paper's reduced Jacobian) or "bochner"
(for raw scans with obtuse triangles, where the pointwise one finds spurious modes);
"auto" picks bochner when the basis is P1 (covder's choice on such meshes) on a sphere-
like (genus 0) surface. Needs covder[plots] for the picture.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

import covder
from covder.design import bochner_energy_matrices, energy_matrices, smoothest_fields
from covder.plots.base import colorbar, plot_face_field, save_figure


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.partition("\n")[0])
    parser.add_argument("mesh", nargs="?", help="a closed triangle mesh (default: a torus)")
    parser.add_argument("--out", help="output directory (default: a new temporary one)")
    parser.add_argument("--size", type=int, default=40, help="fields in the basis, N_D")
    parser.add_argument("--energy", choices=("auto", "pointwise", "bochner"), default="auto",
                        help="the energy form; auto: Bochner for a genus-0 P1 basis (raw "
                             "scans), pointwise otherwise")
    args = parser.parse_args(argv)
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="covder-smoothest-"))
    out.mkdir(parents=True, exist_ok=True)

    mesh = covder.load_mesh(args.mesh) if args.mesh else covder.shapes.torus(2)
    basis = covder.VectorBasis(mesh, args.size, n_scalar=min(60, mesh.n_faces))
    energy = args.energy
    if energy == "auto":
        energy = "bochner" if basis.construction == "p1" and mesh.genus == 0 else "pointwise"
    forms = bochner_energy_matrices(basis) if energy == "bochner" else energy_matrices(basis)
    fields, energies = smoothest_fields(basis, 1, energies=forms)
    V = fields[0]  # (m, 3), ∫|V|² = 1

    vtu = out / "smoothest.vtu"
    covder.export.save_fields(vtu, mesh, cell_data={"smoothest": V,
                                                    "norm": np.linalg.norm(V, axis=1)})
    fig = Figure(figsize=(5.5, 5.5))
    ax = fig.add_subplot(projection="3d")
    mappable = plot_face_field(ax, mesh.vertices, mesh.faces, V,
                               title=f"smoothest field, energy {energies[0]:.4g}")
    colorbar(fig, mappable, ax, label="|V|")
    picture = out / "smoothest.png"
    save_figure(fig, picture, dpi=110)

    print(f"mesh: {mesh.n_faces} faces, genus {mesh.genus}, basis: {basis.construction}, "
          f"N_D = {args.size}, energy: {energy}")
    print(f"smoothest field energy: {energies[0]:.6g}")
    print(f"wrote {vtu}")
    print(f"wrote {picture}")


if __name__ == "__main__":
    main()
