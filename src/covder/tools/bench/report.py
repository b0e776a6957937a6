"""The outputs: CSV tables (atomic), the log-log scaling plot and ``README.md`` (method,
machine, versions, source digests, the tables in markdown)."""

from __future__ import annotations

import contextlib
import os
import platform
from pathlib import Path

import numpy as np
import pandas as pd

from covder.core.io import atomic_path
from covder.tools.bench.runner import MEMORY_METHOD

__all__ = ["write_csv", "plot_scaling", "write_readme", "TABLE_TITLES"]


def write_csv(df: pd.DataFrame, path: str | os.PathLike) -> None:
    """Write a table atomically (temporary file in the same folder, then rename)."""
    with atomic_path(path) as tmp:
        df.to_csv(tmp, index=False, float_format="%.6g")


def _series(tables: dict[str, pd.DataFrame]) -> list[tuple[str, pd.DataFrame]]:
    """(label, frame with faces / seconds / peak_mb) for each line of the plot."""
    out: list[tuple[str, pd.DataFrame]] = []
    cd = tables.get("covariant_derivative")
    if cd is not None and len(cd):
        for label, t, m in (
            ("covder D̃_U assembly", "covder_assembly_s", "covder_assembly_peak_mb"),
            ("covder ∇̃_U V (end to end)", "covder_total_s", "covder_peak_mb"),
            ("lagrange covariant_derivative()", "lagrange_s", "lagrange_peak_mb"),
        ):
            out.append((label, cd.rename(columns={t: "seconds", m: "peak_mb"})))
    names = {
        "vector_basis": "covder VectorBasis",
        "scalar_basis": "covder ScalarBasis",
        "laplacian1_direct": "direct 1-form eigsh",
        "nabla_u_matrix": "covder nabla_u_matrix",
    }
    for key in ("bases", "nabla_u"):
        df = tables.get(key)
        if df is None or not len(df):
            continue
        for task, label in names.items():
            sub = df[df["task"] == task]
            if len(sub):
                size = int(sub["size"].iloc[0])
                out.append((f"{label} ({size})", sub))
    ev = tables.get("eigensolvers")
    if ev is not None and len(ev):
        for (task, solver), sub in ev.groupby(["task", "solver"], sort=False):
            name = "ScalarBasis" if task == "scalar_basis" else "VectorBasis"
            label = ("textbook eigsh (2-form pencil)" if solver == "textbook"
                     else f"{name} {solver}")
            out.append((f"{label} ({int(sub['size'].iloc[0])})", sub))
    pe = tables.get("peers")
    if pe is not None and len(pe):
        for (tool, op), sub in pe.groupby(["tool", "operation"], sort=False):
            if op in ("differential_operators", "transport_tangent_vector"):
                continue  # setup and warm repeats: in the CSV, not worth a line
            out.append((f"{tool} {op}", sub))
    return out


