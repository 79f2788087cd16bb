"""`evorobo study symmetry --illuminate`: the map of the kinds of pursuit robots (MAP-Elites).

Which kinds of robot does the task reward? MAP-Elites (pyribs' archive, the genome's own
variation: the GP tree and the morphology varied as in the study) keeps the best robot found
for every sensor arrangement, a grid over the two visual axes (`axis_L`, `axis_R`: each
sensor's axis from the heading, R's mirrored, so a symmetric robot sits on the diagonal), in
Cases A and B at the study's budget (population x generations evaluations a run). Every cell
of the pooled archive is re-measured on fresh trials (the archive's own scores are lucky: each
won its cell on 2 trials); the best are measured once more on other fresh trials (the number
reported is not the one they were chosen on) and classified as the study does
(Type I, functionally symmetric Type II, other), beside the study's GP runs of the same budget
(their best-of-run robots, re-measured and classified the same way, drawn on the map).
"""

from __future__ import annotations

import dataclasses
import json
import time
from dataclasses import dataclass
from pathlib import Path

AXIS_RANGE = (-90.0, 180.0)  # radial axes: alpha in [0, 90] plus gamma in [-90, 90]


@dataclass(frozen=True)
class IlluminateParams:
    """The illumination's sizes: runs, population and generations of each MAP-Elites run,
    its grid, variation, and how many cells are re-measured."""
    runs: int = 10
    population: int = 300  # genomes asked each generation (the study's population)
    generations: int = 300
    bins: tuple[int, int] = (27, 27)  # 10-degree cells
    crossover: float = 0.3
    mutation: float = 0.7  # parents come from the archive: variation is all it does
    qd_worst: float = 2.0  # a score this bad counts as nothing (random robots: median 0.5)
    reeval_trials: int = 20
    top_cells: int = 40  # pooled cells re-measured and classified, per case
    cases: tuple[str, ...] = ("A", "B")


FULL = IlluminateParams()
QUICK = IlluminateParams(runs=3, population=100, generations=60, bins=(18, 18),
                         reeval_trials=8, top_cells=20)


def specs(params: IlluminateParams, quick: bool) -> list[dict]:
    """Per case: the MAP-Elites experiment and the study's GP experiment of the same budget."""
    from evorobo_studies.symmetry import presets
    from evorobo_studies.symmetry.plan import make_specs

    base = presets.QUICK if quick else presets.FULL
    gp = dataclasses.replace(base, runs=params.runs, population=params.population,
                             generations=params.generations, noise=(0,), cases=params.cases)
    prefix = "symmetry-quick" if quick else "symmetry"
    out = []
    for s in make_specs(gp, prefix):
        case = s["case"]
        me = json.loads(json.dumps(s["config"]))
        name = f"{prefix}-illuminate-{case}-p{params.population}g{params.generations}"
        me["experiment"].update(name=name, description=f"symmetry study, MAP-Elites over the "
                                                       f"sensor axes: case {case}")
        me["evolution"] = {"strategy": "map-elites", "population": params.population,
                           "generations": params.generations, "crossover": params.crossover,
                           "mutation": params.mutation, "stop_at_success": False,
                           "top_k": 10}
        me["strategy"] = {"descriptors": ["axis_L", "axis_R"], "bins": list(params.bins),
                          "low": [AXIS_RANGE[0]] * 2, "high": [AXIS_RANGE[1]] * 2,
                          "emitter": "genome", "qd_worst": params.qd_worst}
        out.append({"case": case, "me": {"name": name, "config": me}, "gp": s,
                    "gp_params": gp})
    return out


