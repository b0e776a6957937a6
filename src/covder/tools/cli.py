"""The ``covder`` command line: ``covder check MESH``, ``covder basis MESH``,
``covder export-vtk NPZ OUT``, ``covder compare-tables DIR_A DIR_B`` and
``covder bench [options]`` (the benchmarks, :mod:`covder.tools.bench`).

Errors (a mesh that fails validation, a missing file, a bad argument) are printed
as one line ``covder: error: ...`` on stderr with exit status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

__all__ = ["main"]


#: beyond this largest angle P1 gradients of the faces lose accuracy (the maximum
#: angle condition of linear finite elements)
WARN_MAX_ANGLE = 170.0


def _check_mesh(args: argparse.Namespace):
    """The mesh ``covder check`` reports: as loaded (an open one reported as open
    unless it is only unwelded), or repaired and written to ``--repair OUT``."""
    from covder.core.io import load_mesh, read_mesh_arrays, save_mesh
    from covder.core.mesh import Mesh, MeshError, OpenMeshError
    from covder.core.repair import repair_mesh
    from covder.core.validation import UnweldedMeshError

    if args.min_component_faces and not args.repair:
        raise ValueError("--min-component-faces is a repair step: pass --repair OUT")
    if not args.repair:
        try:
            mesh = load_mesh(args.mesh, closed=not args.open, components=args.components)
        except UnweldedMeshError:
            raise  # its message says --repair welds it: reporting 1000s of loops would not
        except OpenMeshError:  # report the boundary instead
            mesh = load_mesh(args.mesh, closed=False, components=args.components)
        return mesh
    v, f, _ = read_mesh_arrays(args.mesh)
    v, f, report = repair_mesh(v, f, min_component_faces=args.min_component_faces)
    print(f"{args.mesh}: repaired: {report}")
    try:
        try:
            mesh = Mesh(v, f, closed=not args.open)
        except OpenMeshError:
            mesh = Mesh(v, f, closed=False)
    except MeshError as exc:
        raise MeshError(f"{args.mesh}: after the repair ({report}): {exc}") from None
    if args.components == "largest" and mesh.n_components > 1:
        print(f"  kept the largest of {mesh.n_components} components "
              f"({mesh.components[0].n_faces} of {mesh.n_faces} faces)")
        mesh = mesh.component_mesh(0)
    save_mesh(mesh, args.repair)
    print(f"wrote {args.repair}")
    return mesh


def _print_components(mesh) -> None:
    comps = mesh.components
    if len(comps) == 1:
        print("  1 connected component")
        return
    print(f"  {len(comps)} connected components (largest first):")
    for c in comps[:10]:
        loops = (f"open, {c.boundary_loops} boundary loop(s)" if c.boundary_loops
                 else "closed")
        print(f"    {c.index}: {c.n_faces} faces, {c.n_vertices} vertices, {loops}, genus "
              f"{c.genus}, area {c.area:.4g}")
    if len(comps) > 10:
        rest = comps[10:]
        print(f"    ... ({len(rest)} more, {sum(c.n_faces for c in rest)} faces; the largest "
              f"{rest[0].n_faces} faces)")


def _print_memory(mesh, construction: str) -> None:
    from covder.reduced.eigensolver import memory
    from covder.reduced.scalar_basis import DEFAULT_N_SCALAR

    have = memory.available_bytes()
    parts = []
    for name, kind, size in (("ScalarBasis", "scalar", DEFAULT_N_SCALAR),
                             ("VectorBasis", "vector", 300)):
        est = (memory.scalar_basis_bytes if kind == "scalar"
               else memory.vector_basis_bytes)(mesh, size, construction)
        parts.append(f"{name}({size}) {est / 2**30:.2f} GiB" if est >= 2**30
                     else f"{name}({size}) {est / 2**20:.0f} MiB")
    print(f"  memory estimate (peak above the mesh): {', '.join(parts)}; "
          f"{have / 2**30:.1f} GiB available")


def _check(args: argparse.Namespace) -> int:
    from covder.core import dec
    from covder.core.validation import coincident_vertices
    from covder.reduced.basis import resolve_construction

    mesh = _check_mesh(args)
    q = dec.triangulation_quality(mesh)
    print(f"{args.repair or args.mesh}: OK")
    print(f"  vertices {mesh.n_vertices}, edges {mesh.n_edges}, faces {mesh.n_faces}")
    loops = mesh.boundary_loops
    if not loops:
        print(f"  closed, Euler characteristic {mesh.euler_characteristic}, genus {mesh.genus}")
    else:
        lengths = mesh.boundary_loop_lengths()
        shown = ", ".join(f"{lp.size} edges / length {ln:.4g}"
                          for lp, ln in zip(loops[:5], lengths[:5], strict=False))
        more = f", ... ({len(loops)} in all)" if len(loops) > 5 else ""
        print(f"  open: {len(loops)} boundary loop(s) ({shown}{more}); Euler characteristic "
              f"{mesh.euler_characteristic}, genus {mesh.genus}")
        print("  open surfaces: P1 bases with a boundary condition (ScalarBasis "
              "boundary='neumann' or 'dirichlet', VectorBasis 'tangential' or 'normal'); "
              "closed-only operations say so")
    _print_components(mesh)
    if not mesh.closed and mesh.n_components > 1:
        welded = coincident_vertices(mesh.vertices, mesh.faces)
        if welded:
            print(f"  note: {welded} vertices coincide with others (an unwelded export?): "
                  "--repair OUT welds them")
    print(f"  area {mesh.total_area:.6g}, mean edge length {mesh.mean_edge_length:.6g}")
    obtuse = int(round(q["obtuse_fraction"] * mesh.n_faces))
    print(f"  quality: {obtuse} obtuse faces ({100 * q['obtuse_fraction']:.1f} %), "
          f"{q['non_delaunay_edges']} non-Delaunay edges (cot α + cot β < 0), "
          f"{q['nonpositive_cotan_edges']} with cotan weight <= 0; angles "
          f"{q['min_angle_deg']:.2f}°..{q['max_angle_deg']:.2f}°, face areas vary "
          f"{q['area_ratio']:.3g}x")
    construction = resolve_construction(mesh)
    dual = dec.resolve_dual(mesh) if mesh.closed else "barycentric"
    print(f"  bases by default: construction {construction!r}"
          + (f" (DEC Hodge stars, {dual} dual)" if construction == "hodge"
             else " (P1 eigenfunctions of the cotan stiffness; the circumcentric dual is "
                  "not positive here)" if mesh.closed
             else " (P1 eigenfunctions of the cotan stiffness: the open surface's)"))
    if construction == "p1" and mesh.closed:
        print("  note: the paper's Hodge bases would fall back to the barycentric dual on "
              "this mesh, which represents smooth fields badly (transport errors 25-60x "
              "the icosphere's on such spheres); the P1 bases keep icosphere accuracy. "
              "construction='hodge' asks for the paper's bases anyway.")
    _print_memory(mesh, construction)
    if q["max_angle_deg"] > WARN_MAX_ANGLE:
        print(f"  warning: angles up to {q['max_angle_deg']:.1f}° (> {WARN_MAX_ANGLE:.0f}°): "
              "face gradients of such slivers are inaccurate whatever the basis; "
              "remeshing (covder.shapes.remeshed) helps", file=sys.stderr)
    return 0


def _basis(args: argparse.Namespace) -> int:
    from covder.core.io import load_mesh
    from covder.core.mesh import OpenMeshError
    from covder.reduced.basis import VectorBasis

    try:
        mesh = load_mesh(args.mesh, closed=args.boundary is None)
    except OpenMeshError as exc:
        raise OpenMeshError(f"{exc} (an open mesh needs --boundary tangential or "
                            f"normal)") from None
    t = time.perf_counter()
    kw = {} if args.boundary is None else {"boundary": args.boundary}
    basis = VectorBasis(mesh, args.size, n_scalar=args.n_scalar, **kw)
    print(f"VectorBasis({args.size}) on {mesh.n_faces} faces in "
          f"{time.perf_counter() - t:.2f} s"
          + ("" if args.boundary is None else f" (open, boundary={args.boundary!r})"))
    if args.output:
        basis.save(args.output)
        print(f"saved {args.output}")
    return 0


def _export(args: argparse.Namespace) -> int:
    from covder.tools.export import npz_to_vtk

    n_cell, n_point = npz_to_vtk(args.npz, args.output, mesh=args.mesh)
    print(f"{args.output}: {n_cell} face field(s), {n_point} vertex field(s)")
    return 0


def _compare(args: argparse.Namespace) -> int:
    from covder.tools.compare import compare_table_dirs

    for d in (args.a, args.b):
        if not os.path.isdir(d):
            raise FileNotFoundError(f"no such directory: {d}")
    n, problems = compare_table_dirs(args.a, args.b, rtol=args.rtol, atol=args.atol,
                                     ctol=args.ctol)
    for line in problems:
        print(line)
    tols = f"rtol {args.rtol:g}" + (f", atol {args.atol:g}" if args.atol else "") + (
        f", ctol {args.ctol:g} of each column's largest value" if args.ctol else "")
    print(f"{n} table(s) compared ({tols}, wall-clock columns skipped): "
          f"{'EQUAL' if not problems else f'{len(problems)} difference(s)'}")
    return 0 if not problems else 1


def _bench(args: argparse.Namespace) -> int:
    from covder.tools.bench.command import run

    return run(args)


def main(argv: list[str] | None = None) -> int:
    """The ``covder`` command line: parse ``argv``, run the command, return its exit status.

    Commands: ``check``, ``basis``, ``export-vtk``, ``compare-tables``, ``bench``
    (``covder --help`` and ``covder COMMAND --help`` describe their options).

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        The exit status: 0 on success, non-zero with a one-line message on bad input.

    Examples
    --------
    >>> import os, tempfile
    >>> import covder
    >>> from covder.tools.cli import main
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = os.path.join(tmp, "sphere.ply")
    ...     covder.save_mesh(covder.shapes.icosphere(1), path)
    ...     main(["check", path])
    /...sphere.ply: OK
      vertices 42, edges 120, faces 80
    ...
    0
    """
    # only the standard library and the bench runner: the options, not the tasks
    from covder.tools.bench import command as bench

    parser = argparse.ArgumentParser(prog="covder", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("check", help="validate a mesh file and print its statistics")
    p.add_argument("mesh")
    p.add_argument("--open", action="store_true", help="allow boundary edges")
    p.add_argument("--repair", metavar="OUT",
                   help="repair the mesh first (weld coincident vertices, remove zero-area "
                        "and duplicate faces, drop faces at non-manifold edges, split "
                        "non-manifold vertices, orient coherently), print what changed, "
                        "write the result to OUT and check it")
    p.add_argument("--min-component-faces", type=int, default=0, metavar="N",
                   help="with --repair: drop the connected components of fewer than N faces")
    p.add_argument("--components", choices=("all", "largest"), default="all",
                   help="keep every connected component (default) or the largest")
    p.set_defaults(func=_check)
    p = sub.add_parser("basis", help="compute (and optionally save) a VectorBasis")
    p.add_argument("mesh")
    p.add_argument("--size", type=int, default=100, help="number of fields N_D")
    p.add_argument("--n-scalar", type=int, default=100, help="scalar basis size N_f")
    p.add_argument("-o", "--output", help="write the basis to this .npz file")
    p.add_argument("--boundary", choices=("tangential", "normal"),
                   help="an open mesh: the fields' boundary condition")
    p.set_defaults(func=_basis)
    p = sub.add_parser("export-vtk", help="export an experiment's .npz (mesh + face and "
                       "vertex fields) to VTK/any meshio format, for ParaView")
    p.add_argument("npz")
    p.add_argument("output", help="e.g. fields.vtu (the extension picks the format)")
    p.add_argument("--mesh", help="mesh file, when the .npz holds no vertices/faces")
    p.set_defaults(func=_export)
    p = sub.add_parser("compare-tables", help="compare two runs' results/tables/*.csv "
                       "(exit 1 when they differ)")
    p.add_argument("a")
    p.add_argument("b")
    p.add_argument("--rtol", type=float, default=1e-10, help="relative tolerance")
    p.add_argument("--atol", type=float, default=0.0, help="absolute tolerance")
    p.add_argument("--ctol", type=float, default=0.0,
                   help="tolerance as a fraction of each column's largest magnitude "
                        "(for values at round-off level in a column of ordinary ones)")
    p.set_defaults(func=_compare)
    p = sub.add_parser("bench", help="timing and memory benchmarks against the peers "
                       "(tables, plot and README in --out)", description=bench.DESCRIPTION,
                       epilog=bench.EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    bench.add_arguments(p)
    p.set_defaults(func=_bench)
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (ValueError, OSError) as exc:  # MeshError is a ValueError
        print(f"covder: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
