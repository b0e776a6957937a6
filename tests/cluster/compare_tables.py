"""Compare the results/tables/*.csv of two workflow runs (SLURM vs local).

Usage: python tests/cluster/compare_tables.py DIR_A DIR_B [--counts FILE]

Both directories must hold the same set of csv files, each with the same columns and rows.
Numbers must agree to 1e-10 relative (abs diff <= 1e-10 * max(|a|, |b|) + 1e-14, the 1e-14
absorbing round-off on values that are zero in one run); NaN must meet NaN; text must match
exactly. Wall-clock columns (``time``, ``time_*``, ``seconds*``, ``*_seconds``) may differ:
their differences are listed, not counted. The provenance json files hold timestamps and are
not compared. Exit status 0 when everything agrees, 1 otherwise. --counts writes
"N passed, M failed" (tables) to FILE.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

import numpy as np
import pandas as pd

RTOL = 1e-10
ATOL = 1e-14
# Columns that hold measured wall-clock seconds. `time` is wall time in
# fig07_transport_smoothness but simulated time in fig13_periodic_frames; both are checked,
# a difference in either is only reported.
WALL_CLOCK = re.compile(r"^(time|time_.*|seconds.*|.*_seconds)$")


def compare_table(path_a: Path, path_b: Path) -> tuple[list[str], list[str], float]:
    """Return (errors, wall-clock notes, largest relative difference) for two csv files.

    The largest relative difference is over the numeric, non-wall-clock cells."""
    a = pd.read_csv(path_a)
    b = pd.read_csv(path_b)
    if list(a.columns) != list(b.columns):
        return [f"columns differ: {list(a.columns)} vs {list(b.columns)}"], [], np.nan
    if a.shape != b.shape:
        return [f"shape differs: {a.shape} vs {b.shape}"], [], np.nan
    errors: list[str] = []
    notes: list[str] = []
    worst = 0.0
    for col in a.columns:
        x, y = a[col], b[col]
        numeric = pd.api.types.is_numeric_dtype(x) and pd.api.types.is_numeric_dtype(y)
        if numeric:
            xv = x.to_numpy(dtype=np.float64)
            yv = y.to_numpy(dtype=np.float64)
            both_nan = np.isnan(xv) & np.isnan(yv)
            with np.errstate(invalid="ignore"):
                close = np.abs(xv - yv) <= RTOL * np.maximum(np.abs(xv), np.abs(yv)) + ATOL
            bad = ~(close | both_nan)
            if not WALL_CLOCK.match(col):
                scale = np.maximum(np.abs(xv), np.abs(yv))
                with np.errstate(invalid="ignore", divide="ignore"):
                    rel = np.where(scale > 0, np.abs(xv - yv) / scale, 0.0)
                rel = rel[~np.isnan(rel)]
                if rel.size:
                    worst = max(worst, float(rel.max()))
        else:
            bad = ~((x.astype(str) == y.astype(str)) | (x.isna() & y.isna())).to_numpy()
        if not bad.any():
            continue
        row = int(np.flatnonzero(bad)[0])
        msg = (
            f"column {col!r}: {int(bad.sum())} of {len(bad)} rows differ "
            f"(first: row {row}: {x.tolist()[row]!r} vs {y.tolist()[row]!r})"
        )
        (notes if WALL_CLOCK.match(col) else errors).append(msg)
    return errors, notes, worst


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument("dir_a", type=Path)
    parser.add_argument("dir_b", type=Path)
    parser.add_argument("--counts", type=Path, help='write "N passed, M failed" here')
    args = parser.parse_args(argv[1:])
    dir_a, dir_b = args.dir_a, args.dir_b
    names_a = {p.name for p in dir_a.glob("*.csv")}
    names_b = {p.name for p in dir_b.glob("*.csv")}
    failed = 0
    worst = 0.0
    if not names_a:
        print(f"FAIL no csv tables in {dir_a}")
        if args.counts:
            args.counts.write_text("0 passed, 1 failed\n")
        return 1
    for name in sorted(names_a ^ names_b):
        side = dir_a if name in names_a else dir_b
        print(f"FAIL {name}: only in {side}")
        failed += 1
    for name in sorted(names_a & names_b):
        errors, notes, rel = compare_table(dir_a / name, dir_b / name)
        worst = max(worst, rel) if not np.isnan(rel) else worst
        rows = len(pd.read_csv(dir_a / name))
        if errors:
            failed += 1
            print(f"FAIL {name}")
            for e in errors:
                print(f"     {e}")
        else:
            print(f"ok   {name} ({rows} rows)")
        for n in notes:
            print(f"     wall-clock, difference allowed: {name} {n}")
    total = len(names_a | names_b)
    print(
        f"{total - failed} of {total} tables agree (rtol {RTOL:g}, atol {ATOL:g}); "
        f"largest relative difference {worst:.3g}"
    )
    if args.counts:
        args.counts.write_text(f"{total - failed} passed, {failed} failed\n")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