def plot_scaling(tables: dict[str, pd.DataFrame], path: str | os.PathLike) -> None:
    """Log-log wall time (left) and peak memory (right) against face count, one line
    per task; dashed grey: slope 1 (linear in the face count)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    series = _series(tables)
    fig, (ax_t, ax_m) = plt.subplots(1, 2, figsize=(14, 6.2))
    markers = "osD^v<>phX*P"
    palette = plt.get_cmap("tab20").colors
    colors = [palette[i] for i in (*range(0, 20, 2), *range(1, 20, 2))]
    all_faces = []
    for i, (label, df) in enumerate(series):
        df = df.sort_values("faces")
        f = df["faces"].to_numpy(float)
        t = df["seconds"].to_numpy(float)
        mem = df["peak_mb"].to_numpy(float)
        kw = {"marker": markers[i % len(markers)], "label": label, "ms": 5,
              "color": colors[i % len(colors)],
              "ls": "--" if label.startswith(("lagrange", "potpourri3d")) else "-"}
        ok = np.isfinite(t) & (t > 0)
        if ok.any():
            ax_t.plot(f[ok], t[ok], **kw)
            all_faces.extend(f[ok])
        ok = np.isfinite(mem) & (mem > 0.05)  # below ~50 KiB the RSS delta is noise
        if ok.any():
            ax_m.plot(f[ok], mem[ok], **kw)
    for ax, ylabel, title in ((ax_t, "wall time [s]", "time (best of 3 below 1 s)"),
                              (ax_m, "peak memory above baseline [MiB]", "peak memory")):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("faces (icosphere)")
        ax.set_ylabel(ylabel)
        ax.set_title(title)
        ax.grid(True, which="both", alpha=0.3)
    if all_faces:
        lo, hi = min(all_faces), max(all_faces)
        ref = np.array([lo, hi])
        for ax in (ax_t, ax_m):
            if not ax.lines:
                continue
            ax.autoscale_view()
            ylo, yhi = ax.get_ylim()
            ax.plot(ref, np.sqrt(ylo * yhi) * ref / np.sqrt(lo * hi), color="0.6", ls=":",
                    lw=1, label="∝ faces")
    handles, labels = ax_t.get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=4, fontsize=8, frameon=False)
    fig.suptitle(f"covder benchmarks ({platform.machine()}, {os.cpu_count()} cores)")
    fig.tight_layout(rect=(0, 0.14, 1, 0.96))
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)


def _markdown(df: pd.DataFrame) -> str:
    try:
        return df.to_markdown(index=False, floatfmt=".4g")
    except ImportError:  # tabulate not installed
        return "```\n" + df.to_string(index=False) + "\n```"


def _versions() -> dict[str, str]:
    from covder.tools.provenance import package_versions

    found = package_versions(("covder", "numpy", "scipy", "pandas", "adobe-lagrange",
                              "potpourri3d", "pymeshlab"))
    return {"python": platform.python_version(),
            **{k: v or "not installed" for k, v in found.items()}}


#: the covder modules whose sources the README digests (a module or a package),
#: relative to the package
DIGESTED = ("core/mesh", "core/validation", "core/dec", "core/operators", "core/io",
            "shapes/generated", "shapes/analytic", "reduced/eigensolver", "reduced/basis",
            "reduced/scalar_basis", "reduced/vector_basis", "reduced/forms",
            "reduced/operators", "tools/bench")


def _source_digests() -> dict[str, str]:
    """Short SHA-256 of each covder source module, one over all files of a package
    (the library changes between runs)."""
    import hashlib

    root = Path(__file__).parents[2]  # src/covder
    out = {}
    for name in DIGESTED:
        if (root / f"{name}.py").exists():
            key, files = f"{name}.py", [root / f"{name}.py"]
        else:
            key, files = f"{name}/*.py", sorted((root / name).glob("*.py"))
        if files:
            h = hashlib.sha256()
            for f in files:
                h.update(f.read_bytes())
            out[key] = h.hexdigest()[:10]
    return out


def _cpu_model() -> str:
    with contextlib.suppress(OSError):
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    return platform.processor() or "unknown"


#: Each benchmark table (``<key>.csv``) and its heading in README.md and the docs.
TABLE_TITLES = {"covariant_derivative": "Covariant derivative (tasks 1-2)",
                "bases": "Bases (task 3)",
                "eigensolvers": "Eigensolvers: spectrum-slicing Lanczos vs ARPACK and the "
                                "textbook eigsh, one process per level",
                "scale": "Eigenbases at 1.3 M faces, one process each (peak above the mesh)",
                "million": "A million-face scan end to end, one process (per stage, and "
                           "the issue's bars)",
                "nabla_u": "nabla_u_matrix (task 5)",
                "peers": "Peers (task 4)",
                "fluids": "Fluids: model build, one rhs, 1000 steps (inviscid and ν = 0.05)",
                "transport": "Beyond the paper: full-resolution transport (one turn)",
                "curvature": "Beyond the paper: shape operator vs lagrange (ellipsoid)",
                "connection": "Beyond the paper: connection Laplacian vs peers (sphere)"}


def write_readme(tables: dict[str, pd.DataFrame], path: str | os.PathLike, *,
                 mode: str, elapsed: float, load: tuple[float, float]) -> None:
    """The results' ``README.md``: the run (``mode``, ``elapsed`` s, load average at
    start and end), machine, versions, source digests, the method, and each table."""
    v = _versions()
    lines = [
        "# covder benchmarks",
        "",
        f"Written by `covder bench` ({mode} run, {elapsed:.0f} s).",
        "",
        f"* Machine: {_cpu_model()}, {os.cpu_count()} cores; load average "
        f"{load[0]:.2f} at start, {load[1]:.2f} at end (other jobs inflate times).",
        "* Versions: " + ", ".join(f"{k} {val}" for k, val in v.items()),
        "* covder sources (sha256[:10]): "
        + ", ".join(f"{k} {h}" for k, h in _source_digests().items()),
        f"* BLAS threads: OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', 'unset')}"
        f", OMP_NUM_THREADS={os.environ.get('OMP_NUM_THREADS', 'unset')}",
        "* Time: `time.perf_counter`; best of 3 when the first call takes under 1 s, "
        "else one run (`runs` columns).",
        f"* Memory: {MEMORY_METHOD}. Setup (imports, mesh, input fields, prebuilt "
        "operators) is excluded. `children_peak_mb`: largest forked child (VectorBasis "
        "runs its two scalar eigensolves in two processes on large meshes). Per level, "
        "ScalarBasis, VectorBasis (given that ScalarBasis) and nabla_u_matrix run one "
        "after the other in one worker, each with its own peak reset.",
        "* `laplacian1_direct`: one `scipy.sparse.linalg.eigsh` on the 1-form pencil "
        "(k = 300, sigma = -0.01/area, which='LM', the library's SuperLU factorisation, "
        "ncv, v0 and tol; no completeness check), pencil assembly included. "
        "`eig_mismatches`: eigenvalues differing from the split solve by > 1e-6 "
        "(members of the sphere's clusters that single-vector Lanczos missed).",
        "* Meshes: icosphere level L (20·4^L faces), U = rotation field about x, "
        "V = tangent gradient of z, both sampled at face points of the unit sphere.",
        "* `ratio` = lagrange_s / covder_assembly_s (operator assembly vs operator "
        "assembly); `ratio_total` = lagrange_s / covder_total_s (covder's public "
        "`covariant_derivative(..., n_scalar=None)` end to end). Note the operators differ: "
        "lagrange's is U-independent, maps per-vertex 2-D tangent vectors to per-face "
        "2×2 Jacobians ((4F)×(2V), de Goes et al. 2020); covder's D̃_U is F×F for a "
        "given U (eq. 9). lagrange runs multi-threaded (TBB), covder single-threaded.",
        "",
    ]
    for key, title in TABLE_TITLES.items():
        df = tables.get(key)
        if df is None or not len(df):
            continue
        lines += [f"## {title}: `{key}.csv`", "", _markdown(df), ""]
    lines += ["![scaling](scaling.png)", ""]
    with atomic_path(path) as tmp, open(tmp, "w") as fh:
        fh.write("\n".join(lines))

