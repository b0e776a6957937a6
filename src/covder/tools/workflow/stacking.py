"""The aggregation steps shared by several table rules: per-level or per-run csv rows
stacked into one table, optionally with the log–log slopes of each group."""

from __future__ import annotations

import logging
import os
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import pandas as pd

from covder.tools.provenance import write_table

__all__ = ["stack_csv", "write_stacked", "write_slope_tables"]

Paths = Sequence[str | os.PathLike]


def stack_csv(paths: Paths) -> pd.DataFrame:
    """The rows of the csv files ``paths``, one after the other, renumbered.

    Parameters
    ----------
    paths : sequence of path

    Returns
    -------
    pandas.DataFrame

    Examples
    --------
    >>> import os, tempfile
    >>> import pandas as pd
    >>> from covder.tools.workflow.stacking import stack_csv
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     paths = [os.path.join(tmp, f"L{level}.csv") for level in (1, 2)]
    ...     for level, path in zip((1, 2), paths):
    ...         pd.DataFrame({"level": [level]}).to_csv(path, index=False)
    ...     stack_csv(paths)["level"].tolist()
    [1, 2]
    """
    return pd.concat([pd.read_csv(p) for p in paths], ignore_index=True)


def write_stacked(pairs: Iterable[tuple[Paths, str | os.PathLike]], *,
                  config: Mapping[str, Any] | None, inputs: Paths,
                  log: logging.Logger, head: int | None = 40) -> None:
    """For each ``(rows, out)``: the stacked ``rows`` written to ``out`` with its sidecar.

    The provenance sidecar is of ``config`` and ``inputs``; the first ``head`` rows are
    logged (all with None).

    Parameters
    ----------
    pairs : iterable of (sequence of path, path)
        The csv files stacked and the table written.
    config : mapping or None
        The resolved config (for the sidecars).
    inputs : sequence of path
        The inputs recorded in the sidecars.
    log : logging.Logger
    head : int or None, optional

    Returns
    -------
    None

    Examples
    --------
    >>> import logging, os, tempfile
    >>> import pandas as pd
    >>> from covder.tools.workflow.stacking import write_stacked
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     part = os.path.join(tmp, "L1.csv")
    ...     pd.DataFrame({"level": [1]}).to_csv(part, index=False)
    ...     write_stacked([([part], os.path.join(tmp, "all.csv"))], config={}, inputs=[part],
    ...                   log=logging.getLogger("demo"))
    ...     sorted(os.listdir(tmp))
    ['L1.csv', 'all.csv', 'all.provenance.json']
    """
    for rows, out in pairs:
        df = stack_csv(rows)
        log.info("%s:\n%s", out, (df if head is None else df.head(head)).to_string())
        write_table(df, out, config=config, inputs=inputs)


def write_slope_tables(rows: Paths, by: Sequence[str], table_out: str | os.PathLike,
                       slopes_out: str | os.PathLike, *, config: Mapping[str, Any] | None,
                       log: logging.Logger) -> None:
    """A convergence series' two tables: the stacked rows and the slopes of each group.

    The stacked per-level ``rows`` (sorted by ``by`` and level, each with its group's
    slope) and the slopes of each group of ``by``
    (:func:`covder.experiments.convergence.fit_slopes`), with sidecars.

    Parameters
    ----------
    rows : sequence of path
        The per-level csv files.
    by : sequence of str
        The grouping columns.
    table_out, slopes_out : str or os.PathLike
        The two tables written.
    config : mapping or None
        The resolved config (for the sidecars).
    log : logging.Logger

    Returns
    -------
    None

    Examples
    --------
    >>> import logging, os, tempfile
    >>> import pandas as pd
    >>> from covder.tools.workflow.stacking import write_slope_tables
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     parts = []
    ...     for level, h, rmse in ((1, 0.2, 0.04), (2, 0.1, 0.01)):
    ...         parts.append(os.path.join(tmp, f"L{level}.csv"))
    ...         pd.DataFrame({"pair": ["a"], "level": [level], "h": [h], "rmse": [rmse]}
    ...                      ).to_csv(parts[-1], index=False)
    ...     out = os.path.join(tmp, "slopes.csv")
    ...     write_slope_tables(parts, ["pair"], os.path.join(tmp, "rows.csv"), out, config={},
    ...                        log=logging.getLogger("demo"))
    ...     round(float(pd.read_csv(out)["slope"].iloc[0]), 6)
    2.0
    """
    # the experiments layer (its bases, scipy) only for the slope tables, not every stacking
    from covder.experiments.convergence import fit_slopes

    by = list(by)
    table = stack_csv(rows).sort_values([*by, "level"], ignore_index=True)
    slopes = fit_slopes(table, by)
    log.info("slopes:\n%s", slopes.to_string())
    table = table.merge(slopes[[*by, "slope"]], on=by, how="left")
    write_table(table, table_out, config=config, inputs=rows)
    write_table(slopes, slopes_out, config=config, inputs=rows)
