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


def _check(args: argparse.Namespace) -> int:
    from covder.core import dec
    from covder.core.io import load_mesh
    from covder.core.mesh import OpenMeshError
    from covder.reduced.basis import resolve_construction

    try:
        mesh = load_mesh(args.mesh, closed=not args.open)
    except OpenMeshError:
        mesh = load_mesh(args.mesh, closed=False)  # report the boundary instead
    q = dec.triangulation_quality(mesh)
    print(f"{args.mesh}: OK")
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
    """Parse ``argv`` (default ``sys.argv[1:]``), run the command; its exit status."""
    # only the standard library and the bench runner: the options, not the tasks
    from covder.tools.bench import command as bench

    parser = argparse.ArgumentParser(prog="covder", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("check", help="validate a mesh file and print its statistics")
    p.add_argument("mesh")
    p.add_argument("--open", action="store_true", help="allow boundary edges")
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
