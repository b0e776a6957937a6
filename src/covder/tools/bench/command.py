"""The benchmark's command line, ``covder bench [options]`` (also ``python -m
covder.tools.bench``): the two plans (full and ``--quick``), the options, and
:func:`run`, which runs the chosen tasks and writes the tables, plot and README.

Only the standard library and :mod:`covder.tools.bench.runner` load at import, so
that ``covder --help`` stays fast; the tasks load when they run.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from covder.tools.bench.runner import Runner, loadavg

__all__ = ["Plan", "FULL", "QUICK", "TASKS", "DESCRIPTION", "add_arguments", "parser", "run",
           "main"]

DESCRIPTION = ("Timing and memory benchmarks of covder, with adobe-lagrange and potpourri3d "
               "as peers.")


@dataclass(frozen=True)
class Plan:
    """Levels and basis sizes of one benchmark run, and its worker mode."""

    covariant_levels: Sequence[int]
    basis_levels: Sequence[int]
    direct_levels: Sequence[int]
    peer_levels: Sequence[int]
    n_vector: int
    n_scalar: int
    runner: str
    eigen_levels: Sequence[int] = (4, 5, 6, 7)
    # the ARPACK baselines grow about 4-5x per level (VectorBasis: two eigsh calls);
    # at level 7 they alone would take most of half an hour on two cores
    eigen_baseline_levels: Sequence[int] = (4, 5, 6)
    eigen_sizes: tuple[int, int] = (200, 300)
    #: issue 26: the bases at a million faces, each in its own process
    scale_levels: Sequence[int] = (8,)
    #: issue 26 item 3: the million-face pipeline's levels (one fresh worker each) and
    #: its sizes: fields N_D, scalar functions N_f (the fluid's), fluid steps
    million_levels: Sequence[int] = (8,)
    million_sizes: tuple[int, int, int] = (300, 400, 200)


FULL = Plan((3, 4, 5, 6, 7), (4, 5, 6), (4, 5), (3, 4, 5, 6, 7), 300, 100, "fresh")
#: small levels and bases (VectorBasis(300) needs level >= 3, and takes ~30 s there)
QUICK = Plan((2, 3, 4), (2, 3), (2, 3), (2, 3, 4), 40, 20, "reuse", (3, 4), (3, 4), (60, 80),
             (4,), million_levels=(3,), million_sizes=(40, 60, 200))
TASKS = ("covariant_derivative", "bases", "eigensolvers", "scale", "million", "nabla_u",
         "peers", "fluids", "curvature", "connection", "transport")

EPILOG = """tasks (each writes OUT/<task>.csv; the others' earlier CSVs are kept):
  covariant_derivative  full-resolution covariant derivative vs lagrange (tasks 1-2)
  bases                 ScalarBasis, VectorBasis, the direct 1-form solve (task 3)
  eigensolvers          spectrum slicing vs ARPACK vs the textbook eigsh (issue 11)
  scale                 ScalarBasis(200), VectorBasis(300) at 1.3 M faces: time, peak (26)
  million               a 1.3 M-face jittered sphere end to end in one process (26):
                        ScalarBasis(400), VectorBasis(300), transport, smoothest
                        fields, the fluid model, its advection tensor, 200 steps;
                        per stage wall and CPU time, peak memory and a check;
                        bars 5 min, 18 GiB (--million-levels 6 7: how it scales)
  nabla_u               nabla_u_matrix on the task-3 bases (task 5)
  peers                 potpourri3d and lagrange operators (task 4)
  fluids                reduced Euler model: build, rhs, 1000 steps
  curvature             shape operator vs lagrange's curvatures (ellipsoid)
  connection            connection Laplacian and its spectrum vs the peers (sphere)
  transport             full-resolution transport, one turn (sphere)

The full sweep takes about twenty minutes on two cores (scale alone about five);
--quick is a smoke run."""


def add_arguments(ap: argparse.ArgumentParser) -> None:
    """Add the benchmark's options to ``ap`` (the ``covder bench`` subparser)."""
    ap.add_argument("--quick", action="store_true",
                    help="small levels (up to 4) and small bases, one reused worker")
    ap.add_argument("--out", default="results/bench", help="output folder (default %(default)s)")
    ap.add_argument("--tasks", nargs="+", choices=TASKS, default=list(TASKS), metavar="TASK",
                    help="which tables to (re)build (default: all; the tasks are listed "
                         "below)")
    ap.add_argument("--blas-threads", type=int, default=1, metavar="N",
                    help="OPENBLAS/OMP/MKL_NUM_THREADS for the workers (default 1: on a "
                         "shared 2-core machine threaded OpenBLAS makes small dense "
                         "LAPACK calls up to ~50x slower; 0 = inherit the environment)")
    ap.add_argument("--scale-levels", type=int, nargs="+", metavar="L",
                    help="icosphere levels of the scale task (default: 8, the "
                         "1,310,720-face sphere; 5-8 check the memory model)")
    ap.add_argument("--million-levels", type=int, nargs="+", metavar="L",
                    help="jittered-sphere levels of the million task (default: 8, "
                         "1,310,720 faces; --quick: 3; 6-7 show how the stages scale)")
    ap.add_argument("--million-sizes", type=int, nargs=3, metavar=("N_D", "N_F", "STEPS"),
                    help="the million task's fields, scalar functions and fluid steps "
                         "(default: 300 400 200; --quick: 40 60 200)")
    ap.add_argument("--runner", choices=Runner.MODES, default=None,
                    help="worker processes: fresh per measurement (full default), one "
                         "reused (quick default) or inline")


def parser(prog: str = "covder bench") -> argparse.ArgumentParser:
    """A stand-alone parser with the benchmark's options (for ``python -m``)."""
    ap = argparse.ArgumentParser(prog=prog, description=DESCRIPTION, epilog=EPILOG,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    add_arguments(ap)
    return ap


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m covder.tools.bench [options]``: the same as ``covder bench``."""
    return run(parser("python -m covder.tools.bench").parse_args(argv))


def _run_tasks(args: argparse.Namespace, plan: Plan, runner: Runner, out: Path,
               tables: dict) -> None:
    """Run each task of ``args.tasks``, writing its CSV and filling ``tables``."""
    from covder.tools.bench.apps import (
        bench_connection,
        bench_curvature,
        bench_fluids,
        bench_transport,
    )
    from covder.tools.bench.bases import bench_bases, bench_nabla_u, nabla_rows
    from covder.tools.bench.covariant import bench_covariant_derivative
    from covder.tools.bench.eigensolvers import bench_eigensolvers
    from covder.tools.bench.million import bench_million
    from covder.tools.bench.peers import bench_peers
    from covder.tools.bench.report import write_csv
    from covder.tools.bench.scale import bench_scale

    if "covariant_derivative" in args.tasks:
        tables["covariant_derivative"] = df = bench_covariant_derivative(
            plan.covariant_levels, runner)
        write_csv(df, out / "covariant_derivative.csv")
    if "bases" in args.tasks:
        df = bench_bases(plan.basis_levels, plan.direct_levels, plan.n_vector,
                         plan.n_scalar, runner, nabla_u="nabla_u" in args.tasks)
        if "nabla_u" in args.tasks:
            tables["nabla_u"] = nabla_rows(df)
            write_csv(tables["nabla_u"], out / "nabla_u.csv")
            df = df[~df["task"].astype(str).str.startswith("nabla_u_matrix")]
        tables["bases"] = df = df.reset_index(drop=True)
        write_csv(df, out / "bases.csv")
    elif "nabla_u" in args.tasks:
        tables["nabla_u"] = bench_nabla_u(plan.basis_levels, plan.n_vector, runner,
                                          plan.n_scalar)
        write_csv(tables["nabla_u"], out / "nabla_u.csv")
    if "eigensolvers" in args.tasks:
        tables["eigensolvers"] = df = bench_eigensolvers(
            plan.eigen_levels, plan.eigen_baseline_levels, *plan.eigen_sizes,
            runner=runner)
        write_csv(df, out / "eigensolvers.csv")
    if "scale" in args.tasks:
        k_scalar, k_vector = plan.eigen_sizes
        tables["scale"] = df = bench_scale(plan.scale_levels, k_scalar, k_vector,
                                           runner=Runner("fresh"))
        write_csv(df, out / "scale.csv")
    if "million" in args.tasks:
        # one fresh worker per level (its peak is the pipeline's), or inline (tests)
        tables["million"] = df = bench_million(
            plan.million_levels, *plan.million_sizes,
            runner=runner if runner.mode == "inline" else Runner("fresh"))
        write_csv(df, out / "million.csv")
    if "peers" in args.tasks:
        tables["peers"] = df = bench_peers(plan.peer_levels, runner)
        write_csv(df, out / "peers.csv")
    if "fluids" in args.tasks:
        level, nv = (3, 40) if args.quick else (5, 300)
        tables["fluids"] = df = bench_fluids(level, nv, min(49, nv), 1000)
        write_csv(df, out / "fluids.csv")
    if "curvature" in args.tasks:
        tables["curvature"] = df = bench_curvature((2, 3) if args.quick else (3, 4, 5, 6),
                                                   40 if args.quick else 200)
        write_csv(df, out / "curvature.csv")
    if "connection" in args.tasks:
        tables["connection"] = df = (bench_connection(3, 40, 60, 12) if args.quick
                                     else bench_connection(5, 300, 200, 30))
        write_csv(df, out / "connection.csv")
    if "transport" in args.tasks:
        tables["transport"] = df = bench_transport((2, 3) if args.quick else (4, 5, 6))
        write_csv(df, out / "transport.csv")


def run(args: argparse.Namespace) -> int:
    """Run the tasks in ``args.tasks`` with the plan of ``args.quick``; write each
    table, ``scaling.png`` and ``README.md`` to ``args.out``. Returns 0."""
    import pandas as pd

    from covder.tools.bench.report import plot_scaling, write_readme

    plan = QUICK if args.quick else FULL
    if getattr(args, "scale_levels", None):
        plan = dataclasses.replace(plan, scale_levels=tuple(args.scale_levels))
    if getattr(args, "million_levels", None):
        plan = dataclasses.replace(plan, million_levels=tuple(args.million_levels))
    if getattr(args, "million_sizes", None):
        plan = dataclasses.replace(plan, million_sizes=tuple(args.million_sizes))
    if args.blas_threads > 0:  # spawned workers inherit the environment
        for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
            os.environ[var] = str(args.blas_threads)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    load0 = loadavg()
    tables: dict[str, pd.DataFrame] = {}
    # keep tables of tasks not rerun, so the plot and README stay complete
    for key in TASKS:
        if key not in args.tasks and (out / f"{key}.csv").exists():
            tables[key] = pd.read_csv(out / f"{key}.csv")
    # the in-process tasks (fluids, curvature, connection, transport) need the limit
    # too: this process's BLAS started before the variables above were set (threaded
    # OpenBLAS made 1000 RK45 fluid steps 8.3 s instead of 1.6 s, measured)
    from threadpoolctl import threadpool_limits

    blas = threadpool_limits(args.blas_threads) if args.blas_threads > 0 else None
    with Runner(args.runner or plan.runner) as runner:
        _run_tasks(args, plan, runner, out, tables)
    if blas is not None:
        blas.restore_original_limits()
    plot_scaling(tables, out / "scaling.png")
    elapsed = time.perf_counter() - t0
    mode = "quick" if args.quick else "full"
    if set(args.tasks) != set(TASKS):
        mode += f"; reran {', '.join(args.tasks)}, other tables from earlier CSVs"
    write_readme(tables, out / "README.md", mode=mode, elapsed=elapsed,
                 load=(load0, loadavg()))
    with pd.option_context("display.width", 200, "display.max_columns", 30):
        for key, df in tables.items():
            print(f"\n== {key}\n{df.to_string(index=False)}")
    print(f"\n[bench] done in {elapsed:.1f} s; results in {out}/", file=sys.stderr)
    return 0
