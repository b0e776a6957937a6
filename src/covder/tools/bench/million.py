"""Issue 26 item 3: a million-face scan end to end (``million.csv``).

One pipeline, as a user would write it with the public API, every stage in the same
fresh worker process (the stages hand their arrays on)::

    mesh = covder.shapes.jittered_sphere(8, seed=1)           # 1,310,720 faces
    scalar = covder.ScalarBasis(mesh, 400)                    # N_f = 400, the fluid's
    basis = covder.VectorBasis(mesh, 300, scalar=scalar)      # reuses its eigenpairs
    W = covder.parallel_transport(basis, U, V, 2 * np.pi)     # one turn of a rotation
    E = covder.design.design_energies(basis)
    fields, energies = covder.design.smoothest_fields(basis, 6, energies=E)
    model = covder.fluids.FluidModel.build(basis, scalar=scalar)
    model.reduced()       # the exponential integrator's tensor (simulate: on first use)
    sim = covder.fluids.simulate(model, a0, 1.0, 2, "exponential-skew", n_steps=200)

The mesh is the jittered icosphere (:func:`covder.shapes.jittered_sphere`, fixed seed):
irregular as a scan is (a quarter of the faces obtuse, non-Delaunay edges, face areas
over a factor 20, so ``construction="auto"`` picks the P1 bases, as on a raw scan) but
with the unit sphere's analytic answers to check each stage against, nested levels
(20·4^L faces: level 8 is the 1,310,720 faces of ``scale.csv``) to extrapolate from,
and made in code from a seed.

Each row is a stage: wall time (``seconds``) and CPU time of the process and its
children (``cpu_s``), the peak memory above the stage's start (``peak_mb``: the RSS
high-water mark reset at the start of the stage, :func:`covder.core.resources.measure`)
and the process's own high-water mark during the stage (``process_peak_mb``, all
that is held included), and a check that the result means something (``check``,
``value``, ``reference``): the unit sphere's first eigenvalues (2), the transported
field's L² norm against the projected one's, the smoothest energy (1 on the unit
sphere) against a random field's of the same basis, the fluid's kinetic energy drift.
The last row (``pipeline``) sums the stages and gives the process's peak, with the
issue's bars (``bar_seconds`` 300, ``bar_peak_mb`` 18 GiB) and ``within_bars``.

A basis whose memory estimate (:mod:`covder.reduced.eigensolver.memory`) exceeds the
memory available is refused before any work, and so are the other stages
(:func:`reduced_operator_bytes`, :func:`fluid_model_bytes`, :func:`fluid_tensor_bytes`:
their peaks measured at levels 4-6, proportional to the faces, checked at level 7); a refused
or failed stage ends the pipeline there with a line on stderr and the reason in the
``pipeline`` row's ``check``, the rows before it kept (the worker appends each row to
a file as it goes, so even a worker the out-of-memory killer ends leaves them).

Where ``basis.fields`` (k × F × 3) is read, the pipeline's cost at scale follows how
the basis stores it: the transport reads it in ``coefficients(V)``, ``field(a)`` and
(once per basis, cached) ``component_coefficients()``; the smoothest fields in their
``k × F × 3`` combination; the model build in blocks of fields, from the frame
coefficients directly (``with_scalar`` keeps the component coefficients the transport
cached); the tensor face chunk by face chunk (the subspace's fields ``ΨQ``, 256 faces
at a time); the run once per saved frame (``velocity``). The pipeline itself reads
it only in the transport's check.
"""

from __future__ import annotations

import json
import os
import sys
import tempfile
import time
from collections.abc import Callable, Iterable

import numpy as np
import pandas as pd

from covder.core.resources import measure, process_peak_mib
from covder.reduced.basis import resolve_construction
from covder.reduced.eigensolver.memory import (
    available_bytes,
    scalar_basis_bytes,
    vector_basis_bytes,
)
from covder.tools.bench.runner import NAN, Runner, loadavg, progress, safe_run

__all__ = ["bench_million", "STAGES", "BAR_SECONDS", "BAR_PEAK_MB", "SEED", "COLUMNS",
           "reduced_operator_bytes", "fluid_model_bytes", "fluid_tensor_bytes"]

#: the pipeline's stages, in order (``stage`` column)
STAGES = ("mesh", "scalar_basis", "vector_basis", "transport", "smoothest", "fluid_model",
          "fluid_tensor", "fluid_run")
#: issue 26 item 3: the whole pipeline in at most five minutes ...
BAR_SECONDS = 300.0
#: ... with a peak of at most 18 GiB (a quarter of the 24 GiB machine left)
BAR_PEAK_MB = 18.0 * 1024.0
#: the jittered sphere's seed (and the random states' below)
SEED = 1
COLUMNS = ["stage", "call", "level", "faces", "seconds", "cpu_s", "peak_mb",
           "process_peak_mb", "check", "value", "reference", "bar_seconds", "bar_peak_mb",
           "within_bars", "loadavg"]