def run(args) -> int:
    """`evorobo study symmetry --illuminate`: run (resuming) MAP-Elites and the GP runs of the
    same budget, analyse, write illuminate.json, .md and the figures; the exit status. The
    study driver's pieces (`evorobo.studies.driver`) with the study's segments."""
    from evorobo import options
    from evorobo.errors import UserError
    from evorobo.studies import driver
    from evorobo_studies.symmetry.study import RECIPE

    params = QUICK if args.quick else FULL
    kw = {}
    for key in ("runs", "population", "generations"):
        v = getattr(args, key, None)
        if v is not None:
            if v < (2 if key == "population" else 1):
                raise UserError(f"--{key}: too small ({v})")
            kw[key] = v
    if getattr(args, "cases", None):
        cases = tuple(c.strip() for c in args.cases.split(","))
        if any(c not in ("A", "B") for c in cases):
            raise UserError(f"--cases: A and/or B, found {args.cases!r}")
        kw["cases"] = cases
    params = dataclasses.replace(params, **kw)
    workers = options.check_workers(args.workers)
    db = Path(args.db)
    out = args.out or (db.parent / ("symmetry-illuminate-quick" if args.quick
                                    else "symmetry-illuminate"))
    plan = specs(params, args.quick)
    t0 = time.perf_counter()
    if not args.analyse_only:
        items = []
        for p in plan:
            items.append({"label": f"case {p['case']}: MAP-Elites", "config": p["me"]["config"]})
            items.append({"label": f"case {p['case']}: GP (the study)",
                          "config": p["gp"]["config"]})
        driver.run_plan(items, db, workers, quiet=args.quiet,
                        title="symmetry study, illuminated", max_segment=RECIPE.max_segment)
    seconds = time.perf_counter() - t0
    result = driver.analysed(lambda: analyse(db, plan, params), db)
    result["seconds_running"] = None if args.analyse_only else round(seconds, 1)
    from evorobo.files import ensure_dir

    ensure_dir(out)
    result["figures"] = figures(result, plan, out)
    driver.write_files(out, {"illuminate.json": options.dumps(result, indent=1),
                             "illuminate.md": markdown(result)}, db)
    con = options.results_console()
    con.print(markdown(result), markup=False, highlight=False)
    con.print(f"tables, figures and illuminate.json in {out}"
              + ("" if args.analyse_only else f"; {seconds:.0f} s of runs"))
    return 0


def _axes(morph) -> tuple[float, float]:
    return float(morph[0] + morph[2]), float(morph[3] + morph[5])


