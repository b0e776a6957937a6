"""How many mutants each module has, how long running them takes, and the stock
cosmic-ray configuration of a module."""

from __future__ import annotations

import json
import shlex
import tempfile
from pathlib import Path

from covder.tools.mutation import RESULTS_PATH, ModuleTarget, MutationConfig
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
                used = set(config.operators)
                return sum(item.mutations[0].operator_name in used for item in db.work_items)
        finally:
            os.chdir(cwd)


def _rate(timing: dict) -> float | None:
    """Job-seconds per mutant measured with the coverage selection (not-covered mutants,
    which cost nothing, included), or None."""
    if timing.get("selection") == "coverage" and timing.get("mutants"):
        return timing["job_seconds"] / timing["mutants"]
    return None


def plan(targets: list[ModuleTarget], config: MutationConfig, root: Path,
         results: Path | None = None, jobs: int = 2) -> str:
    """A table: module, mutants, job-seconds per mutant (measured on the module with the
    coverage selection, else the mean of the measured modules of its layer, else of all
    measured modules), estimated hours with one job and with ``jobs``."""
    results = root / RESULTS_PATH if results is None else Path(results)
    rates: dict[str, float] = {}
    for t in targets:
        _, meta_path = session_paths(t, results)
        if meta_path.exists():
            rate = _rate(json.loads(meta_path.read_text()).get("timing", {}))
            if rate is not None:
                rates[t.module] = rate
    by_layer: dict[str, list[float]] = {}
    for t in targets:
        if t.module in rates:
            by_layer.setdefault(t.layer, []).append(rates[t.module])
    everything = list(rates.values())
    rows, total, measured_n = [], 0.0, 0
    for t in targets:
        n = count_mutants(t, config, root)
        if t.module in rates:
            per, how = rates[t.module], "measured"
            measured_n += n
        elif by_layer.get(t.layer):
            per, how = sum(by_layer[t.layer]) / len(by_layer[t.layer]), f"{t.layer} mean"
        elif everything:
            per, how = sum(everything) / len(everything), "mean of all measured"
        else:
            per, how = float("nan"), "nothing measured yet"
        total += n * per if per == per else 0.0
        rows.append(f"{t.module:40s} {n:6d} {per:8.2f} s  {n * per / 3600:6.2f} h  ({how})")
    return "\n".join([
        f"{'module':40s} {'mutants':>6s} {'s/mutant':>10s} {'1 job':>8s}", *rows,
        f"{'total':40s} {'':6s} {'':10s} {total / 3600:6.2f} h with 1 job, "
        f"{total / 3600 / jobs:.2f} h with {jobs} (measured on {measured_n} mutants; "
        "job-seconds on this machine at the load of those runs)"])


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