_GIB = 1024.0**3


def _cpu_seconds() -> float:
    t = os.times()  # this process's threads and its waited-for children
    return t.user + t.system + t.children_user + t.children_system


def _energy(E: np.ndarray, b: np.ndarray) -> float:
    """The Rayleigh quotient ``bᵀ E b / bᵀ b`` (the energy of an L²-unit field)."""
    return float(b @ E @ b / (b @ b))


class _Refused(Exception):
    """A stage whose estimated peak exceeds the memory available (not started)."""


def _next(rows: list[dict]) -> str:
    return STAGES[len(rows)] if len(rows) < len(STAGES) else "?"


def _w_million(level: int, n_vector: int, n_scalar: int, n_steps: int, rows_path: str,
               count: int = 6, seed: int = SEED, ambient_budget: float | None = None) -> dict:
    """The pipeline at ``level`` in this (fresh) process: one row per stage, each also
    appended to ``rows_path`` (JSON lines) as soon as its check is done, so that a
    worker killed in a later stage (the out-of-memory killer) leaves the earlier ones."""
    import covder
    from covder import shapes  # noqa: F401  (imported before the clock)
    from covder.apps import design, fluids  # the layered homes of covder.design, .fluids
    from covder.shapes import analytic as an

    rows: list[dict] = []
    state: dict = {}

    def stop(why: str) -> None:
        print(f"[bench] million level {level}: {why}", file=sys.stderr, flush=True)
        flush()
        with open(rows_path, "a") as fh:  # the reason, for the pipeline row
            fh.write(json.dumps({"stopped": why}) + "\n")

    def flush() -> None:
        if rows and "flushed" not in rows[-1]:
            with open(rows_path, "a") as fh:
                fh.write(json.dumps(rows[-1]) + "\n")
            rows[-1]["flushed"] = True

    def stage(name: str, call: str, fn: Callable[[], object]) -> object:
        flush()
        cpu0 = _cpu_seconds()
        m = measure(fn, keep=True, repeat=False)
        rows.append({"stage": name, "call": call, "level": level,
                     "faces": state.get("faces", NAN), "seconds": m.seconds,
                     "cpu_s": _cpu_seconds() - cpu0, "peak_mb": m.peak_mb,
                     "process_peak_mb": process_peak_mib(), "loadavg": loadavg()})
        progress(f"million {name}", level, m)
        return m.result

    def check(what: str, value: float, reference: float = NAN) -> None:
        rows[-1].update(check=what, value=float(value), reference=float(reference))

    def guard(what: str, need: float) -> None:
        why = _too_large(what, need)
        if why:
            raise _Refused(why)

    try:
        mesh = stage("mesh", f"shapes.jittered_sphere({level}, seed={seed})",
                     lambda: covder.shapes.jittered_sphere(level, seed=seed))
        state["faces"] = rows[-1]["faces"] = mesh.n_faces
        check("obtuse face fraction",
              covder.shapes.triangulation_quality(mesh)["obtuse_fraction"])
        construction = resolve_construction(mesh)
        guard(f"ScalarBasis({n_scalar})",
              scalar_basis_bytes(mesh, n_scalar, construction))
        scalar = stage("scalar_basis", f"ScalarBasis(mesh, {n_scalar})",
                       lambda: covder.ScalarBasis(mesh, n_scalar))
        check(f"λ_1 ({scalar.construction}; unit sphere: 2)", scalar.eigenvalues[1], 2.0)
        guard(f"VectorBasis({n_vector})",
              vector_basis_bytes(mesh, n_vector, construction, ambient_budget))
        budget = "" if ambient_budget is None else f", ambient_budget={ambient_budget:g}"
        basis = stage("vector_basis", f"VectorBasis(mesh, {n_vector}, scalar=scalar{budget})",
                      lambda: covder.VectorBasis(mesh, n_vector, scalar=scalar,
                                                 ambient_budget=ambient_budget))
        check(f"first eigenvalue ({basis.construction}; unit sphere: 2)",
              basis.eigenvalues[0], 2.0)

        # a rotation (a Killing field) about an axis off the mesh's symmetry axes, and
        # the gradient of z, as in Figure 6
        U = an.sample_face_field(mesh, an.UNIT_SPHERE, an.rotation_field((0.36, 0.48, 0.8)))
        V = an.sample_face_field(mesh, an.UNIT_SPHERE, an.linear_gradient_field())
        guard(f"the transport (N_f = {n_scalar})",
              reduced_operator_bytes(mesh.n_faces, n_scalar, n_vector))
        W = stage("transport", "parallel_transport(basis, U, V, 2π)",
                  lambda: covder.parallel_transport(basis, U, V, 2.0 * np.pi))
        area = mesh.face_areas
        norm_w = np.sqrt(np.einsum("f,fc,fc->", area, W, W))
        check("‖Γ̃V‖ / ‖ΠV‖ (a rotation keeps norms)",
              norm_w / np.linalg.norm(basis.coefficients(V)), 1.0)

        def smoothest() -> tuple:
            state["E"] = E = design.design_energies(basis)
            return design.smoothest_fields(basis, count, energies=E)

        guard(f"the design energies (N_f = {n_scalar})",
              reduced_operator_bytes(mesh.n_faces, n_scalar, n_vector))
        _, w = stage("smoothest", f"design_energies + smoothest_fields(basis, {count})",
                     smoothest)
        rng = np.random.default_rng(seed)
        check("smoothest energy vs a random field's (unit sphere: 1)", w[0],
              _energy(state.pop("E").dirichlet, rng.normal(size=basis.size)))

        guard(f"FluidModel.build (N_f = {n_scalar})",
              fluid_model_bytes(mesh.n_faces, n_scalar, n_vector))
        model = stage("fluid_model", f"fluids.FluidModel.build(basis, scalar=scalar) "
                      f"(N_f = {n_scalar})",
                      lambda: fluids.FluidModel.build(basis, scalar=scalar))
        Q = model.subspace
        check("divergence-free subspace dimension r", Q.shape[1])
        # the exponential integrators' (r, r, r) tensor, which simulate builds on first
        # use: a stage of its own, so that fluid_run is the 200 steps
        guard(f"the advection tensor (r = {Q.shape[1]})",
              fluid_tensor_bytes(mesh.n_faces, Q.shape[1]))
        T = stage("fluid_tensor", "model.reduced() (the advection tensor, r × r × r)",
                  lambda: model.reduced().T)
        check("‖T‖_F", np.linalg.norm(T))
        b = rng.normal(size=Q.shape[1]) * np.exp(-np.arange(Q.shape[1]) / 10.0)
        a0 = Q @ (b / np.linalg.norm(b))
        sim = stage("fluid_run", f"fluids.simulate(model, a0, 1.0, 2, 'exponential-skew', "
                    f"n_steps={n_steps})",
                    lambda: fluids.simulate(model, a0, 1.0, 2, "exponential-skew",
                                                   n_steps=n_steps, keep_vorticity=False))
        check(f"|E(1) / E(0) - 1| over {sim.n_steps} steps (skew: round-off)",
              abs(sim.diagnostics["energy_ratio"].iloc[-1] - 1.0), 0.0)
    except _Refused as exc:
        stop(f"{_next(rows)} {exc}")
    except Exception as exc:  # a failed stage (the library's own BasisMemoryError too)
        stop(f"{_next(rows)} FAILED: {type(exc).__name__}: {exc}")
    flush()
    return {"rows": len(rows)}