def analyse(db: Path, plan: list[dict], params: IlluminateParams) -> dict:
    """The MAP-Elites archives and the GP runs of `plan` from the store: coverage, QD score,
    the best cells re-measured and classified, beside the GP's best-of-run robots."""
    import numpy as np

    from evorobo.errors import UserError
    from evorobo.runs.store import Store
    from evorobo.stats.intervals import mean_t
    from evorobo.tasks.pursuit import sim
    from evorobo.tasks.pursuit.genome import parse_tree, table_of
    from evorobo_studies.symmetry.analysis import elite_rows
    from evorobo_studies.symmetry.analysis.classify import classify
    from evorobo_studies.symmetry.analysis.stored_config import stored_task

    cases = []
    with Store(db, readonly=True) as store:
        have = set(store.experiments()["name"])
        for p in plan:
            for part in ("me", "gp"):
                if p[part]["name"] not in have:
                    raise UserError(f"{db}: no experiment {p[part]['name']!r} yet (run "
                                    f"without --analyse-only)")
            arena = stored_task(p["me"]["config"]).arena()
            arch = store.archive(p["me"]["name"])
            pooled: dict[int, dict] = {}
            for _, r in arch.iterrows():
                c = int(r["cell"])
                if c not in pooled or r["fitness"] < pooled[c]["fitness"]:
                    pooled[c] = {"cell": c, "run": int(r["run"]), "fitness": float(r["fitness"]),
                                 "position": r["position"], "axes": r["descriptors"],
                                 "genome": r["genome"]}
            metrics = store.metrics(p["me"]["name"])
            last = metrics[metrics["generation"] == metrics.groupby("run")["generation"]
                           .transform("max")]
            per_run = {k: last[last["name"] == k]["value"].tolist()
                       for k in ("coverage", "qd_score", "archive_best")}
            # Every pooled cell re-measured on fresh trials (the archive's scores are the
            # lucky ones: each survived selection on 2 trials), the best classified.
            cells = list(pooled.values())
            tables = np.array([table_of(parse_tree(r["genome"]["tree"])) for r in cells],
                              np.int8).reshape(-1, 4)
            morphs = np.array([r["genome"]["morph"] for r in cells], float).reshape(-1, 6)
            if len(cells):
                refit, _, _ = sim.evaluate(tables, morphs, arena, 10**9 + 7,
                                           params.reeval_trials)
                for r, f in zip(cells, refit):
                    r["remeasured"] = float(f)
            order = sorted(range(len(cells)), key=lambda k: cells[k]["remeasured"])
            top = order[: params.top_cells]
            # the best cells chosen on that measurement are scored again on other fresh trials:
            # the number reported is not the one they were chosen on (no winner's curse)
            if top:
                again, _, _ = sim.evaluate(tables[top], morphs[top], arena, 10**9 + 9,
                                           params.reeval_trials)
            elites = []
            for j, k in enumerate(top):
                r = cells[k]
                cl = classify(tables[k], morphs[k], arena, trials=5)
                elites.append({**{x: r[x] for x in ("cell", "run", "position", "axes")},
                               "fitness_archive": r["fitness"], "fitness_chosen": r["remeasured"],
                               "fitness": float(again[j]),
                               "kind": cl.kind, "symmetric": bool(cl.symmetric),
                               "theta_cpa": cl.theta_cpa, "table": tables[k].tolist(),
                               "morph": morphs[k].tolist(), "tree": r["genome"]["tree"]})
            gp_rows = [r for r in elite_rows(store, p["gp"], p["gp_params"])
                       if r["rank"] == 0]
            gp = [{"run": r["run"], "fitness": r["fitness"], "kind": r["kind_met"],
                   "symmetric": r["symmetric_met"], "axes": list(_axes(r["morph"])),
                   "theta_cpa": r["theta_cpa_met"]} for r in gp_rows]
            kinds = {}
            for kind in ("I", "II", "other"):
                mine = [e for e in elites if e["kind"] == kind]
                # chosen on the first re-measurement, reported from the second
                best = min(mine, key=lambda e: e["fitness_chosen"]) if mine else None
                gk = [g for g in gp if g["kind"] == kind]
                kinds[kind] = {"cells": len(mine),
                               "best": None if best is None else {
                                   "fitness": best["fitness"], "axes": best["axes"],
                                   "cell": best["cell"]},
                               "gp_runs": len(gk),
                               "gp_best": min((g["fitness"] for g in gk), default=None)}
            cov, qd = mean_t(per_run["coverage"]), mean_t(per_run["qd_score"])
            gp_fit = mean_t([g["fitness"] for g in gp])
            cases.append({"case": p["case"], "me": p["me"]["name"], "gp": p["gp"]["name"],
                          "cells": len(pooled), "grid": list(params.bins),
                          "coverage": list(cov), "qd_score": list(qd),
                          "archive_best_runs": per_run["archive_best"],
                          "elites": elites, "kinds": kinds, "gp_best_of_run": gp,
                          "gp_fitness": list(gp_fit),
                          "pooled": [{k: r.get(k) for k in ("cell", "position", "fitness",
                                                            "remeasured")}
                                     for r in pooled.values()]})
    for c, p in zip(cases, plan):
        c["landscape"] = landscape_kinds(c["case"], stored_task(p["me"]["config"])
                                         .arena())
        c["answer"] = _answer(c)
    return {"params": dataclasses.asdict(params), "cases": cases}


# The landscape's classes in the study's three kinds: its "cross4" (a four-action cross point
# that is not symmetric) is one of the study's "other" robots.
LANDSCAPE_KINDS = {"I": ("I",), "II": ("II",), "other": ("other", "cross4")}


