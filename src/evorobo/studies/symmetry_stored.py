"""The symmetry study's full replication, kept as a compact summary inside evorobo, so that a
quick run (`make demo`, `evorobo study symmetry --quick`) and its report can show the full
study's results beside its own, clearly labelled as stored.

The summary is the analysis result of the full study (`symmetry.analyse`'s dict: elite
measures per case, the noise sweep, the sensitivity and verdict tables) with the date, the git
commit and the command that produced it. It is written by

    python -m evorobo.studies.symmetry_stored results/symmetry-replication/all/summary.json \
        results/symmetry-replication.db

from the `summary.json` of `evorobo study symmetry --variant all --analyse-only` (the last
step of docs/figures/symmetry/scripts/replication.sh).
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

PATH = Path(__file__).with_name("data") / "symmetry_full.json"
# What the report and the quick run use; the rest of summary.json (figure paths, example
# genomes, the arenas) stays out.
KEEP = ("params", "cases", "noise", "chapter", "sensitivity", "verdicts", "sensitivity_md",
        "verdicts_md", "tables_md")


def load(path: Path = PATH) -> dict | None:
    """The stored summary (noise ratios as integers again), or None when there is none."""
    try:
        stored = json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return None
    res = stored.get("result") or {}
    res["noise"] = {case: {int(r): v for r, v in (d or {}).items()}
                    for case, d in (res.get("noise") or {}).items()}
    stored["result"] = res
    return stored


def label(stored: dict) -> str:
    return f"full study, stored summary of {stored.get('date', '?')}"


def settings(stored: dict) -> str:
    p = stored["result"]["params"]
    return (f"{p['runs']} runs per case, population {p['population']}, {p['generations']} "
            f"generations, N = {p['trials']}, noise {', '.join(str(r) for r in p['noise'])} %, "
            f"readings '{p.get('variant', 'baseline')}'; runs made by evorobo at commit"
            f"{'s' if len(stored.get('run_by_commits', [])) != 1 else ''} "
            f"{', '.join(_short(c) for c in stored.get('run_by_commits', [])) or 'unknown'}")


def _short(commit: str) -> str:
    """A commit as the report shows it: 7 hex digits, "+dirty" kept (uncommitted changes)."""
    return commit[:7] + ("+dirty" if commit.endswith("+dirty") else "")


def compact(result: dict, command: str, commits: list[str], date: str,
            seconds: float | None) -> dict:
    return {"what": "the symmetry study's full replication (evorobo.studies.symmetry_stored)",
            "date": date, "run_by_commits": commits, "summarised_at_commit": _commit(),
            "command": command, "compute_seconds": seconds,
            "result": {k: result[k] for k in KEEP if k in result}}


def _run_commits(db: Path, names) -> list[str]:
    """The git commits that made the summary's runs (the store's provenance records)."""
    from evorobo.runs.store import Store

    with Store(db, readonly=True) as store:
        prov = store.provenance()
    if prov is None or not len(prov):
        return []
    prov = prov[prov["experiment"].isin(list(names))]
    return sorted({str(d.get("git_commit")) for d in prov["data"] if d.get("git_commit")})


def _commit() -> str:
    import subprocess

    try:
        return subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                              check=True, cwd=Path(__file__).parent).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def main(argv: list[str]) -> int:
    if len(argv) not in (1, 2):
        print("usage: python -m evorobo.studies.symmetry_stored SUMMARY.json [DB]",
              file=sys.stderr)
        return 2
    src = Path(argv[0])
    try:
        result = json.loads(src.read_text())
        if not all(k in result for k in ("params", "cases", "noise")):
            raise ValueError("not a symmetry study summary.json (no params, cases, noise)")
    except (OSError, ValueError) as exc:
        print(f"symmetry_stored: {src}: {exc}", file=sys.stderr)
        return 2
    timing = result.get("timing", {})
    seconds = sum(t.get("run_seconds_total", 0.0) for t in timing.values())
    try:
        commits = _run_commits(Path(argv[1]), timing) if len(argv) == 2 else []
    except Exception as exc:  # UserError from the store: a missing or foreign database
        print(f"symmetry_stored: {argv[1]}: {exc}", file=sys.stderr)
        return 2
    out = compact(result, "evorobo study symmetry --variant all --analyse-only "
                          "(after docs/figures/symmetry/scripts/replication.sh)",
                  commits, time.strftime("%Y-%m-%d", time.gmtime(src.stat().st_mtime)),
                  round(seconds, 1))
    PATH.parent.mkdir(parents=True, exist_ok=True)
    PATH.write_text(json.dumps(out, indent=1, default=float) + "\n")
    print(f"wrote {PATH} ({PATH.stat().st_size:,} bytes)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
