"""The mutation report: ``results/mutation/report.csv`` and ``report.md``.

One row per mutant that ran (killed, survived, or an error of the runner); the score
of a module or layer is killed / (killed + survived), a timeout counting as killed. A
survivor's reason comes from ``tests/mutation/annotations.csv``, matched on (module,
operator, original line, mutated line) so it survives reruns and line shifts.
"""

from __future__ import annotations

import csv
import datetime
import io
import json
import subprocess
from dataclasses import dataclass, field
from pathlib import Path

from covder.tools.mutation import (
    ANNOTATIONS_PATH,
    CONFIG_PATH,
    RESULTS_PATH,
    ModuleTarget,
    MutationConfig,
    mutable_items,
)
from covder.tools.mutation.run import fingerprint, session_paths

__all__ = ["Mutant", "collect", "write_report", "read_annotations", "add_annotation_rows",
           "scores", "is_equivalent", "wilson_interval", "parse_sample", "ANNOTATION_FIELDS",
           "REPORT_FIELDS"]

ANNOTATION_FIELDS = ("module", "operator", "original", "mutated", "reason", "line")
REPORT_FIELDS = ("layer", "module", "line", "operator", "status", "original", "mutated",
                 "reason", "seconds", "detail", "diff", "job_id")
# counted as killed in a score
KILLED = ("killed", "timeout", "crash")
NOT_COVERED = "not covered by its module's tests"


@dataclass
class Mutant:
    """One mutant's outcome, with what identifies it across reruns."""

    layer: str
    module: str
    line: int
    operator: str
    status: str  # killed | timeout | crash | survived | error
    original: str
    mutated: str
    diff: str
    job_id: str
    seconds: float | None = None
    reason: str = ""
    detail: str = ""  # the runner's note: "killed by tests/...", "not covered ...", ...

    @property
    def key(self) -> tuple[str, str, str, str]:
        return (self.module, self.operator, self.original, self.mutated)


@dataclass
class ModuleSummary:
    target: ModuleTarget
    mutants: list[Mutant] = field(default_factory=list)
    pending: int = 0
    stale: bool = False
    ran: bool = False
    timing: dict = field(default_factory=dict)

    def count(self, *statuses: str) -> int:
        return sum(m.status in statuses for m in self.mutants)


def _changed_lines(diff: str) -> tuple[str, str]:
    old = [ln[1:].strip() for ln in diff.splitlines()
           if ln.startswith("-") and not ln.startswith("---")]
    new = [ln[1:].strip() for ln in diff.splitlines()
           if ln.startswith("+") and not ln.startswith("+++")]
    return " / ".join(old), " / ".join(new)


def _seconds(output: str | None) -> float | None:
    # the runner's first output line: "[exit 1, 3.2 s]" or "[timeout, 40.0 s]"
    head = (output or "").split("\n", 1)[0]
    if head.startswith("[") and head.endswith(" s]"):
        try:
            return float(head.rsplit(", ", 1)[1].removesuffix(" s]"))
        except (IndexError, ValueError):
            return None
    return None


def read_annotations(path: Path) -> dict[tuple[str, str, str, str], str]:
    """(module, operator, original, mutated) -> reason, from the annotations file."""
    if not path.exists():
        return {}
    with path.open(newline="") as f:
        rows = csv.DictReader(line for line in f if not line.startswith("#"))
        return {(r["module"], r["operator"], r["original"], r["mutated"]): r["reason"]
                for r in rows if r.get("reason")}