def reduced_operator_bytes(n_faces: int, n_scalar: int, n_vector: int = 300) -> float:
    """Estimated peak bytes of the transport (``nabla_u_matrix``) and of the design
    energies in a P1 scalar basis of N functions above what the bases hold. The sums
    over faces run in face chunks (``covder.reduced.operators.FACE_CHUNK``), so what
    grows with F is the fields' component coefficients (an F × k product with ambient
    storage, field blocks with frames) and a quarter of an F × N array: about
    ``F (k + N / 4 + 8)`` doubles and 16 MiB for the transport, ``32 F`` doubles and
    212 MiB of chunks for the energies, whichever is larger. Fitted on levels 5-6 with
    k = 300, N = 400, ambient storage (frames: lower): measured 62 / 78 / 269 MiB for
    the transport (frames 63 / 79 / 201) and 156 / 193 / 207 MiB for the energies
    (frames 157 / 213 / 205) at levels 4 / 5 / 6, estimated 213 / 217 / 271. Level 7
    with frames: 650 and 661 MiB, estimated 1,036 (the energies grow faster there than
    the level 5-6 fit, about 240 doubles a face: covered by the transport's term)."""
    return max(8.0 * n_faces * (n_vector + 0.25 * n_scalar + 8.0) + 16.0 * 2**20,
               8.0 * n_faces * 32.0 + 212.0 * 2**20)


def fluid_model_bytes(n_faces: int, n_scalar: int, n_vector: int) -> float:
    """Estimated peak bytes of ``FluidModel.build(basis, scalar)`` above what the bases
    hold. The products with the face-by-function and face-by-field arrays run in blocks
    of functions or fields and the P1 curl is kept factored (no (N, F, 3) rotated
    gradients, no (V, N) vertex functions), so what grows with F is the fields'
    component coefficients (an F × k product with ambient storage), the sparse P1
    curl and the blocks: about ``F (k + N + 12)`` doubles and 16 MiB. Fitted at levels
    5-6 with k = 300, N = 400, ambient storage: measured 112 / 454 MiB (frames 59 /
    245), estimated 127 / 461; level 7 with frames 946, estimated 1,796. The split
    between the k and N terms is not measured."""
    return 8.0 * n_faces * (n_vector + n_scalar + 12.0) + 16.0 * 2**20


