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


def plan(targets: list[ModuleTarget], config: MutationConfig, root: Path) -> str:
    """A table: module, mutants, seconds per mutant (measured, or the unmutated test
    time where no mutant has run yet), estimated hours with one job."""
    rows, total = [], 0.0
    for t in targets:
        n = count_mutants(t, config, root)
        _, meta_path = session_paths(t, root / RESULTS_PATH)
        timing = json.loads(meta_path.read_text()).get("timing", {}) if meta_path.exists() else {}
        if timing.get("mutants_run"):
            per, how = timing["seconds"] * timing.get("jobs", 1) / timing["mutants_run"], "measured"
        elif timing.get("baseline_s"):
            per, how = timing["baseline_s"], "unmutated test time"
        else:
            per, how = float("nan"), "not run yet"
        total += n * per if per == per else 0.0
        rows.append(f"{t.module:40s} {n:6d} {per:8.1f} s  {n * per / 3600:6.2f} h  ({how})")
    return "\n".join([f"{'module':40s} {'mutants':>6s} {'s/mutant':>10s} {'1 job':>8s}",
                      *rows, f"{'total (modules with a time)':40s} {'':6s} {'':10s} "
                      f"{total / 3600:6.2f} h"])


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
