"""The baseline study's analysis: per experiment (and DEAP's runs), success rate with its
interval, Koza's effort E with its interval, Kim's Eq. 1 effort, the success curve P(M, i); the
tests between them; the figures and the markdown (`analysis.report`). DEAP's runs are
`analysis.deap_koza` (the DEAP twin)."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

from evorobo_studies.baseline.analysis.report import validation_figures, validation_markdown
from evorobo_studies.baseline.presets import DEAP_SEED, ValidationParams


def deap_path(db: Path) -> Path:
    """Where the DEAP runs' JSON lines go: beside the database."""
    return db.with_name(db.stem + "-deap.jsonl")


def run_deap(db: Path, runs: int, workers: int) -> list[dict]:
    """DEAP at Koza's settings (`deap_koza`, this package's), 400 steps; one JSON line per run
    next to the database, so an interrupted batch resumes."""
    from evorobo_studies.baseline.analysis.deap_koza import run_batch

    path = deap_path(db)
    done = {}
    if path.exists():
        for line in path.read_text().splitlines():
            if line.strip():
                r = json.loads(line)
                done[r["index"]] = r
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("a") as f:
        def keep(r):
            f.write(json.dumps(r) + "\n")
            f.flush()

        return run_batch("santafe", 400, DEAP_SEED, runs, workers=workers, done=done,
                         on_result=keep)


def stored_runs(store, db: Path, names: set, name: str):
    """The finished runs of experiment `name` in index order: first-success generations (-1:
    none), best fitness and CPU seconds; an experiment not in `names` (the store's) is a
    one-line error."""
    import numpy as np

    from evorobo.errors import UserError

    if name not in names:
        raise UserError(f"{db}: experiment {name} is not there yet (run without "
                        "--analyse-only)")
    runs = store.runs(name)
    done = runs[runs["status"] == "done"].sort_values("index")
    fsg = done["first_success_generation"]
    fs = np.where(fsg.isna(), -1, fsg.fillna(-1)).astype(np.int64)
    return fs, done["best_fitness"].to_numpy(float), done["cpu_seconds"].to_numpy(float)


def _curve_stats(label: str, fs, best, population: int, gens: int, vp: ValidationParams) -> dict:
    import numpy as np

    from evorobo.stats import effort, rates

    fs = np.asarray(fs, np.int64)
    n, k = len(fs), int((fs >= 0).sum())
    e = effort.minimum_effort(fs, gens, population, vp.z)
    e_ci = effort.effort_interval(fs, gens, population, vp.z, vp.level)
    kim = effort.kim_effort(fs, gens, population, vp.z)
    p = effort.success_curve(fs, gens)
    lo, hi = rates.beta_posterior(k, n, vp.level, prior="uniform")
    return {"label": label, "runs": n, "successes": k, "rate": k / n, "rate_ci": [lo, hi],
            "effort": e.effort, "effort_generation": e.generation, "runs_needed": e.runs_needed,
            "effort_ci": [None if x == float("inf") else x for x in e_ci],
            "kim_effort": kim.minimum, "kim_generation": kim.generation, "kim_final": kim.final,
            "curve": [None if x != x else float(x) for x in p.tolist()],
            "best_mean": float(np.mean(best)), "first_success": fs.tolist(),
            "best": [float(x) for x in best]}


def analyse_validation(db: Path, specs: list[dict], vp: ValidationParams, out: Path) -> dict:
    """Every experiment's statistics, DEAP's beside evorobo's same runs, the tests between
    them, the figure and the markdown."""
    import numpy as np

    from evorobo.runs.store import Store
    from evorobo.stats import rates

    rows = {}
    with Store(db, readonly=True) as store:
        names = set(store.experiments()["name"])
        for s in specs:
            fs, best, _ = stored_runs(store, db, names, s["name"])
            gens = int(s["config"]["evolution"]["generations"])
            rows[s["name"]] = _curve_stats(s["label"], fs, best, 500, gens, vp)
    koza400 = next(s["name"] for s in specs if s["kind"] == "koza" and s["steps"] == 400)
    deap = None
    path = deap_path(db)
    if vp.deap_runs and path.exists():
        recs = {}
        for line in path.read_text().splitlines():
            if line.strip():
                r = json.loads(line)
                recs[r["index"]] = r
        recs = [recs[i] for i in range(vp.deap_runs) if i in recs]
        if recs:
            deap = _curve_stats("DEAP, Koza settings, 400 steps",
                                [r["first_success"] for r in recs], [r["best"] for r in recs],
                                500, 51, vp)
            deap["cpu_seconds_per_run"] = float(np.median([r["cpu_seconds"] for r in recs]))
            ours = rows[koza400]
            m = deap["runs"]
            ours_m = _curve_stats(f"evorobo, first {m} runs", ours["first_success"][:m],
                                  ours["best"][:m], 500, 51, vp)
            deap["same_runs_evorobo"] = ours_m
            t = rates.two_proportions(ours_m["successes"], m, deap["successes"], m, vp.level)
            t_all = rates.two_proportions(ours["successes"], ours["runs"], deap["successes"], m,
                                          vp.level)
            deap["test"] = dataclasses.asdict(t)
            from evorobo.stats.compare import mann_whitney

            deap["best_fitness_mann_whitney_p"] = mann_whitney(ours_m["best"], deap["best"])
            deap["test_all"] = dataclasses.asdict(t_all)
    tests = {}
    st = [s["name"] for s in specs if s["kind"] == "study"]
    kz = [s["name"] for s in specs if s["kind"] == "koza"]
    if len(st) == 2:
        a, b = rows[st[0]], rows[st[1]]
        tests["study_gp_400_vs_600"] = dataclasses.asdict(rates.two_proportions(
            a["successes"], a["runs"], b["successes"], b["runs"], vp.level))
    if len(kz) == 2:
        a, b = rows[kz[0]], rows[kz[1]]
        tests["koza_400_vs_600"] = dataclasses.asdict(rates.two_proportions(
            a["successes"], a["runs"], b["successes"], b["runs"], vp.level))
    gp400 = next((s["name"] for s in specs if s["kind"] == "study" and s["steps"] == 400), None)
    for s in specs:
        if s["kind"] == "fsm" and gp400 is not None:
            a, b = rows[s["name"]], rows[gp400]
            tests[f"{s['label']} vs the study's GP, 400 steps"] = dataclasses.asdict(
                rates.two_proportions(a["successes"], a["runs"], b["successes"], b["runs"],
                                      vp.level))
    result = {"params": dataclasses.asdict(vp), "rows": rows, "deap": deap, "tests": tests}
    result["figures"] = validation_figures(result, out)
    result["markdown"] = validation_markdown(result)
    return result