def collect(config: MutationConfig, root: Path, results: Path | None = None,
            annotations: Path | None = None, sample: float | None = None,
            seed: int = 0) -> list[ModuleSummary]:
    """Every configured module's outcome from its session (empty if never run); with
    ``sample``, only the mutants of that seeded sample (the rest count as pending)."""
    from cosmic_ray.work_db import WorkDB, use_db
    from cosmic_ray.work_item import TestOutcome, WorkerOutcome

    root = Path(root)
    results = root / RESULTS_PATH if results is None else Path(results)
    notes = read_annotations(root / ANNOTATIONS_PATH if annotations is None else annotations)
    sample = parse_sample(sample)
    shares = _sample_sizes(config, root, results, sample) if sample is not None else {}
    summaries = []
    for target in config.modules:
        summary = ModuleSummary(target)
        summaries.append(summary)
        db_path, meta_path = session_paths(target, results)
        if not db_path.exists():
            continue
        summary.ran = True
        meta = json.loads(meta_path.read_text()) if meta_path.exists() else {}
        summary.timing = meta.get("timing", {})
        now = fingerprint(target, root, config.operators)
        summary.stale = any(meta.get(k) != now[k] for k in ("source", "tests", "operators"))
        with use_db(str(db_path), WorkDB.Mode.open) as db:
            population = _population(config, db, (root / target.source).read_text())
            mutable = {it.job_id for it in population}
            # a session made before annotations were left out may hold their results
            done = [(item, result) for item, result in db.completed_work_items
                    if item.job_id in mutable]
            summary.pending = sum(it.job_id in mutable for it in db.pending_work_items)
            if sample is not None:
                from covder.tools.mutation.run import sample_items

                chosen = {it.job_id for it in sample_items(
                    population, shares[target.module], seed, target.module)}
                summary.pending += sum(item.job_id not in chosen and
                                       result.worker_outcome not in (WorkerOutcome.SKIPPED,
                                                                     WorkerOutcome.NO_TEST)
                                       for item, result in done)
                done = [(item, result) for item, result in done if item.job_id in chosen]
        for item, result in done:
            if result.worker_outcome in (WorkerOutcome.SKIPPED, WorkerOutcome.NO_TEST):
                continue
            spec = item.mutations[0]
            original, mutated = _changed_lines(result.diff or "")
            head = (result.output or "").split("\n", 1)[0]
            if result.worker_outcome != WorkerOutcome.NORMAL:
                status = "error"
            elif result.test_outcome == TestOutcome.SURVIVED:
                status = "survived"
            elif head.startswith("[timeout"):
                status = "timeout"
            elif head.startswith("[crash"):
                status = "crash"
            else:
                status = "killed"
            mutant = Mutant(target.layer, target.module, spec.start_pos[0],
                            spec.operator_name.removeprefix("core/"), status, original,
                            mutated, result.diff or "", item.job_id, _seconds(result.output),
                            detail=head.strip("[]").rsplit(", ", 1)[0])
            mutant.reason = notes.get(mutant.key, "") or (
                NOT_COVERED if head.startswith("[" + NOT_COVERED) else "")
            summary.mutants.append(mutant)
        summary.mutants.sort(key=lambda m: (m.line, m.operator, m.mutated))
    return summaries


def _population(config: MutationConfig, db, source: str) -> list:
    return mutable_items(db.work_items, config, source)


def parse_sample(text: str | float | None) -> dict[str, float] | float | None:
    """``"300"`` -> 300.0; ``"core=300,apps=60"`` -> a sample per layer."""
    if text is None or isinstance(text, (int, float, dict)):
        return text
    if "=" not in text:
        return float(text)
    return {k.strip(): float(v) for k, v in (p.split("=") for p in text.split(","))}


def _sample_sizes(config: MutationConfig, root: Path, results: Path,
                  sample) -> dict[str, int]:
    """Each module's share of the seeded sample, as ``run --sample`` draws it for a
    whole layer (from the sessions: modules never run are left out of the shares);
    ``sample`` a number or {layer: number} (a layer not named: all its mutants)."""
    from cosmic_ray.work_db import WorkDB, use_db

    from covder.tools.mutation.run import sample_sizes

    sizes = {}
    for t in config.modules:
        db_path, _ = session_paths(t, results)
        if db_path.exists():
            with use_db(str(db_path), WorkDB.Mode.open) as db:
                sizes[t.module] = (t.layer, len(_population(
                    config, db, (root / t.source).read_text())))
    if not isinstance(sample, dict):
        return sample_sizes(sizes, sample)
    out = {m: n for m, (_, n) in sizes.items()}
    for layer, value in sample.items():
        out.update(sample_sizes({m: v for m, v in sizes.items() if v[0] == layer}, value))
    return out


def _score(killed: int, survived: int) -> float | None:
    return killed / (killed + survived) if killed + survived else None


def wilson_interval(killed: int, n: int, z: float = 1.959964) -> tuple[float, float] | None:
    """The 95 % Wilson score interval of a binomial proportion killed / n (None for
    n = 0): the score's uncertainty when the mutants are a random sample."""
    if n <= 0:
        return None
    p = killed / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * (p * (1 - p) / n + z * z / (4 * n * n)) ** 0.5
    return max(0.0, centre - half), min(1.0, centre + half)


def is_equivalent(mutant: Mutant) -> bool:
    """A survivor whose annotation says no result can change (``equivalent: ...``)."""
    return mutant.status == "survived" and mutant.reason.startswith("equivalent")