def landscape_kinds(case: str, arena) -> dict | None:
    """The best robot of each kind in the stored landscape of the pursuit task (every decision
    table with its morphology optimised: `evorobo_studies.symmetry.search.analysis`), for the map
    to be read against; None when no landscape was stored for this case under this arena's model."""
    from evorobo_studies.symmetry.search import analysis as symmetry_search

    stored = symmetry_search.load() or {}
    for reading in (stored.get("readings") or {}).values():
        c = (reading.get("cases") or {}).get(case)
        if not c or any(getattr(arena, k, None) != v for k, v in c["model"].items()
                        if k != "case"):
            continue
        optima = c.get("class_optima") or {}
        out = {}
        for kind, types in LANDSCAPE_KINDS.items():
            found = [optima[t] for t in types if optima.get(t)]
            best = min(found, key=lambda e: e["fitness"]) if found else None
            out[kind] = None if best is None else {
                "fitness": best["fitness"], "ci": best["ci"], "type": best["type"]}
        opt = c.get("optimum") or {}
        return {"kinds": out, "optimum": {k: opt.get(k) for k in ("fitness", "ci", "type")},
                "validate_trials": (c.get("budget") or {}).get("validate_trials")}
    return None


def _answer(c: dict) -> str:
    order = sorted(((k, v) for k, v in c["kinds"].items() if v["best"] is not None),
                   key=lambda kv: kv[1]["best"]["fitness"])
    if not order:
        return f"Case {c['case']}: no elite classified."
    best_k, b = order[0]
    gp_kinds = {k: v["gp_runs"] for k, v in c["kinds"].items()}
    others = "; ".join(f"best {k}: {v['best']['fitness']:.3f}" for k, v in order[1:])
    text = (f"Case {c['case']}: the map's best kind is {_kind(best_k)} (re-measured "
            f"{b['best']['fitness']:.3f} at axes L {b['best']['axes'][0]:.0f}, R "
            f"{b['best']['axes'][1]:.0f} deg){'; ' + others if others else ''}. The GP's "
            f"best-of-run robots: {gp_kinds['I']} Type I, {gp_kinds['II']} Type II, "
            f"{gp_kinds['other']} other, mean re-measured {c['gp_fitness'][0]:.3f}.")
    land = c.get("landscape")
    if land and land["optimum"].get("fitness") is not None:
        opt = land["optimum"]
        text += (f" The landscape's optimum is {_LAND_TYPE[opt['type']]} at "
                 f"{opt['fitness']:.3f}; its best " + ", ".join(
                     f"{_kind(k)} {v['fitness']:.3f}" for k, v in land["kinds"].items() if v)
                 + ".")
        # the map is short of the task wherever its best of a kind lies above the interval of
        # the landscape's best of that kind (lower is better)
        short = [k for k, v in land["kinds"].items() if v and c["kinds"][k]["best"]
                 and c["kinds"][k]["best"]["fitness"] > v["ci"][1]]
        if short:
            text += (" The map's best " + ", ".join(_kind(k) for k in short) + " lie above "
                     "the landscape's intervals: at this budget the map is short of the task's "
                     "optima (a search gap), not a picture of what the model rewards.")
    return text


_LAND_TYPE = {"I": "Type I", "II": "Type II", "cross4": "a four-action cross point (other)",
              "other": "other"}


def _kind(k: str) -> str:
    return {"I": "Type I", "II": "Type II (functionally symmetric)", "other": "other"}[k]


def _ci(m) -> str:
    mean, lo, hi = m
    if mean != mean:
        return "–"
    return f"{mean:.3f}" + ("" if lo != lo else f" [{lo:.3f}, {hi:.3f}]")


