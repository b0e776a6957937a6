"""The aggregation steps shared by several table rules: per-level or per-run csv rows
stacked into one table, optionally with the log–log slopes of each group."""

from __future__ import annotations

import logging
import os
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import pandas as pd

from covder.experiments.convergence import fit_slopes
from covder.tools.provenance import write_table

__all__ = ["stack_csv", "write_stacked", "write_slope_tables"]

Paths = Sequence[str | os.PathLike]


def stack_csv(paths: Paths) -> pd.DataFrame:
    """The rows of the csv files ``paths``, one after the other, renumbered."""
    return pd.concat([pd.read_csv(p) for p in paths], ignore_index=True)


def write_stacked(pairs: Iterable[tuple[Paths, str | os.PathLike]], *,
                  config: Mapping[str, Any] | None, inputs: Paths,
                  log: logging.Logger, head: int | None = 40) -> None:
    """For each ``(rows, out)``: the stacked ``rows`` written to ``out`` with its
    provenance sidecar (of ``config`` and ``inputs``), its first ``head`` rows logged
    (all with None)."""
    for rows, out in pairs:
        df = stack_csv(rows)
        log.info("%s:\n%s", out, (df if head is None else df.head(head)).to_string())
        write_table(df, out, config=config, inputs=inputs)


def write_slope_tables(rows: Paths, by: Sequence[str], table_out: str | os.PathLike,
                       slopes_out: str | os.PathLike, *, config: Mapping[str, Any] | None,
                       log: logging.Logger) -> None:
    """A convergence series' two tables: the stacked per-level ``rows`` (sorted by
    ``by`` and level, each with its group's slope) and the slopes of each group of
    ``by`` (:func:`covder.experiments.convergence.fit_slopes`), with sidecars."""
    by = list(by)
    table = stack_csv(rows).sort_values([*by, "level"], ignore_index=True)
    slopes = fit_slopes(table, by)
    log.info("slopes:\n%s", slopes.to_string())
    table = table.merge(slopes[[*by, "slope"]], on=by, how="left")
    write_table(table, table_out, config=config, inputs=rows)
    write_table(slopes, slopes_out, config=config, inputs=rows)