def scores(summaries: list[ModuleSummary]) -> dict[str, dict]:
    """Per layer: modules run / configured, killed, survived, of them equivalent (by
    their annotations), pending (not run: the rest of the layer when a sample ran); the
    raw score killed / (killed + survived) and the standard score killed / (killed +
    survived - equivalent), each with its 95 % Wilson interval."""
    out: dict[str, dict] = {}
    for s in summaries:
        row = out.setdefault(s.target.layer, {"modules": 0, "run": 0, "killed": 0,
                                              "survived": 0, "equivalent": 0, "pending": 0})
        row["modules"] += 1
        row["run"] += s.ran and s.pending == 0
        row["killed"] += s.count(*KILLED)
        row["survived"] += s.count("survived")
        row["equivalent"] += sum(map(is_equivalent, s.mutants))
        row["pending"] += s.pending
    for row in out.values():
        k, sv, eq = row["killed"], row["survived"], row["equivalent"]
        row["score"] = _score(k, sv)
        row["ci"] = wilson_interval(k, k + sv)
        row["standard"] = _score(k, sv - eq)
        row["standard_ci"] = wilson_interval(k, k + sv - eq)
    return out


def _commit(root: Path) -> str:
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=root, check=True,
                              capture_output=True, text=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                               cwd=root, capture_output=True, text=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return head + (" (with uncommitted changes)" if dirty else "")


def _pct(x: float | None) -> str:
    return "–" if x is None else f"{100 * x:.1f} %"


