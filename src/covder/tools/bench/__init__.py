"""Timing and memory benchmarks of covder, with adobe-lagrange and potpourri3d as peers.

Run ``covder bench`` (the full sweep, about ten minutes on two cores) or
``covder bench --quick`` (small meshes, a smoke run); ``python -m covder.tools.bench``
is the same command. Everything is written to ``--out`` (default ``results/bench``),
atomically:

``covariant_derivative.csv``
    Task 1 + 2: full-resolution ∇̃_U V in covder (assembly of the F×F sparse D̃_U,
    the apply ``P (D̃_U V)``, and the public ``covariant_derivative(..., n_scalar=None)``
    end to end) against lagrange's ``DifferentialOperators.covariant_derivative()``
    on icosphere levels 3..7.
``bases.csv``
    Task 3: ``VectorBasis(mesh, 300)``, ``ScalarBasis(mesh, 100)`` and the direct
    shift-invert solve of the 1-form pencil ("split vs direct").
``eigensolvers.csv``
    Issue 11: ``ScalarBasis(mesh, 200)`` and ``VectorBasis(mesh, 300)`` with the
    default spectrum-slicing solver against the ARPACK path and the textbook
    ``eigsh`` call on the same pencil, in one process per level, with speed-ups and
    eigenvalue differences.
``scale.csv``
    Issue 26: ``ScalarBasis(mesh, 200)`` and ``VectorBasis(mesh, 300)`` on the
    1,310,720-face icosphere, each in its own process: time, peak memory, the bytes
    returned and held, the eigensolver's plan / slices / Rayleigh–Ritz split.
``million.csv``
    Issue 26 item 3: a 1,310,720-face jittered sphere (a scan-like mesh) through
    ``ScalarBasis(400)``, ``VectorBasis(300)``, parallel transport, smoothest fields,
    the fluid model, its advection tensor and 200 steps, in one fresh process: per
    stage the wall and CPU
    time, the peak memory and a check of the result; the pipeline's total against the
    issue's bars (5 min, 18 GiB) (:mod:`~covder.tools.bench.million`).
``nabla_u.csv``
    Task 5: ``nabla_u_matrix(basis, U)`` for the 300-field bases of task 3 (measured in
    the same worker process, right after the basis is built).
``peers.csv``
    Task 4: potpourri3d's vector heat solver (connection Laplacian, transport) and
    lagrange's connection Laplacian.
``fluids.csv``, ``curvature.csv``, ``connection.csv``, ``transport.csv``
    The applications, in this process: the reduced Euler model; beyond the paper the
    shape operator, the connection Laplacian and full-resolution transport, each
    against the peers or the analytic reference.
``scaling.png``, ``README.md``
    Log-log time and peak memory against face count; the method and the tables.

Method
------
Time: ``time.perf_counter`` around one call; a call under one second is repeated
three times and the best is kept (``runs`` says how many ran), slower calls run once.

Memory: every (task, tool, level) runs in a fresh worker process (multiprocessing
``spawn``; the exception: per level, ScalarBasis, then VectorBasis given that scalar
basis, then nabla_u_matrix share one worker, so the costly bases are built once).
After the imports and the setup (mesh, input fields, prebuilt operators) the worker
collects garbage, returns free heap to the OS (``malloc_trim``), resets the
kernel's RSS high-water mark (``echo 5 > /proc/self/clear_refs``) and records the
resident set size as the baseline. ``peak_mb`` is the high-water mark after the call
(``VmHWM``, the value ``getrusage(RUSAGE_SELF).ru_maxrss`` reports) minus that
baseline, in MiB. It includes memory allocated by C/C++ code (lagrange, potpourri3d,
SuperLU), which tracemalloc would miss. Processes forked by the task (the parallel
eigen-solves inside ``VectorBasis``) are reported separately in ``children_peak_mb``:
the largest child's high-water mark (``RUSAGE_CHILDREN``) above the same baseline.

Modules: :mod:`~covder.tools.bench.runner` (worker processes, progress, shared set-up),
one per task group (:mod:`~covder.tools.bench.covariant`, ``bases``,
``eigensolvers``, ``peers``, ``apps``: fluids, curvature, connection, transport),
:mod:`~covder.tools.bench.report` (CSV, plot, README) and
:mod:`~covder.tools.bench.command` (the plans and the ``covder bench`` options).
The names below load on first use, so that the command line's ``--help`` stays fast.
"""

from __future__ import annotations

from covder.tools.lazy import lazy_exports

#: public name -> the submodule that defines it
_NAMES = {
    "measure": "covder.core.resources",
    "Measurement": "covder.core.resources",
    "MEMORY_METHOD": "covder.tools.bench.runner",
    "Runner": "covder.tools.bench.runner",
    "bench_covariant_derivative": "covder.tools.bench.covariant",
    "bench_bases": "covder.tools.bench.bases",
    "bench_nabla_u": "covder.tools.bench.bases",
    "nabla_rows": "covder.tools.bench.bases",
    "bench_eigensolvers": "covder.tools.bench.eigensolvers",
    "bench_peers": "covder.tools.bench.peers",
    "bench_scale": "covder.tools.bench.scale",
    "bench_million": "covder.tools.bench.million",
    "bench_fluids": "covder.tools.bench.apps",
    "bench_curvature": "covder.tools.bench.apps",
    "bench_connection": "covder.tools.bench.apps",
    "bench_transport": "covder.tools.bench.apps",
    "benchmark": "covder.tools.bench.apps",
    "write_csv": "covder.tools.bench.report",
    "plot_scaling": "covder.tools.bench.report",
    "write_readme": "covder.tools.bench.report",
    "Plan": "covder.tools.bench.command",
    "FULL": "covder.tools.bench.command",
    "QUICK": "covder.tools.bench.command",
    "TASKS": "covder.tools.bench.command",
    "run": "covder.tools.bench.command",
    "main": "covder.tools.bench.command",
}

__all__ = sorted(_NAMES)


__getattr__, __dir__ = lazy_exports(__name__, _NAMES)
