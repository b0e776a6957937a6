"""``python -m covder.tools.mutation run|report|plan`` (``make mutation`` runs ``run``).

- ``run [--layer core] [--module core/dec.py] [--jobs 2] [--max-mutants N]
  [--sample F|N [--seed S]] [--full] [--fresh] [--results DIR]``: run the pending
  mutants of the selected modules (all of core, reduced, apps by default; with
  ``--sample``, a seeded random sample of them, stratified by module), then write the
  report. Interrupted runs resume where
  they stopped. Each mutant runs against the own tests that execute its line;
  ``--full`` against all of them (to check the selection), ``--fresh`` without the
  warm import.
- ``report [--annotate] [--sample F|N [--seed S]]``: rewrite
  results/mutation/report.{csv,md} from the sessions (with ``--sample``, of that
  sample's mutants only);
  ``--annotate`` appends the survivors not yet in tests/mutation/annotations.csv with an
  empty reason for a maintainer to fill.
- ``plan``: the number of mutants per module and the time a full run would take, from
  the seconds per mutant measured so far (or the module's test time where none ran).
- ``compare DIR DIR``: the killed / survived sets of the same mutants in two results
  folders (``run --results``), e.g. with and without ``--full``; exit 1 if they differ.
- ``config MODULE``: write the module's cosmic-ray configuration (for ``cosmic-ray exec``,
  the stock runner: slower, one interpreter per mutant).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from covder.tools.mutation import ANNOTATIONS_PATH, RESULTS_PATH, load_config


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m covder.tools.mutation",
                                description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="command", required=True)
    for name in ("run", "plan"):
        s = sub.add_parser(name)
        s.add_argument("--layer", action="append", default=[],
                       help="core, reduced, apps or shapes (repeatable)")
        s.add_argument("--module", action="append", default=[],
                       help="a module: core/dec.py or covder.core.dec (repeatable)")
        if name == "run":
            s.add_argument("--jobs", type=int, default=1, help="test processes at a time")
            s.add_argument("--max-mutants", type=int, default=None,
                           help="at most this many mutants per module, spread over it (a pilot)")
            s.add_argument("--sample", type=float, default=None,
                           help="a seeded random sample: a fraction (0-1) of every module's "
                                "mutants, or a count (>= 1) per layer shared over its "
                                "modules by size")
            s.add_argument("--seed", type=int, default=0, help="the sample's seed")
            s.add_argument("--full", action="store_true",
                           help="run every mutant against the module's whole own selection "
                                "(not only the tests that execute its line), imported afresh")
            s.add_argument("--fresh", action="store_true",
                           help="import every mutant afresh (not in place in a warm import)")
        s.add_argument("--results", default=None,
                       help=f"the sessions and report folder (default: {RESULTS_PATH})")
    r = sub.add_parser("report")
    r.add_argument("--annotate", action="store_true")
    r.add_argument("--sample", default=None,
                   help="score only this seeded sample (as run --sample; per layer: "
                        "core=300,reduced=60), the rest pending")
    r.add_argument("--seed", type=int, default=0)
    r.add_argument("--results", default=None)
    k = sub.add_parser("compare", help="the verdicts of two results folders, side by side")
    k.add_argument("first")
    k.add_argument("second")
    c = sub.add_parser("config")
    c.add_argument("module")
    c.add_argument("--out", default=None)
    p.add_argument("--root", default=".", help="the repository (default: the current folder)")
    return p


def _split(values: list[str]) -> list[str]:
    # `make mutation LAYER="core reduced"` passes one word list
    return [w for v in values for w in v.replace(",", " ").split()]


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    root = Path(args.root).resolve()
    config = load_config(root)
    results = Path(getattr(args, "results", None) or root / RESULTS_PATH).resolve()
    from covder.tools.mutation import report as rep

    if args.command == "run":
        from covder.tools.mutation.run import run_modules

        try:
            targets = config.select(_split(args.layer), _split(args.module))
        except ValueError as err:
            print(f"error: {err}", file=sys.stderr)
            return 2
        try:
            run_modules(targets, config, root, results=results, jobs=args.jobs,
                        max_mutants=args.max_mutants, full=args.full, warm=not args.fresh,
                        sample=args.sample, seed=args.seed,
                        log=lambda s: print(s, flush=True))
        except RuntimeError as err:
            print(f"error: {err}", file=sys.stderr)
            return 1
        # the sample of the layers run; the others' verdicts as they are
        rep.write_report(config, root, results, seed=args.seed, sample=None if args.sample
                         is None else {t.layer: args.sample for t in targets})
        print(f"report: {results / 'report.md'}")
        print((results / "report.md").read_text().split("\n## ")[0])
        return 0
    if args.command == "report":
        summaries = rep.write_report(config, root, results, sample=args.sample,
                                     seed=args.seed)
        if args.annotate:
            n = rep.add_annotation_rows(summaries, root / ANNOTATIONS_PATH)
            print(f"{n} survivors added to {ANNOTATIONS_PATH} (fill their reason)")
        print((results / "report.md").read_text().split("\n## ")[0])
        return 0
    if args.command == "plan":
        from covder.tools.mutation.plan import plan

        try:
            targets = config.select(_split(args.layer), _split(args.module))
        except ValueError as err:
            print(f"error: {err}", file=sys.stderr)
            return 2
        print(plan(targets, config, root, results))
        return 0
    if args.command == "compare":
        text, n = rep.compare(config, root, Path(args.first), Path(args.second))
        print(text)
        return 1 if n else 0
    if args.command == "config":
        from covder.tools.mutation.plan import cosmic_ray_config

        (target,) = config.select(modules=[args.module])
        text = cosmic_ray_config(target, config)
        if args.out:
            Path(args.out).write_text(text)
        else:
            print(text, end="")
        return 0
    return 2


if __name__ == "__main__":
    sys.exit(main())