def markdown(summaries: list[ModuleSummary], config: MutationConfig, root: Path) -> str:
    """The report as Markdown: scores per layer and module, then every survivor."""
    today = datetime.date.today().isoformat()
    lines = [f"# Mutation report ({today}, commit {_commit(root)})", "",
             f"Each module's mutants run against the tests of its own test files "
             f"({CONFIG_PATH}) that execute the mutated line (coverage per test); a "
             "mutant on a line none executes survives without running. Raw score = "
             "killed (a failing test, a timeout or a crash) / (killed + survived); "
             "standard score = killed / (killed + survived − equivalent), the survivors "
             "whose reason starts `equivalent:` (no test can kill a mutant that computes "
             f"what the original does) left out; the target applies to it. Reasons: "
             f"{ANNOTATIONS_PATH}. Mutants inside type annotations are not made.", "",
             "Where mutants are pending (a sample, `--sample`), a layer's score is that of a "
             "seeded random sample stratified by module; the 95 % interval is Wilson's "
             "binomial interval (without the finite-population correction: conservative).",
             "", "| layer | modules complete | mutants run | of | killed | survived "
             "| equivalent | raw score (95 %) | standard score (95 %) | target |",
             "|---|---|---|---|---|---|---|---|---|---|"]

    def ci(interval) -> str:
        return ("" if interval is None else
                f" ({100 * interval[0]:.1f}–{100 * interval[1]:.1f} %)")

    for layer, row in scores(summaries).items():
        target = config.targets.get(layer)
        met = "" if target is None or row["standard"] is None else (
            " ✓" if row["standard"] >= target else " ✗")
        n = row["killed"] + row["survived"]
        lines.append(f"| {layer} | {row['run']} / {row['modules']} | {n} | "
                     f"{n + row['pending']} | {row['killed']} | {row['survived']} | "
                     f"{row['equivalent']} | {_pct(row['score'])}{ci(row['ci'])} | "
                     f"{_pct(row['standard'])}{ci(row['standard_ci'])}{met} | "
                     f"{_pct(target) if target else '–'} |")
    lines += ["", "| module | mutants | killed | survived | equivalent | pending | raw score "
              "| standard score | job-s / mutant | tests |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    for s in summaries:
        if not s.ran:
            continue
        k, sv = s.count(*KILLED), s.count("survived")
        eq = sum(map(is_equivalent, s.mutants))
        t = s.timing
        per = (f"{t['job_seconds'] / t['mutants']:.2f}" if t.get("mutants") else "–")
        stale = " (stale: the code or tests changed since)" if s.stale else ""
        lines.append(f"| {s.target.module}{stale} | {k + sv} | {k} | {sv} | {eq} | "
                     f"{s.pending} | {_pct(_score(k, sv))} | {_pct(_score(k, sv - eq))} | "
                     f"{per} | {' '.join(s.target.tests)} |")
    lines += ["", "## Surviving mutants", ""]
    for s in summaries:
        survivors = [m for m in s.mutants if m.status in ("survived", "error")]
        if not survivors:
            continue
        lines.append(f"### {s.target.module}")
        lines.append("")
        for m in survivors:
            reason = m.reason or "**no reason yet** (tests/mutation/annotations.csv)"
            lines += [f"- `src/covder/{m.module}:{m.line}` {m.operator} ({m.status}): "
                      f"{reason}", "", "  ```diff"]
            lines += [f"  {ln}" for ln in m.diff.splitlines()
                      if not ln.startswith(("---", "+++", "@@"))]
            lines += ["  ```", ""]
    return "\n".join(lines) + "\n"


def write_report(config: MutationConfig, root: Path, results: Path | None = None,
                 sample: float | None = None, seed: int = 0) -> list[ModuleSummary]:
    """Write report.csv and report.md under results/mutation/; returns the summaries."""
    root = Path(root)
    results = root / RESULTS_PATH if results is None else Path(results)
    summaries = collect(config, root, results, sample=sample, seed=seed)
    results.mkdir(parents=True, exist_ok=True)
    buf = io.StringIO()
    writer = csv.DictWriter(buf, REPORT_FIELDS, lineterminator="\n")
    writer.writeheader()
    for s in summaries:
        for m in s.mutants:
            writer.writerow({"layer": m.layer, "module": m.module, "line": m.line,
                             "operator": m.operator, "status": m.status,
                             "original": m.original, "mutated": m.mutated,
                             "reason": m.reason, "seconds": m.seconds,
                             "detail": m.detail, "diff": m.diff,
                             "job_id": m.job_id})
    from covder.core.io import atomic_path

    with atomic_path(results / "report.csv") as tmp:
        Path(tmp).write_text(buf.getvalue())
    with atomic_path(results / "report.md") as tmp:
        Path(tmp).write_text(markdown(summaries, config, root))
    return summaries


def add_annotation_rows(summaries: list[ModuleSummary], path: Path) -> int:
    """Append a row with an empty reason for each survivor the file does not list yet;
    returns how many were added."""
    known: set[tuple[str, str, str, str]] = set()
    if path.exists():
        with path.open(newline="") as f:
            known = {(r["module"], r["operator"], r["original"], r["mutated"])
                     for r in csv.DictReader(ln for ln in f if not ln.startswith("#"))}
    new = [m for s in summaries for m in s.mutants
           if m.status == "survived" and m.key not in known]
    if not new:
        return 0
    exists = path.exists()
    with path.open("a", newline="") as f:
        writer = csv.DictWriter(f, ANNOTATION_FIELDS, lineterminator="\n")
        if not exists:
            writer.writeheader()
        for m in new:
            writer.writerow({"module": m.module, "operator": m.operator,
                             "original": m.original, "mutated": m.mutated, "reason": "",
                             "line": m.line})
    return len(new)


def compare(config: MutationConfig, root: Path, first: Path, second: Path) -> tuple[str, int]:
    """Killed / survived verdicts of the same mutants in two results folders (a run
    with and one without the coverage selection, say): a table per module and every
    mutant whose verdict differs. Returns (text, number of differing verdicts)."""
    def verdicts(results: Path) -> dict[str, dict[tuple, str]]:
        out: dict[str, dict[tuple, str]] = {}
        for s in collect(config, root, results):
            for m in s.mutants:
                verdict = "killed" if m.status in KILLED else m.status
                out.setdefault(m.module, {})[(m.line, m.operator, m.diff)] = verdict
        return out

    a, b = verdicts(Path(first)), verdicts(Path(second))
    lines = [f"| module | mutants in both | killed ({first.name}) | killed ({second.name}) "
             "| differ |", "|---|---|---|---|---|"]
    differ = []
    for module in sorted(set(a) & set(b)):
        keys = set(a[module]) & set(b[module])
        d = sorted(k for k in keys if a[module][k] != b[module][k])
        differ += [(module, k, a[module][k], b[module][k]) for k in d]
        lines.append(f"| {module} | {len(keys)} | "
                     f"{sum(a[module][k] == 'killed' for k in keys)} | "
                     f"{sum(b[module][k] == 'killed' for k in keys)} | {len(d)} |")
    for module, (line, operator, diff), va, vb in differ:
        changed = " / ".join(ln for ln in diff.splitlines()
                             if ln[:1] in "+-" and ln[:3] not in ("+++", "---"))
        lines.append(f"- {module}:{line} {operator}: {va} vs {vb}: {changed}")
    return "\n".join(lines), len(differ)
