"""Parallel transport of a vector field on a scanned surface (eq. 12 of Azencot et al.).
=====================================================================================

A constant direction V, projected onto the scan's faces, is carried for a time t along
the flow of U = J∇h, the rotated gradient of the height h (on a surface of revolution,
the rotation about the up axis): Γ_{U,t}(V) = exp(t ∇̃_U) V in a reduced VectorBasis.
Writes transport.png (V as the basis sees it, and its transport) and prints the L²
norms: U is divergence-free, so the transport keeps ∫|V|² and their ratio is close to 1.

Usage::

    python examples/scan_transport.py [MESH] [--out DIR] [--size N] [--time T] [--up AXIS]

MESH is any closed triangle mesh pymeshlab reads (.ply, .obj, .off, .stl, ...); by
default pymeshlab's Stanford bunny scan (56,172 faces, y up). Needs covder[plots].
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

import covder
from covder.plots.base import colorbar, plot_face_field, save_figure


def l2_norm(mesh: covder.Mesh, X: np.ndarray) -> float:
    """√∫|X|² of a face field (m, 3)."""
    return float(np.sqrt(np.sum(mesh.face_areas * np.sum(X * X, axis=1))))


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.partition("\n")[0])
    parser.add_argument("mesh", nargs="?", help="a closed triangle mesh (default: the bunny)")
    parser.add_argument("--out", help="output directory (default: a new temporary one)")
    parser.add_argument("--size", type=int, default=30, help="fields in the basis, N_D")
    parser.add_argument("--time", type=float, default=np.pi / 2, help="flow time t")
    parser.add_argument("--up", choices="xyz", default="y", help="the mesh's up axis")
    args = parser.parse_args(argv)
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="covder-transport-"))
    out.mkdir(parents=True, exist_ok=True)

    mesh = covder.load_mesh(args.mesh) if args.mesh else covder.shapes.sample_scan("bunny")
    # a small basis keeps this fast; the scalar basis N_f of ∇̃_U is twice its size
    basis = covder.VectorBasis(mesh, args.size, n_scalar=min(2 * args.size, mesh.n_faces))

    up = "xyz".index(args.up)
    # U = J∇h = n × ∇h: face gradient of the piecewise-linear height, turned by π/2
    grad_h = (covder.dec.p1_gradient(mesh) @ mesh.vertices[:, up]).reshape(-1, 3)
    U = np.cross(mesh.face_normals, grad_h)
    V = mesh.project_to_faces(np.tile(np.roll([1.0, 0.0, 0.0], up + 1), (mesh.n_faces, 1)))
    V0 = basis.field(basis.coefficients(V))  # what the basis sees of V (t = 0)
    Vt = covder.parallel_transport(basis, U, V, args.time)

    # matplotlib draws z up: a rotation (not a mirror, which would turn the faces
    # inside out) taking the mesh's up axis to z
    R = np.roll(np.eye(3), 2 - up, axis=0)
    fig = Figure(figsize=(9, 4.6))
    norm = None
    for i, (X, title) in enumerate([(V0, "V (in the basis)"),
                                    (Vt, f"transported along U, t = {args.time:.3g}")]):
        ax = fig.add_subplot(1, 2, i + 1, projection="3d")
        mappable = plot_face_field(ax, mesh.vertices @ R.T, mesh.faces, X @ R.T, norm=norm,
                                   title=title)
        norm = mappable.norm  # one colour range for both panels
    colorbar(fig, mappable, ax, label="|V|")
    picture = out / "transport.png"
    save_figure(fig, picture, dpi=110)

    n0, nt = l2_norm(mesh, V0), l2_norm(mesh, Vt)
    print(f"mesh: {mesh.n_faces} faces, basis: {basis.construction}, N_D = {args.size}")
    print(f"L2 norm of V: {n0:.6g}, of its transport: {nt:.6g}, ratio {nt / n0:.9f}")
    print(f"wrote {picture}")


if __name__ == "__main__":
    main()
