"""Compare two runs' result tables: the reproducibility check behind the robustness
tests and the SLURM-vs-local cluster test.

Two runs of the workflow must give the same numbers: every ``results/tables/*.csv`` of
one run is compared with the other's, numeric columns to a relative tolerance
(default 1e-10), everything else exactly. Wall-clock columns (``time_*``, ``seconds*``,
``*_seconds``, ``wall*`` and the listed per-table ones) measure the machine, not the
method, and are skipped.

    covder compare-tables run_a/results/tables run_b/results/tables
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np
import pandas as pd

__all__ = ["TIMING_COLUMNS", "is_timing_column", "compare_tables", "compare_table_dirs"]

# Columns holding wall-clock times; matched by name. "t" (simulated time) is a result.
TIMING_COLUMNS = re.compile(r"^(time_.*|.*_time|seconds.*|.*_seconds|wall.*|peak_.*|.*_mib)$")
# Tables whose plain "time" column is a wall-clock time (elsewhere it is simulated time).
TIMING_BY_TABLE = {"fig07_transport_smoothness": {"time"}, "fullres_singularities": {"time"}}


def is_timing_column(table: str, column: str) -> bool:
    """Whether ``column`` of table ``table`` is a wall-clock measurement.

    Timing columns differ between runs and are not compared.

    Parameters
    ----------
    table : str
        The table's file stem.
    column : str
        The column's name.

    Returns
    -------
    bool

    Examples
    --------
    >>> from covder.tools.compare import is_timing_column
    >>> [is_timing_column("fig06_transport", c) for c in ("time_expm", "angle_error")]
    [True, False]
    """
    return bool(TIMING_COLUMNS.match(column)) or column in TIMING_BY_TABLE.get(table, ())


def compare_tables(a: pd.DataFrame, b: pd.DataFrame, name: str = "table",
                   rtol: float = 1e-10, atol: float = 0.0, ctol: float = 0.0) -> list[str]:
    """Differences between two versions of one table, as readable lines (empty: equal).

    Numeric columns agree when ``|a − b| ≤ atol + ctol·S + rtol·max(|a|, |b|)``, S the
    column's largest magnitude in either table (NaN equals NaN): ``ctol`` lets values
    at round-off level in a column of O(1) values (an analytically zero residual, the
    slope fitted through such values) differ without hiding a relative change of an
    ordinary value. Other columns must be identical. Shapes and column names must
    match.

    Parameters
    ----------
    a, b : pandas.DataFrame
        The two versions.
    name : str, optional
        The table's name in the lines.
    rtol, atol, ctol : float, optional
        The tolerances above.

    Returns
    -------
    list of str
        One line per difference.

    Examples
    --------
    >>> import pandas as pd
    >>> from covder.tools.compare import compare_tables
    >>> a = pd.DataFrame({"x": [1.0, 2.0]})
    >>> compare_tables(a, a.copy())
    []
    >>> compare_tables(a, pd.DataFrame({"x": [1.0, 2.1]}), "demo")
    ['demo.x: 1 value(s) differ, first at row 1: 2.0 vs 2.1']
    """
    problems: list[str] = []
    if list(a.columns) != list(b.columns):
        return [f"{name}: columns differ: {list(a.columns)} vs {list(b.columns)}"]
    if len(a) != len(b):
        return [f"{name}: {len(a)} rows vs {len(b)}"]
    for col in a.columns:
        if is_timing_column(name, col):
            continue
        x, y = a[col], b[col]
        if pd.api.types.is_numeric_dtype(x) and pd.api.types.is_numeric_dtype(y):
            xv, yv = x.to_numpy(np.float64), y.to_numpy(np.float64)
            both_nan = np.isnan(xv) & np.isnan(yv)
            finite = np.concatenate([np.abs(xv), np.abs(yv)])
            finite = finite[np.isfinite(finite)]
            floor = atol + ctol * (float(finite.max()) if finite.size else 0.0)
            with np.errstate(invalid="ignore"):
                bad = ~both_nan & ~(np.abs(xv - yv)
                                    <= floor + rtol * np.maximum(np.abs(xv), np.abs(yv)))
            if bad.any():
                i = int(np.flatnonzero(bad)[0])
                problems.append(f"{name}.{col}: {int(bad.sum())} value(s) differ, first at "
                                f"row {i}: {float(xv[i])!r} vs {float(yv[i])!r}")
        elif not x.astype(str).equals(y.astype(str)):
            i = int(np.flatnonzero(x.astype(str).to_numpy() != y.astype(str).to_numpy())[0])
            problems.append(f"{name}.{col}: row {i}: {x.iloc[i]!r} vs {y.iloc[i]!r}")
    return problems


def compare_table_dirs(a: str | os.PathLike, b: str | os.PathLike, rtol: float = 1e-10,
                       atol: float = 0.0, ctol: float = 0.0) -> tuple[int, list[str]]:
    """Compare every ``*.csv`` in directory ``a`` with the same file in ``b``.

    A table present in only one directory is a difference.

    Parameters
    ----------
    a, b : str or os.PathLike
        The two results/tables directories.
    rtol, atol, ctol : float, optional
        The tolerances of :func:`compare_tables`.

    Returns
    -------
    count : int
        The number of tables compared.
    lines : list of str
        The differences.

    Examples
    --------
    >>> import os, tempfile
    >>> import pandas as pd
    >>> from covder.tools.compare import compare_table_dirs
    >>> with tempfile.TemporaryDirectory() as a, tempfile.TemporaryDirectory() as b:
    ...     pd.DataFrame({"x": [1.0]}).to_csv(os.path.join(a, "t.csv"), index=False)
    ...     pd.DataFrame({"x": [1.0]}).to_csv(os.path.join(b, "t.csv"), index=False)
    ...     compare_table_dirs(a, b)
    (1, [])
    """
    a, b = Path(a), Path(b)
    names_a = {p.name for p in a.glob("*.csv")}
    names_b = {p.name for p in b.glob("*.csv")}
    problems = [f"{n}: only in {a}" for n in sorted(names_a - names_b)]
    problems += [f"{n}: only in {b}" for n in sorted(names_b - names_a)]
    common = sorted(names_a & names_b)
    for n in common:
        problems += compare_tables(pd.read_csv(a / n), pd.read_csv(b / n), Path(n).stem,
                                   rtol=rtol, atol=atol, ctol=ctol)
    if not common:
        problems.append(f"no tables to compare in {a} and {b}")
    return len(common), problems
