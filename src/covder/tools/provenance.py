"""Where a result file came from: run logs and provenance sidecars for the workflow.

* :func:`log_to` sends a workflow script's logging, warnings and uncaught exception
  to its log file (the rule's ``log:``).
* :func:`provenance` collects what produced a result (covder and dependency
  versions, the git commit, the resolved config, the inputs' checksums);
  :func:`write_provenance` writes it as ``<result>.provenance.json`` beside the result.
* :func:`write_table` writes a table (csv, atomically) and its provenance sidecar;
  :func:`write_csv` an intermediate table (a job's rows) without one.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import json
import logging
import os
import platform
import subprocess
import sys
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from covder.core.io import atomic_path

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["log_to", "provenance", "write_provenance", "write_table", "write_csv",
           "sidecar_path", "git_commit", "PACKAGES", "package_versions"]

#: distributions whose versions a provenance record lists
PACKAGES = ("covder", "numpy", "scipy", "pandas", "matplotlib", "pymeshlab", "snakemake")


def log_to(path: str | os.PathLike, level: int = logging.INFO) -> logging.Logger:
    """Route logging, :mod:`warnings` and an uncaught exception's traceback to ``path``.

    The file is truncated first.

    Parameters
    ----------
    path : str or os.PathLike
        The log file (a rule's ``log:``).
    level : int, optional
        The lowest level logged.

    Returns
    -------
    logging.Logger
        The ``covder.workflow`` logger.

    Examples
    --------
    >>> import os, tempfile
    >>> import pandas as pd
    >>> from covder.tools import provenance
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = os.path.join(tmp, "rule.log")
    ...     log = provenance.log_to(path)
    ...     log.info("hello")
    ...     "hello" in open(path).read()
    True
    """
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    logging.basicConfig(filename=os.fspath(path), filemode="w", level=level, force=True,
                        format="%(asctime)s %(levelname)s %(name)s: %(message)s")
    logging.captureWarnings(True)
    log = logging.getLogger("covder.workflow")
    from covder.core.progress import enable_bars

    enable_bars(True)  # drawn only when stderr is a terminal (an interactive run)

    def excepthook(kind, value, tb):
        log.critical("uncaught exception", exc_info=(kind, value, tb))
        sys.__excepthook__(kind, value, tb)

    sys.excepthook = excepthook
    return log


def git_commit(directory: str | os.PathLike = ".") -> dict[str, Any] | None:
    """``{"commit": sha, "dirty": bool}`` of the git work tree at ``directory``.

    Parameters
    ----------
    directory : str or os.PathLike, optional

    Returns
    -------
    dict or None
        None when there is no git, no repository or no commit yet.

    Examples
    --------
    >>> import tempfile
    >>> from covder.tools.provenance import git_commit
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     git_commit(tmp) is None  # not a repository
    True
    """
    def run(*args: str) -> str:
        return subprocess.run(["git", "-C", os.fspath(directory), *args], check=True,
                              capture_output=True, text=True, timeout=10).stdout.strip()

    try:
        sha = run("rev-parse", "HEAD")
        dirty = bool(run("status", "--porcelain", "--untracked-files=no"))
    except (OSError, subprocess.SubprocessError):
        return None
    return {"commit": sha, "dirty": dirty}


def package_versions(dists: Iterable[str] = PACKAGES) -> dict[str, str | None]:
    """The installed version of each distribution (None where it is not installed).

    The one place covder collects versions (provenance records, the benchmark README).

    Parameters
    ----------
    dists : iterable of str, optional
        Distribution names (default :data:`PACKAGES`).

    Returns
    -------
    dict of str to str or None

    Examples
    --------
    >>> from covder.tools.provenance import package_versions
    >>> versions = package_versions(["numpy", "no-such-distribution"])
    >>> versions["no-such-distribution"], isinstance(versions["numpy"], str)
    (None, True)
    """
    import importlib.metadata  # loads the email package: only the sidecars need it

    out: dict[str, str | None] = {}
    for dist in dists:
        try:
            out[dist] = importlib.metadata.version(dist)
        except importlib.metadata.PackageNotFoundError:
            out[dist] = None
    return out


def _sha256(path: str | os.PathLike) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _plain(obj: Any) -> Any:
    """A JSON-ready copy of a (snakemake) config: mappings and sequences to dict/list."""
    if isinstance(obj, Mapping):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if obj is None or isinstance(obj, (bool, int, float, str)):
        return obj
    return str(obj)


def provenance(
    config: Mapping[str, Any] | None = None,
    inputs: Iterable[str | os.PathLike] = (),
    directory: str | os.PathLike = ".",
) -> dict[str, Any]:
    """The provenance record of a result.

    Creation time (UTC), Python and package versions (:data:`PACKAGES`), the git commit
    of ``directory`` (None outside a repository), the resolved ``config`` and each
    input's size and SHA-256.

    Parameters
    ----------
    config : mapping, optional
        The resolved config.
    inputs : iterable of path, optional
        The input files.
    directory : str or os.PathLike, optional
        The git work tree.

    Returns
    -------
    dict

    Examples
    --------
    >>> from covder.tools.provenance import provenance
    >>> sorted(provenance({"level": 1}))
    ['config', 'created', 'git', 'inputs', 'platform', 'python', 'versions']
    """
    return {
        "created": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "python": platform.python_version(),
        "platform": platform.platform(),
        "versions": package_versions(PACKAGES),
        "git": git_commit(directory),
        "config": _plain(config) if config is not None else None,
        "inputs": [{"path": os.fspath(p), "bytes": os.path.getsize(p), "sha256": _sha256(p)}
                   for p in inputs],
    }


def sidecar_path(result: str | os.PathLike) -> Path:
    """The provenance sidecar's path of a result.

    Parameters
    ----------
    result : str or os.PathLike

    Returns
    -------
    pathlib.Path

    Examples
    --------
    >>> from covder.tools.provenance import sidecar_path
    >>> str(sidecar_path("results/tables/x.csv"))
    'results/tables/x.provenance.json'
    """
    result = Path(result)
    return result.with_name(result.stem + ".provenance.json")


def write_provenance(
    result: str | os.PathLike,
    config: Mapping[str, Any] | None = None,
    inputs: Iterable[str | os.PathLike] = (),
    directory: str | os.PathLike = ".",
) -> Path:
    """Write :func:`provenance` as the sidecar of ``result``, atomically.

    Parameters
    ----------
    result : str or os.PathLike
        The result the record describes.
    config, inputs, directory : optional
        As in :func:`provenance`.

    Returns
    -------
    pathlib.Path
        The sidecar's path (:func:`sidecar_path`).

    Examples
    --------
    >>> import os, tempfile
    >>> import pandas as pd
    >>> from covder.tools import provenance
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     provenance.write_provenance(os.path.join(tmp, "x.csv")).name
    'x.provenance.json'
    """
    record = {"result": os.fspath(result), **provenance(config, inputs, directory)}
    path = sidecar_path(result)
    with atomic_path(path) as tmp, open(tmp, "w") as fh:
        json.dump(record, fh, indent=2)
        fh.write("\n")
    return path


def write_csv(table: pd.DataFrame, path: str | os.PathLike) -> Path:
    r"""Write ``table`` to ``path`` as csv without its index, atomically.

    A temporary file, then a rename: a killed job leaves no truncated table.

    Parameters
    ----------
    table : pandas.DataFrame
    path : str or os.PathLike

    Returns
    -------
    pathlib.Path
        ``path``.

    Examples
    --------
    >>> import os, tempfile
    >>> import pandas as pd
    >>> from covder.tools import provenance
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = provenance.write_csv(pd.DataFrame({"a": [1]}), os.path.join(tmp, "x.csv"))
    ...     path.read_text()
    'a\n1\n'
    """
    with atomic_path(path) as tmp:
        table.to_csv(tmp, index=False)
    return Path(path)


def write_table(
    table: pd.DataFrame,
    path: str | os.PathLike,
    *,
    config: Mapping[str, Any] | None,
    inputs: Iterable[str | os.PathLike],
    directory: str | os.PathLike = ".",
) -> Path:
    """A result table: ``table`` as csv at ``path``, then its provenance sidecar.

    :func:`write_csv`, then :func:`write_provenance` of ``config`` and ``inputs``.

    Parameters
    ----------
    table : pandas.DataFrame
    path : str or os.PathLike
        The csv written.
    config : mapping or None
        The resolved config.
    inputs : iterable of path
        The input files.
    directory : str or os.PathLike, optional
        The git work tree.

    Returns
    -------
    pathlib.Path
        The sidecar's path.

    Examples
    --------
    >>> import os, tempfile
    >>> import pandas as pd
    >>> from covder.tools import provenance
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = os.path.join(tmp, "x.csv")
    ...     sidecar = provenance.write_table(pd.DataFrame({"a": [1]}), path, config={},
    ...                                      inputs=[])
    ...     sorted(os.listdir(tmp))
    ['x.csv', 'x.provenance.json']
    """
    write_csv(table, path)
    return write_provenance(path, config=config, inputs=inputs, directory=directory)