def markdown(result: dict) -> str:
    """The illumination's result as markdown: per case, the map's kinds beside the GP runs and
    the landscape, and the answer."""
    p = result["params"]
    lines = []
    for c in result["cases"]:
        lines.append(f"### Case {c['case']}: MAP-Elites over the sensor axes, {p['runs']} runs "
                     f"of {p['population']} x {p['generations']}, grid "
                     f"{c['grid'][0]} x {c['grid'][1]}\n")
        lines.append(f"Pooled archive (the best of each cell over the runs, every one "
                     f"re-measured on {p['reeval_trials']} fresh trials; the best again on "
                     f"{p['reeval_trials']} others for the table): {c['cells']} cells; "
                     f"per run coverage {_ci(c['coverage'])},"
                     f" QD score {_ci(c['qd_score'])} (mean [t 95 %]); the GP's best of run, "
                     f"re-measured: {_ci(c['gp_fitness'])}.\n")
        land = (c.get("landscape") or {}).get("kinds")
        lines.append(f"| kind | of the {p['top_cells']} best cells (re-measured) | best "
                     f"re-measured fitness "
                     "| its axes L, R (deg) | GP best-of-run robots of this kind | their best "
                     "| landscape's best of this kind [95 %] |")
        lines.append("| --- | --- | --- | --- | --- | --- | --- |")
        for k, v in c["kinds"].items():
            b = v["best"]
            fit = "–" if b is None else f"{b['fitness']:.3f}"
            where = "–" if b is None else f"{b['axes'][0]:.0f}, {b['axes'][1]:.0f}"
            gbest = "–" if v["gp_best"] is None else f"{v['gp_best']:.3f}"
            lb = (land or {}).get(k)
            lcell = ("not stored for this model" if land is None else "–" if lb is None else
                     f"{lb['fitness']:.3f} [{lb['ci'][0]:.3f}, {lb['ci'][1]:.3f}]"
                     + (" (4-action cross point)" if lb["type"] == "cross4" else ""))
            lines.append(f"| {_kind(k)} | {v['cells']} | {fit} | {where} | {v['gp_runs']} | "
                         f"{gbest} | {lcell} |")
        lines.append("")
        lines.append(c["answer"])
        lines.append("")
    return "\n".join(lines)


def figures(result: dict, plan, out: Path) -> list[str]:
    """The map of each case (its cells coloured by kind, the GP's best robots on it) into `out`."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from evorobo.stats.plots import save_png

    made = []
    n = len(result["cases"])
    fig, axes = plt.subplots(1, n, figsize=(5.6 * n, 4.8), squeeze=False)
    lo, hi = AXIS_RANGE
    for ax, c in zip(axes[0], result["cases"]):
        nx, ny = c["grid"]
        img = np.full((ny, nx), np.nan)
        for r in c["pooled"]:
            i, j = r["position"]
            img[j, i] = r["remeasured"]
        im = ax.imshow(img, origin="lower", extent=(lo, hi, lo, hi), cmap="viridis_r",
                       vmin=np.nanmin(img) if np.isfinite(img).any() else 0,
                       vmax=float(np.nanquantile(img, 0.9)) if np.isfinite(img).any() else 1)
        fig.colorbar(im, ax=ax, label="the cell's elite re-measured (lower is better)")
        ax.plot([lo, hi], [lo, hi], color="w", lw=0.6, ls=":")
        marks = {"I": "^", "II": "*", "other": "o"}
        for kind, m in marks.items():
            e = [x for x in c["elites"] if x["kind"] == kind]
            if e:
                ax.scatter([x["axes"][0] for x in e], [x["axes"][1] for x in e], marker=m,
                           s=40, facecolor="none", edgecolor="w", lw=0.9,
                           label=f"best cells: {kind}")
        g = c["gp_best_of_run"]
        if g:
            ax.scatter([x["axes"][0] for x in g], [x["axes"][1] for x in g], marker="x",
                       color="r", s=36, label="GP best of run")
        ax.set_xlabel("axis L (deg from the heading)")
        ax.set_ylabel("axis R (deg, mirrored)")
        ax.set_title(f"Case {c['case']}: the archive, pooled over runs")
        ax.legend(loc="upper left", fontsize=7, framealpha=0.6)
    made.append(save_png(fig, out / "illuminate-map.png").name)
    return made
