"""The symmetry study's full replication, kept as a compact summary inside evorobo, so that a
quick run (`make demo`, `evorobo study symmetry --quick`) and its report can show the full
study's results beside its own, clearly labelled as stored.

The summary is the analysis result of the full study (`symmetry.analyse`'s dict: elite
measures per case, the noise sweep, the sensitivity and verdict tables) with the date, the git
commit and the command that produced it. It is written by

    python -m evorobo_studies.symmetry.analysis.stored \
        results/symmetry-replication/all/summary.json results/symmetry-replication.db

from the `summary.json` of `evorobo study symmetry --variant all --analyse-only` (the last
step of docs/figures/symmetry/scripts/replication.sh).
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

PATH = Path(__file__).parents[1] / "data" / "symmetry_full.json"
# What the report and the quick run use; the rest of summary.json (figure paths, example
# genomes, the arenas) stays out.
KEEP = ("params", "cases", "noise", "chapter", "sensitivity", "verdicts", "sensitivity_md",
        "verdicts_md", "tables_md", "search", "search_md", "landscape_md", "motor", "motor_md",
        "seeded", "seeded_md", "census_md")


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
    """How the report and the quick run name the stored summary (with its date)."""
    return f"full study, stored summary of {stored.get('date', '?')}"


def settings(stored: dict) -> str:
    """The stored study's sizes and readings, and the commits that made its runs, in a line."""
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
    """The stored summary of a full study's `result`: the kept keys (`KEEP`) with how and
    when it was made."""
    return {"what": "the symmetry study's full replication "
                    "(evorobo_studies.symmetry.analysis.stored)",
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


def merge_search(stored: dict, result: dict, commits: list[str], command: str) -> dict:
    """The stored full study with the search readings merged in: their sensitivity
    rows and claims (from `result`, the summary.json of `evorobo study symmetry --variant
    baseline,mut-node,... --noise 0 --analyse-only` on their database), the verdicts again over
    every variant with their causes, the search table against the landscape, the landscape and
    the motor readings. The baseline's own tables stay those of the full study; whether the
    search database's baseline runs reproduce them exactly is recorded."""
    from evorobo_studies.symmetry.search import analysis as ss
    from evorobo_studies.symmetry.variants import analysis as sv

    res = dict(stored["result"])
    CHAPTER = res["chapter"]  # noqa: N806 (the study's, as stored)
    new = [n for n in sv.SEARCH_VARIANTS if n != "baseline" and n in result.get("sensitivity", {})]
    sens = dict(res.get("sensitivity") or {})
    for n in new:
        sens[n] = result["sensitivity"][n]
    claims: dict[str, dict] = {}
    for row in res.get("verdicts") or []:
        for n, v in (row.get("by_variant") or {}).items():
            claims.setdefault(n, {})[row["key"]] = tuple(v)
    for n in new:
        claims[n] = {k: tuple(v) for k, v in result["claims"][n].items()}
    p = res["params"]
    size = f"{p['population']} x {p['generations']} generations, top {p['top_k']} of each run"
    rows = sv.verdicts(claims, "baseline")
    land = ss.load()
    search = result.get("search") or {}
    if land:
        from evorobo_studies.symmetry.verdicts import causes

        rows = causes.add_causes(rows, causes.context(land, res.get("seeded"), CHAPTER))
        motor = ss.motor_evidence(land, CHAPTER)
        res.update(landscape_md=ss.landscape_md(land), motor=motor, motor_md=ss.motor_md(motor))
    res["sensitivity"] = sens
    res["sensitivity_md"] = sv.sensitivity_md(sens, CHAPTER,
                                              f"Sensitivity: each reading at noise 0 ({size})")
    res["verdicts"] = rows
    title = f"Verdicts ({size}; rules in docs/symmetry-study.md)"
    if land:
        from evorobo_studies.symmetry.verdicts import causes

        res["verdicts_md"] = causes.verdicts_md(rows, title)
    else:
        res["verdicts_md"] = sv.verdicts_md(rows, title)
    res["search"] = search
    res["search_md"] = result.get("search_md") or ""
    base_new = (result.get("sensitivity") or {}).get("baseline")
    base_old = (stored["result"].get("sensitivity") or {}).get("baseline")
    def text(v) -> str:  # NaN (stored) and null (summary.json) alike
        return json.dumps(v, default=float).replace("NaN", "null")

    same = text(base_new) == text(base_old) if base_new and base_old else None
    out = dict(stored)
    out["result"] = res
    out["search_readings"] = {"run_by_commits": commits, "command": command,
                              "baseline_rerun_equals_stored": same,
                              "summarised_at_commit": _commit(),
                              "date": time.strftime("%Y-%m-%d", time.gmtime())}
    return out


def merge_causes(stored: dict, result: dict | None, commits: list[str], command: str) -> dict:
    """The stored full study with every verdict and cause recomputed by the rules of
    `verdicts` and `causes`: the baseline's claims from `result` (the summary.json of `evorobo
    study symmetry --variant baseline,seeded-II,seeded-I --noise 0 --analyse-only` on a
    database holding the baseline's runs again and the seeded runs; the noise claims from the
    stored texts), every other variant's from its stored texts and sensitivity row
    (`verdicts_stored`), the seeded runs' summaries, the stored landscape's census. Whether the
    re-run baseline equals the stored one is recorded, as `merge_search` does. Other variants
    the summary analysed (the GP under the readings that reorder B) replace their stored claims
    and sensitivity rows and are judged by `reading_test`. A claim the summary has no data for
    (the noise trends of a summary at noise 0) keeps its stored value. `result` None: every
    claim from the stored texts, the stored seeded runs kept."""
    from evorobo_studies.symmetry.search import analysis as ss
    from evorobo_studies.symmetry.variants import analysis as sv
    from evorobo_studies.symmetry.verdicts import causes
    from evorobo_studies.symmetry.verdicts.stored import from_stored

    res = dict(stored["result"])
    chapter = res["chapter"]
    old: dict[str, dict] = {}
    for row in res.get("verdicts") or []:
        for n, v in (row.get("by_variant") or {}).items():
            old.setdefault(n, {})[row["key"]] = tuple(v)
    sens = res.get("sensitivity") or {}
    b0 = ((res.get("noise") or {}).get("B") or {}).get(0, {}).get("incidence")
    claims: dict[str, dict] = {}
    for n, by in old.items():
        claims[n] = {}
        for key in sv.CLAIMS:
            was = by.get(key, ("not measured", "no data"))
            if len(was) > 2 and isinstance(was[2], dict) and was[2].get("measured"):
                claims[n][key] = was  # measured from the elites by an earlier merge: kept
                continue
            got = from_stored(key, was[:2], sens.get(n), b0)
            if got is not None:
                claims[n][key] = got
    result = result or {}

    def measured(got: dict) -> dict:  # a summary at noise 0 alone has "no data" for the noise
        return {k: (v[0], v[1], {**(v[2] if len(v) > 2 else {}), "measured": True})
                for k, v in got.items() if v[1] != "no data"}  # trends: the stored ones kept

    new = (result.get("claims") or {}).get("baseline") or {}
    claims.setdefault("baseline", {}).update(measured(new))
    # Other variants the summary analysed (the GP under the readings that reorder B, at 20 runs
    # per case): their measured claims and sensitivity rows replace the stored ones.
    sens = dict(sens)
    rerun = [n for n in (result.get("claims") or {}) if n != "baseline"
             and n not in sv.SEEDED_VARIANTS and (result.get("sensitivity") or {}).get(n)]
    for n in rerun:
        claims[n] = {**claims.get(n, {}), **measured(result["claims"][n])}
        sens[n] = _nan(result["sensitivity"][n])  # summary.json writes NaN as null
    rows = sv.verdicts(claims, "baseline")
    land = ss.load()
    # the seeded tests: those the summary ran replace the stored ones of the same name
    seeded = {**(res.get("seeded") or {}), **(result.get("seeded") or {})}
    ctx = causes.context(land, seeded, chapter)
    rows = causes.add_causes(rows, ctx)
    p = res["params"]
    size = f"{p['population']} x {p['generations']} generations, top {p['top_k']} of each run"
    res["verdicts"] = rows
    res["verdicts_md"] = causes.verdicts_md(rows, f"Verdicts ({size}; rules in "
                                                  "docs/symmetry-study.md)")
    res["seeded"] = seeded
    res["seeded_md"] = seeded_md(seeded, chapter)
    census = ((land or {}).get("readings", {}).get("default") or {}).get("census") or {}
    res["census_md"] = ss.census_md(census)
    if rerun:
        p0 = res["params"]
        res["sensitivity"] = sens
        res["sensitivity_md"] = sv.sensitivity_md(
            sens, chapter, f"Sensitivity: each reading at noise 0 ({p0['population']} x "
                           f"{p0['generations']} generations, top {p0['top_k']} of each run)")
    tested = [n for n in rerun if n != "table-class"]  # the baseline's runs classified again
    if tested:
        from evorobo_studies.symmetry.readings import gp as rt

        stored_only = [n for n in rt.READINGS if n in sens and n not in tested]  # fewer runs
        test = rt.judge_all(sens, claims, chapter, ["baseline", *tested, *stored_only])
        res["reading_test"] = test
        res["reading_test_md"] = rt.md(test, chapter)
    base_new = (result.get("sensitivity") or {}).get("baseline")
    base_old = sens.get("baseline")
    def text(v) -> str:  # NaN (stored) and null (summary.json) alike
        return json.dumps(v, default=float).replace("NaN", "null")

    same = text(base_new) == text(base_old) if base_new and base_old else None
    out = dict(stored)
    out["result"] = res
    out["causes"] = {"run_by_commits": commits, "command": command, "rerun_variants": rerun,
                     "baseline_rerun_equals_stored": same, "summarised_at_commit": _commit(),
                     "date": time.strftime("%Y-%m-%d", time.gmtime())}
    return out


def _nan(v):
    """`v` with every None inside replaced by NaN (the stored summary's reading of null)."""
    if v is None:
        return float("nan")
    if isinstance(v, list | tuple):
        return [_nan(x) for x in v]
    if isinstance(v, dict):
        return {k: _nan(x) for k, x in v.items()}
    return v


def seeded_md(seeded: dict, chapter: dict) -> str:
    """The seeded test's table: per variant and case, whether the type is kept, its share among
    the final elites, their fitness, and the issue's conclusion (`causes.seeded_outcome`)."""
    from evorobo_studies.symmetry.verdicts import causes

    if not seeded:
        return ""
    L = ["| variant | case | seeded structure | runs that keep it | its share of the final "
         "elites [95 %] | its final elites' fitness [95 %] | all final elites' fitness [95 %] "
         "| Table 2 | conclusion |", "|---|---|---|---|---|---|---|---|---|"]
    for name, by_case in seeded.items():
        for case, s in sorted(by_case.items()):
            o = causes.seeded_outcome(s, case, chapter) or {"outcome": "–"}
            fk = "–" if s.get("fitness") is None else (
                f"{s['fitness']:.3f} [{s['fitness_ci'][0]:.3f}, {s['fitness_ci'][1]:.3f}]")
            L.append(f"| {name} | {case} | {s['kind']} | {s['kept_runs']}/{s['runs']} | "
                     f"{100 * s['share']:.1f} % [{100 * s['share_ci'][0]:.0f}, "
                     f"{100 * s['share_ci'][1]:.0f}] | {fk} | {s['fitness_elites']:.3f} "
                     f"[{s['fitness_elites_ci'][0]:.3f}, {s['fitness_elites_ci'][1]:.3f}] | "
                     f"{chapter['fitness'][case]} | **{o['outcome']}** |")
    L += ["", "A run keeps the seeded structure when at least half its final elites have it. "
          "The rule: kept (in at least half the runs) at the chapter's fitness (within 25 % of "
          "Table 2): search (a discovery story is consistent); kept but tuned more than 25 % "
          "better or worse than Table 2: model (our model cannot reproduce Table 2 and Table 6 "
          "together); lost: model or selection. Intervals: runs resampled."]
    return "\n".join(L) + "\n"


def main(argv: list[str]) -> int:
    """`python -m evorobo_studies.symmetry.analysis.stored SUMMARY.json [DB]` (or `--merge-search`,
    `--figures`): write the stored summary; the exit status."""
    if argv[:1] == ["--merge-search"]:
        return _merge_main(argv[1:])
    if argv[:1] == ["--merge-causes"]:
        return _merge_causes_main(argv[1:])
    if argv[:1] == ["--figures"]:  # landscape folders' figures, with the stored GP elites
        from evorobo_studies.symmetry.search import analysis as ss

        res = (load() or {"result": {}})["result"]
        elites = {c: {"elites": v["fitness_elites"], "best": v["fitness_best_per_run"]}
                  for c, v in (res.get("cases") or {}).items()}
        for d in argv[1:]:
            print(ss.redraw(Path(d), elites, (res.get("chapter") or {}).get("fitness")))
        return 0
    if len(argv) not in (1, 2):
        print("usage: python -m evorobo_studies.symmetry.analysis.stored SUMMARY.json [DB]\n"
              "       python -m evorobo_studies.symmetry.analysis.stored --merge-search "
              "SUMMARY.json DB",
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


def _merge_main(argv: list[str]) -> int:
    if len(argv) != 2:
        print("usage: python -m evorobo_studies.symmetry.analysis.stored --merge-search "
              "SUMMARY.json DB",
              file=sys.stderr)
        return 2
    stored = load()
    try:
        result = json.loads(Path(argv[0]).read_text())
        if "sensitivity" not in result or "claims" not in result:
            raise ValueError("not a symmetry summary with sensitivity and claims")
        names = {s["experiment"] for by in (result.get("search") or {}).values()
                 for s in by.values()} | set(result.get("timing", {}))
        commits = _run_commits(Path(argv[1]), names)
    except Exception as exc:  # a bad file or database: one line
        print(f"symmetry_stored: {exc}", file=sys.stderr)
        return 2
    if stored is None:
        print(f"symmetry_stored: no stored summary at {PATH}", file=sys.stderr)
        return 2
    out = merge_search(stored, result, commits,
                       "evorobo study symmetry --variant baseline,mut-node,mut60,morph-uniform,"
                       "mutdepth1 --noise 0 --analyse-only (docs/figures/symmetry/scripts/"
                       "model-or-search.sh)")
    PATH.write_text(json.dumps(out, indent=1, default=float) + "\n")
    print(f"wrote {PATH} ({PATH.stat().st_size:,} bytes); baseline re-run equals the stored "
          f"one: {out['search_readings']['baseline_rerun_equals_stored']}")
    return 0


def _merge_causes_main(argv: list[str]) -> int:
    """`--merge-causes [SUMMARY.json DB]`: with a summary (the baseline's runs again and the
    seeded runs, analysed), its claims and seeded runs; without, every claim from the stored
    texts (the baseline's Type I behaviour then "not measured") and the stored seeded runs."""
    if len(argv) not in (0, 2):
        print("usage: python -m evorobo_studies.symmetry.analysis.stored --merge-causes "
              "[SUMMARY.json DB]", file=sys.stderr)
        return 2
    stored = load()
    if stored is None:
        print(f"symmetry_stored: no stored summary at {PATH}", file=sys.stderr)
        return 2
    result, commits = None, []
    if argv:
        try:
            result = json.loads(Path(argv[0]).read_text())
            if not isinstance(result, dict) or not ("claims" in result or "seeded" in result):
                raise ValueError("not a symmetry summary with claims or seeded runs")
            commits = _run_commits(Path(argv[1]), set(result.get("timing", {})))
        except Exception as exc:  # a bad file or database: one line
            print(f"symmetry_stored: {exc}", file=sys.stderr)
            return 2
    rerun = bool(((result or {}).get("claims") or {}).get("baseline"))
    analysed = ",".join((result or {}).get("claims") or {})
    command = (f"evorobo study symmetry --variant {analysed} --noise 0 --runs 20 "
               "--analyse-only (docs/figures/symmetry/scripts/causes.sh)" if rerun else
               "evorobo study symmetry --variant seeded-II,seeded-I --noise 0 (its summary; "
               "every other claim from the stored texts)" if result else
               "python -m evorobo_studies.symmetry.analysis.stored --merge-causes (the stored "
               "texts)")
    out = merge_causes(stored, result, commits, command)
    PATH.write_text(json.dumps(out, indent=1, default=float) + "\n")
    print(f"wrote {PATH} ({PATH.stat().st_size:,} bytes); baseline re-run equals the stored "
          f"one: {out['causes']['baseline_rerun_equals_stored']}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