def fluid_tensor_bytes(n_faces: int, n_subspace: int) -> float:
    """Estimated peak bytes of ``model.reduced()`` (the exponential integrators'
    (r, r, r) advection tensor, built on first use). It runs in chunks of 256 faces
    (``covder.apps.fluids.model.TENSOR_FACE_CHUNK``); what grows with F is the
    components' P1 functions (V, 3r) and the sparse frame gradient: about ``2.2 F r``
    doubles, the tensor and 32 MiB (with r = 143 and frame storage, each level in a
    fresh process: measured 98 / 248 / 745 MiB at levels 5 / 6 / 7 and 2,658 MiB in the
    level-8 pipeline, estimated 103 / 251 / 841 / 3,200)."""
    return 8.0 * (2.2 * n_faces * n_subspace + n_subspace**3) + 32.0 * 2**20


def _too_large(what: str, need: float) -> str | None:
    """A refusal (the estimate against the memory available now), or None."""
    free = available_bytes()
    if need <= free:
        return None
    return f"refused: {what} needs about {need / _GIB:.1f} GiB, {free / _GIB:.1f} GiB available"


def _summary(rows: list[dict], level: int, stopped: str | None) -> dict:
    done = [r["stage"] for r in rows]
    complete = done == list(STAGES)
    seconds = float(sum(r["seconds"] for r in rows))
    peak = float(max(r["process_peak_mb"] for r in rows))
    return {"stage": "pipeline", "call": " → ".join(done) + ("" if complete else " (stopped)"),
            "level": level, "faces": rows[0]["faces"], "seconds": seconds,
            "cpu_s": float(sum(r["cpu_s"] for r in rows)),
            "peak_mb": float(max(r["peak_mb"] for r in rows)), "process_peak_mb": peak,
            "bar_seconds": BAR_SECONDS, "bar_peak_mb": BAR_PEAK_MB,
            "check": stopped, "within_bars": bool(complete and seconds <= BAR_SECONDS
                                                  and peak <= BAR_PEAK_MB),
            "loadavg": loadavg()}


def bench_million(levels: Iterable[int] = (8,), n_vector: int = 300, n_scalar: int = 400,
                  n_steps: int = 200, runner: Runner | None = None,
                  ambient_budget: float | None = None) -> pd.DataFrame:
    """Issue 26 item 3: the pipeline of the module docstring on the jittered sphere of
    each level (8: 1,310,720 faces), each level in one fresh worker (``runner``,
    default ``Runner("fresh")``), with ``n_vector`` fields, ``n_scalar`` scalar
    functions (the fluid's N_f) and ``n_steps`` fluid steps; ``ambient_budget`` is the
    VectorBasis's (0: its fields in face frames at any level, as level 8's are).

    Returns one row per stage (:data:`STAGES`) and a ``pipeline`` row per level,
    columns :data:`COLUMNS` (module docstring). A stage whose estimated peak exceeds
    the memory available is not started, and a stage that fails (or whose worker is
    killed) ends its level's pipeline: a line on stderr, the reason in the pipeline
    row's ``check``, the stages before it kept, ``within_bars`` False."""
    runner = runner or Runner("fresh")
    rows: list[dict] = []
    for L in levels:
        t0 = time.perf_counter()
        with tempfile.TemporaryDirectory(prefix="covder-million-") as tmp:
            path = os.path.join(tmp, "rows.jsonl")
            open(path, "w").close()
            ok = safe_run(runner, "million", L, _w_million, level=L, n_vector=n_vector,
                          n_scalar=n_scalar, n_steps=n_steps, rows_path=path,
                          ambient_budget=ambient_budget)
            with open(path) as fh:  # what the worker finished, even if it was killed
                done = [json.loads(line) for line in fh if line.strip()]
        stopped = [d["stopped"] for d in done if "stopped" in d]
        done = [d for d in done if "stopped" not in d]
        if not done:
            continue
        why = (stopped[0] if stopped else None if ok else
               f"{_next(done)}: the worker died (killed?)")
        summary = _summary(done, L, why)
        progress("million pipeline", L, summary["seconds"],
                 f"[peak {summary['process_peak_mb']:.0f} MiB; worker "
                 f"{time.perf_counter() - t0:.0f} s; within bars: {summary['within_bars']}]")
        rows += [*done, summary]
    return pd.DataFrame(rows).reindex(columns=COLUMNS)
