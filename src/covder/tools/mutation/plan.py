"""How many mutants each module has, how long running them takes, and the stock
cosmic-ray configuration of a module."""

from __future__ import annotations

import json
import shlex
import tempfile
from pathlib import Path

from covder.tools.mutation import RESULTS_PATH, ModuleTarget, MutationConfig, mutable_items
from covder.tools.mutation.run import session_paths

__all__ = ["count_mutants", "plan", "cosmic_ray_config"]


def count_mutants(target: ModuleTarget, config: MutationConfig, root: Path) -> int:
    """The module's mutants with the configured operators (a throwaway session)."""
    import os

    from cosmic_ray.commands import init
    from cosmic_ray.work_db import WorkDB, use_db

    with tempfile.TemporaryDirectory() as tmp:
        cwd = os.getcwd()
        os.chdir(root)
        try:
            with use_db(str(Path(tmp) / "count.sqlite"), WorkDB.Mode.create) as db:
                init([target.source], db, {})
                return len(mutable_items(db.work_items, config,
                                         (root / target.source).read_text()))
        finally:
            os.chdir(cwd)


def _rates(timing: dict) -> tuple[float, float] | None:
    """(wall, CPU) seconds of a test process per mutant, measured with the coverage
    selection (the not-covered mutants, which cost nothing, included), or None."""
    if timing.get("selection") == "coverage" and timing.get("mutants") and (
            timing.get("cpu_seconds")):
        n = timing["mutants"]
        return timing["job_seconds"] / n, timing["cpu_seconds"] / n
    return None


def plan(targets: list[ModuleTarget], config: MutationConfig, root: Path,
         results: Path | None = None, jobs: int = 2) -> str:
    """A table: module, mutants, seconds per mutant (wall at the load it was measured
    at, and CPU: a quiet machine's wall time), from the module's own run with the
    coverage selection, else the mean of the measured modules of its layer, else of all
    measured modules; the totals for one job and, on a quiet machine, ``jobs``."""
    results = root / RESULTS_PATH if results is None else Path(results)
    rates: dict[str, tuple[float, float]] = {}
    for t in targets:
        _, meta_path = session_paths(t, results)
        if meta_path.exists():
            rate = _rates(json.loads(meta_path.read_text()).get("timing", {}))
            if rate is not None:
                rates[t.module] = rate
    by_layer: dict[str, list[tuple[float, float]]] = {}
    for t in targets:
        if t.module in rates:
            by_layer.setdefault(t.layer, []).append(rates[t.module])

    def mean(values):
        return tuple(sum(v[i] for v in values) / len(values) for i in range(2))

    rows, wall, cpu, measured_n, all_n = [], 0.0, 0.0, 0, 0
    for t in targets:
        n = count_mutants(t, config, root)
        all_n += n
        if t.module in rates:
            (w, c), how = rates[t.module], "measured"
            measured_n += n
        elif by_layer.get(t.layer):
            (w, c), how = mean(by_layer[t.layer]), f"{t.layer} mean"
        elif rates:
            (w, c), how = mean(list(rates.values())), "mean of all measured"
        else:
            (w, c), how = (float("nan"), float("nan")), "nothing measured yet"
        if w == w:
            wall, cpu = wall + n * w, cpu + n * c
        rows.append(f"{t.module:40s} {n:6d} {w:7.2f} s {c:7.2f} s  {n * c / 3600:6.2f} h  "
                    f"({how})")
    return "\n".join([
        f"{'module':40s} {'mutants':>6s} {'wall/mut':>9s} {'CPU/mut':>9s} {'CPU':>8s}",
        *rows,
        f"total: {wall / 3600:.2f} h with 1 job at the load of the measurements, "
        f"{cpu / 3600:.2f} h of CPU: about {cpu / 3600 / jobs:.2f} h with {jobs} jobs on a "
        f"quiet {jobs}-core machine (measured rates: modules with {measured_n} of the "
        f"{all_n} mutants; the coverage runs, once per test selection, come on top)"])


def cosmic_ray_config(target: ModuleTarget, config: MutationConfig) -> str:
    """The module's configuration for the stock ``cosmic-ray init`` / ``exec``: the same
    module, tests and time limit; the unused operators are then marked skipped with
    ``cr-filter-operators`` and the ``exclude-operators`` list written here."""
    from cosmic_ray.plugins import operator_names

    command = " ".join(["python -m pytest", *map(shlex.quote, config.pytest_args),
                        *map(shlex.quote, target.tests)])
    unused = sorted(set(operator_names()) - set(config.operators))
    excluded = ",\n    ".join(json.dumps("^" + name + "$") for name in unused)
    return (f'[cosmic-ray]\nmodule-path = "{target.source}"\ntimeout = 600.0\n'
            f'excluded-modules = []\ntest-command = {json.dumps(command)}\n\n'
            f'[cosmic-ray.distributor]\nname = "local"\n\n'
            f'[cosmic-ray.filters.operators-filter]\nexclude-operators = [\n    {excluded},\n]\n')
