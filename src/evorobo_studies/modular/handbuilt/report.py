"""The hand-built robots' results: each body's best fitness over its CMA-ES runs (mean with a
Student-t interval), whether each run's best robot shows the chapter's finding (rest pose,
motion, either; Clopper-Pearson intervals over runs), beside the evolved bests of the
experiments given (re-measured with today's detectors) and 50 random genomes of each task.

Files in OUT: `handbuilt-summary.json` (everything), `handbuilt-tables.md` (the tables the
docs show), `handbuilt-stored.json` (the compact copy kept in the package for the report:
`evorobo_studies/modular/handbuilt/data/modular_handbuilt.json`), per task
`handbuilt-ARENA-fitness.png` (every
run's best fitness: random, evolved, hand-built), `handbuilt-ARENA-curves.png` (best so far
against evaluations) and `handbuilt-ARENA-bodies.png` (rest poses), and with media a picture
of each body's best robot and GIFs of the `gifs` best bodies per task.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

RANDOM_GENOMES = 50


def _findings(arena: str, **more) -> dict:
    """The tests of `arena`: its finding under each reading (either, at rest, in motion: the
    descriptors `ARENA_finding...`), then `more`."""
    readings = {k: (lambda d, key=f"{arena}_{k}": d[key])
                for k in ("finding", "finding_rest", "finding_motion")}
    return {**readings, **more}


# What is counted per task on one robot's descriptors (name -> test); "finding" is either
# reading, rest pose or motion.
FINDINGS = {
    "plane": _findings("plane", rolls_once=lambda d: d["roll_turns"] >= 1.0,
                       yaws_once=lambda d: d["yaw_turns"] >= 1.0),
    "stairs": _findings("stairs", climbs_first_step=lambda d: d["steps"] >= 1.0,
                        climbs_second_step=lambda d: d["steps"] >= 2.0),
}


def fitness_stats(values) -> dict:
    """Count, mean with its Student-t 95 % interval, median, extremes and the values."""
    from evorobo.stats.intervals import mean_t

    v = [float(x) for x in values]
    m, lo, hi = mean_t(v)
    return {"n": len(v), "mean": m, "ci": [lo, hi], "method": "student-t",
            "median": float(np.median(v)) if v else None,
            "max": max(v) if v else None, "min": min(v) if v else None, "values": v}


def rates(descs: list[dict], arena: str) -> dict:
    """The rate of each finding of `arena` (`FINDINGS`) among the descriptors `descs`."""
    from evorobo_studies.modular.analysis import rate

    return {k: rate(sum(bool(t(d)) for d in descs), len(descs))
            for k, t in FINDINGS[arena].items()}


def _task(section: dict):
    from evorobo.tasks.modular.task import TaskConfig

    return TaskConfig(**section)


def measure(body, task) -> dict:
    """A robot's descriptors (`describe`, the task's own episode) with its fitness; under the
    robust fitness (`[task] robust`) `fitness` is the robust score, `worst` its worst cell and
    `nominal_fitness` the fitness of the task's own episode, where the findings are read."""
    from evorobo_studies.modular.analysis.descriptors import describe

    d = describe(body, task.spec, task.episode).to_json()
    rset = task.robust_set
    if rset is not None:
        from evorobo.tasks.modular.robust import run_robust

        r = run_robust(body, task.spec, task.episode, rset)
        d.update(nominal_fitness=d["fitness"], fitness=r.fitness, worst=r.worst)
    return d


def random_baseline(arena: str, section: dict, n: int = RANDOM_GENOMES, seed: int = 0) -> dict:
    """Random genomes of the task's own genome (plane: Messy GA, stairs: GP), drawn like an
    initial population, measured like the rest."""
    from evorobo.tasks.resolve import build_problem, resolve_config
    from evorobo_studies.modular.presets import FULL, SEED

    cfg = resolve_config({"experiment": {"name": f"random-{arena}", "seed": SEED},
                          "task": {"kind": "modular", **section},
                          "genome": dict(FULL[arena]["genome"]),
                          "evolution": dict(FULL[arena]["evolution"])})
    problem = build_problem(cfg)
    task = _task(section)
    pop = problem.space.init_population(n, np.random.default_rng(seed))
    descs = [measure(problem.develop(pop, i), task) for i in range(n)]
    return {"genomes": n, "seed": seed, "fitness": fitness_stats([d["fitness"] for d in descs]),
            "rates": rates(descs, arena)}


def evolved_block(summary: dict, section: dict) -> dict:
    """An evolved experiment's best robots, re-measured (today's simulator and detectors) in
    the hand-built robots' set-up."""
    from evorobo.tasks.modular.body import Body

    task = _task(section)
    runs = summary["runs"]
    descs = [measure(Body.from_json(e["best_body"]), task) for e in runs]
    evals = [e.get("evaluations") for e in runs]
    cpu = [e.get("cpu_seconds") for e in runs]
    return {"experiment": summary["experiment"], "runs": len(runs),
            "evaluations_per_run": int(np.median(evals)) if all(evals) else None,
            "cpu_seconds_per_run": [float(c) for c in cpu] if all(
                c is not None for c in cpu) else None,
            "wall_seconds_per_run": [float(e["compute_seconds"]) for e in runs],
            "stored_fitness": fitness_stats([e["best_fitness"] for e in runs]),
            "fitness": fitness_stats([d["fitness"] for d in descs]),
            "rates": rates(descs, summary["arena"]),
            "best": [{"run": e["run"], "fitness": d["fitness"], "body": e["best_body"]}
                     for e, d in sorted(zip(runs, descs), key=lambda p: -p[1]["fitness"])[:3]]}


# -- existence and rates, said apart ----------------------------------------------------------
MOVES = {"plane": "rolls_once", "stairs": "climbs_first_step"}


def existence(summary: dict, arena: str) -> list[dict]:
    """Each finding of `arena` said two ways: *found at all* (some robot shows it: the first
    budget where an evolved run's best does, and whether any hand-built run's best does) and
    its *rate* over runs at each budget with the Clopper-Pearson interval. The chapter
    describes one robot per task, so its findings are existence claims: a rate of 0 of 20 says
    the search rarely finds a robot, not that the model has none."""
    from evorobo_studies.modular.analysis import rate

    a = summary["arenas"][arena]
    ev = sorted(a["evolved"], key=lambda e: (e["evaluations_per_run"] or 0, e["experiment"]))
    built = {n: b for n, b in summary["bodies"].items() if b["task"] == arena}
    out = []
    for key in ("finding", "finding_rest", "finding_motion", MOVES[arena]):
        by = [{"experiment": e["experiment"], "evaluations": e["evaluations_per_run"],
               **e["rates"][key]} for e in ev]
        hits = [r["evaluations"] for r in by if r["k"] > 0]
        k_all, n_all = sum(r["k"] for r in by), sum(r["n"] for r in by)
        with_it = sorted(n for n, b in built.items() if b["rates"][key]["k"] > 0)
        out.append({"arena": arena, "reading": key, "by_budget": by,
                    "found_at_all": bool(hits), "first_budget": min(hits) if hits else None,
                    "evolved_all_budgets": rate(k_all, n_all),
                    "hand_built_bodies_with_it": with_it,
                    "hand_built_runs": rate(sum(built[n]["rates"][key]["k"] for n in built),
                                            sum(built[n]["rates"][key]["n"] for n in built)),
                    "random": a["random"]["rates"][key]})
    return out


def existence_markdown(rows: list[dict]) -> str:
    """The existence table (`existence`) as Markdown."""
    names = {"finding": "the finding, either reading", "finding_rest": "at rest",
             "finding_motion": "in motion", "rolls_once": "rolls >= 1 turn",
             "climbs_first_step": "climbs step 1"}
    lines = ["| task | reading | found at all by evolution (first budget) | rate by budget "
             "(evaluations a run: runs whose best shows it [95 % CI]) | all budgets | "
             "hand-built runs, all bodies pooled (the bodies whose runs show it) | "
             "random genomes |", "|" + "---|" * 7]
    for e in rows:
        first = f"yes ({e['first_budget']})" if e["found_at_all"] else "no"
        by = "; ".join(f"{r['evaluations']}: {_pct(r)}" for r in e["by_budget"])
        bodies = ", ".join(e["hand_built_bodies_with_it"]) or "none"
        lines.append(f"| {e['arena']} | {names.get(e['reading'], e['reading'])} | {first} | "
                     f"{by} | {_pct(e['evolved_all_budgets'])} | {_pct(e['hand_built_runs'])}"
                     f" ({bodies}) | {_pct(e['random'])} |")
    return "\n".join(lines) + "\n"


def reconcile(main: dict, descs: list[dict]) -> dict:
    """The finding's rate as an evolved experiment's own summary has it (the study's table:
    its reading, the simulator and detectors it ran with) beside the same runs' bests
    re-measured today (`descs`, one `describe` dict a run: the hand-built table's numbers),
    run by run, with the cause of each difference: the rest-pose rule (the support or legs
    read on the unchanged lattice differ), the simulation (the robot no longer climbs, rolls
    or turns the same), or the motion reading (found in motion only)."""
    from evorobo_studies.modular.analysis import rate

    arena = main["arena"]
    key = f"{arena}_finding"
    runs = main["runs"]
    if len(runs) != len(descs):
        raise ValueError("one re-measured descriptor a run")
    then_reading = "either" if f"{key}_motion" in runs[0]["best"] else "rest"
    rows = []
    for e, d in zip(runs, descs):
        b = e["best"]
        then = bool(b[key])
        rest, motion, either = (bool(d[f"{key}_rest"]), bool(d[f"{key}_motion"]),
                                bool(d[key]))
        now = either if then_reading == "either" else rest
        causes = []
        if then != now:
            if arena == "stairs":
                if b["rear_support_shape"] != d["rear_support_shape"]:
                    causes.append("rest-pose rule: support "
                                  f"{b['rear_support_shape']} -> {d['rear_support_shape']}")
                if (b["steps"] >= 1) != (d["steps"] >= 1):
                    causes.append(f"simulation: climbing level {b['steps']:.2f} -> "
                                  f"{d['steps']:.2f}")
            else:
                for t in ("roll_turns", "yaw_turns"):
                    if (b[t] >= 1) != (d[t] >= 1):
                        causes.append(f"simulation: {t.replace('_', ' ')} {b[t]:.2f} -> "
                                      f"{d[t]:.2f}")
                for t in ("roll_perpendicular_legs", "yaw_perpendicular_legs"):
                    if t in b and (b[t] >= 1) != (d[t] >= 1):
                        causes.append(f"rest-pose rule: {t.replace('_', ' ')} {b[t]} -> "
                                      f"{d[t]}")
            causes = causes or ["other"]
        if either and not rest:
            causes.append("motion reading only")
        rows.append({"run": e["run"], "then": then, "rest": rest, "motion": motion,
                     "either": either, "fitness_then": float(e["best_fitness"]),
                     "fitness_now": float(d["fitness"]), "causes": causes})
    n = len(rows)
    count = {k: sum(r[k] for r in rows) for k in ("then", "rest", "motion", "either")}
    return {"experiment": main["experiment"], "arena": arena, "then_reading": then_reading,
            "runs": rows, "rates": {k: rate(v, n) for k, v in count.items()},
            "lost_at_rest": [r["run"] for r in rows if r["then"] and not r["rest"]],
            "gained_at_rest": [r["run"] for r in rows if r["rest"] and not r["then"]],
            "motion_only": [r["run"] for r in rows if r["either"] and not r["rest"]]}


def reconcile_markdown(recs: list[dict]) -> str:
    """The reconciliations (`reconcile`) as Markdown: the rates, then the runs that differ."""
    lines = ["| experiment | as its own table has it | re-measured: at rest | in motion | "
             "either reading (the hand-built table) | runs that differ (cause) |",
             "|" + "---|" * 6]
    for c in recs:
        r = c["rates"]
        diff = "; ".join(f"run {x['run']}: {', '.join(x['causes'])}" for x in c["runs"]
                         if x["causes"]) or "none"
        lines.append(f"| {c['experiment']} | {_pct(r['then'])} ({c['then_reading']}) | "
                     f"{_pct(r['rest'])} | {_pct(r['motion'])} | {_pct(r['either'])} | "
                     f"{diff} |")
    return "\n".join(lines) + "\n"


def _curve_median(results: list[dict]) -> list[list[float]]:
    """Median over runs of the best fitness so far, at the evaluations of the shortest run."""
    curves = [np.array(r["curve"]) for r in results]
    k = min(len(c) for c in curves)
    ev = curves[0][:k, 0]
    best = np.median(np.stack([c[:k, 1] for c in curves]), axis=0)
    return [[float(a), float(b)] for a, b in zip(ev, best)]


def analyse(bodies, sections: dict, results: list[dict], out: Path, evolved: list[dict],
            media: bool = True, gifs: int = 3, progress: bool = True) -> dict:
    """The hand-built robots' summary from the CMA-ES `results`: each body's fitness and
    findings beside random genomes and the `evolved` experiments, with figures (and pictures and
    GIFs with `media`); written into `out` and returned."""
    from evorobo.tasks.modular.body import Body

    say = (lambda m: print(m, file=sys.stderr, flush=True)) if progress else (lambda m: None)
    t0 = time.perf_counter()
    out = Path(out)
    from evorobo.files import ensure_dir

    ensure_dir(out)
    by_body: dict[str, list[dict]] = {}
    for r in results:
        by_body.setdefault(r["job"]["body"], []).append(r)
    summary = {"bodies": {}, "arenas": {}, "budget": results[0]["job"]["budget"],
               "runs_per_body": max(len(v) for v in by_body.values()),
               "seed": results[0]["job"]["seed"], "sigma0": results[0]["job"]["sigma0"],
               "cma": _cma_version(), "cpu_seconds": sum(r["cpu_seconds"] for r in results),
               "wall_seconds_of_runs": sum(r["wall_seconds"] for r in results)}
    for h in bodies:
        res = sorted(by_body[h.name], key=lambda r: r["job"]["run"])
        task = _task(sections[h.task])
        descs = [measure(Body.from_json(r["body"]), task) for r in res]
        for r, d in zip(res, descs):
            if abs(d["fitness"] - r["best_fitness"]) > 1e-12:
                raise RuntimeError(f"{h.name} run {r['job']['run']}: the stored robot scores "
                                   f"{d['fitness']} now, {r['best_fitness']} when optimised")
        best = int(np.argmax([r["best_fitness"] for r in res]))
        summary["bodies"][h.name] = {
            "task": h.task, "role": h.role, "base": h.base, "description": h.description,
            "intended_shape": h.shape, "modules": h.body().n_modules,
            "hinges": int(len(h.body().joints)), "runs": len(res),
            "evaluations": [r["evaluations"] for r in res],
            "restarts": [r["restarts"] for r in res],
            "unstable_episodes": sum(r["unstable"] for r in res),
            "cpu_seconds": [r["cpu_seconds"] for r in res],
            "fitness": fitness_stats([r["best_fitness"] for r in res]),
            "rates": rates(descs, h.task), "descriptors": descs, "best_run": best,
            "best_genome": res[best]["genome"], "best_body": res[best]["body"],
            "runs_bodies": [r["body"] for r in res], "curve_median": _curve_median(res)}
        say(f"{h.name}: best {summary['bodies'][h.name]['fitness']['max']:.3f}, mean "
            f"{summary['bodies'][h.name]['fitness']['mean']:.3f} over {len(res)} runs")
    for arena in sorted({h.task for h in bodies}):
        say(f"{arena}: {RANDOM_GENOMES} random genomes, and the evolved bests re-measured")
        summary["arenas"][arena] = {
            "task": sections[arena],
            "random": random_baseline(arena, sections[arena]),
            "evolved": [evolved_block(s, sections[arena]) for s in evolved
                        if s["arena"] == arena]}
        _figures(summary, arena, out)
        if len(summary["arenas"][arena]["evolved"]) > 1:
            _budget_figure(summary, arena, out)
        if media:
            _media(summary, arena, out, gifs)
    summary["analysis_wall_seconds"] = time.perf_counter() - t0
    from evorobo.options import dumps
    from evorobo.studies import driver

    driver.write_files(out, {"handbuilt-summary.json": dumps(summary, indent=1),  # together
                             "handbuilt-tables.md": markdown(summary),
                             "handbuilt-stored.json": dumps(stored(summary), indent=1)})
    return summary


def _cma_version() -> str | None:
    try:
        import cma

        return cma.__version__
    except ImportError:
        return None


def stored(summary: dict) -> dict:
    """What the report keeps of a summary: no per-run descriptors or curves."""
    import datetime

    keep = ("task", "role", "base", "description", "intended_shape", "modules", "hinges",
            "runs", "fitness", "rates", "best_genome", "best_body", "best_run")
    return {"date": datetime.date.today().isoformat(),
            "budget": summary["budget"], "runs_per_body": summary["runs_per_body"],
            "seed": summary["seed"], "cma": summary["cma"],
            "bodies": {n: {k: b[k] for k in keep} for n, b in summary["bodies"].items()},
            "arenas": {a: {"task": s["task"], "random": s["random"],
                           "evolved": [{k: v for k, v in e.items() if k != "best"}
                                       for e in s["evolved"]]}
                       for a, s in summary["arenas"].items()}}


def _figures(summary: dict, arena: str, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from evorobo.tasks.modular.body import Body, ModuleSpec
    from evorobo.tasks.modular.render import bodies_figure

    names = [n for n, b in summary["bodies"].items() if b["task"] == arena]
    a = summary["arenas"][arena]
    groups = [("random genomes", a["random"]["fitness"], "#999999")]
    groups += [(f"evolved: {e['experiment']}", e["fitness"], "#1f4e8c") for e in a["evolved"]]
    groups += [(n, summary["bodies"][n]["fitness"],
                "#c2571a" if summary["bodies"][n]["role"] == "finding" else "#7a7a30")
               for n in names]
    fig, ax = plt.subplots(figsize=(7.5, 0.45 * len(groups) + 1.4))
    rng = np.random.default_rng(0)
    for k, (_, st, colour) in enumerate(groups):
        v = np.asarray(st["values"])
        ax.scatter(v, k + rng.uniform(-0.15, 0.15, len(v)), s=14, color=colour, alpha=0.7)
        if st["n"] > 1 and st["ci"][0] == st["ci"][0]:
            ax.errorbar(st["mean"], k, xerr=[[st["mean"] - st["ci"][0]],
                                             [st["ci"][1] - st["mean"]]],
                        fmt="D", color="k", ms=5, capsize=3)
    ax.set_yticks(range(len(groups)), [g[0] for g in groups], fontsize=8)
    ax.set_xlabel("best fitness of each run (diamond: mean, bar: 95 % t interval)"
                  if arena == "plane" else "best fitness of each run (climbing level + 0.5 x "
                  "progress; diamond: mean, bar: 95 % t interval)", fontsize=8)
    ax.set_title(f"{arena}: hand-built robots (CMA-ES, body fixed) beside evolved and random",
                 fontsize=9)
    ax.grid(alpha=0.3, axis="x")
    fig.tight_layout()
    fig.savefig(out / f"handbuilt-{arena}-fitness.png", dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6.5, 3.8))
    for n in names:
        c = np.array(summary["bodies"][n]["curve_median"])
        ax.plot(c[:, 0], c[:, 1], label=n,
                ls="-" if summary["bodies"][n]["role"] == "finding" else "--")
    for e in a["evolved"]:
        ax.axhline(e["fitness"]["median"], color="#1f4e8c", lw=1, ls=":")
        ax.text(0, e["fitness"]["median"], f" evolved median ({e['experiment']})",
                fontsize=7, va="bottom", color="#1f4e8c")
    ax.set_xlabel("evaluations (CMA-ES)")
    ax.set_ylabel("best fitness so far, median of runs")
    ax.set_title(f"{arena}: hand-built robots' controllers under CMA-ES", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / f"handbuilt-{arena}-curves.png", dpi=110)
    plt.close(fig)

    section = summary["arenas"][arena]["task"]
    spec = ModuleSpec(size=section["module_size"], shrink=section["shrink"])
    bodies_figure([Body.from_json(summary["bodies"][n]["best_body"]) for n in names],
                  [f"{n}: best {summary['bodies'][n]['fitness']['max']:.2f}" for n in names],
                  spec, out / f"handbuilt-{arena}-bodies.png")


def budget_rows(summary: dict, arena: str, cores: int = 64, runs: int = 100) -> list[dict]:
    """The evolved experiments by budget (evaluations a run): fitness, finding rate, CPU time
    a run and an evaluation, and the wall time of `runs` runs on `cores` cores (the CPU time
    spread perfectly over the cores, as splitting generations across processes allows; with
    whole runs per core alone it is ceil(runs / cores) runs one after the other)."""
    rows = []
    for e in summary["arenas"][arena]["evolved"]:
        cpu = e.get("cpu_seconds_per_run")
        ev = e["evaluations_per_run"]
        row = {"experiment": e["experiment"], "evaluations": ev, "runs": e["runs"],
               "fitness": e["fitness"], "rates": e["rates"]}
        if cpu and ev:
            per_run = float(np.median(cpu))
            row.update(cpu_seconds_per_run=per_run, cpu_ms_per_evaluation=1e3 * per_run / ev,
                       wall_hours_ideal=runs * per_run / cores / 3600,
                       wall_hours_whole_runs=-(-runs // cores) * float(np.max(cpu)) / 3600)
        rows.append(row)
    return sorted(rows, key=lambda r: (r["evaluations"] or 0, r["experiment"]))


def _budget_figure(summary: dict, arena: str, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = [r for r in budget_rows(summary, arena) if r["evaluations"]]
    if not rows:
        return
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 3.8))
    x = np.array([r["evaluations"] for r in rows], dtype=float)
    m = np.array([r["fitness"]["mean"] for r in rows])
    lo = np.array([r["fitness"]["ci"][0] for r in rows])
    hi = np.array([r["fitness"]["ci"][1] for r in rows])
    ax1.errorbar(x, m, yerr=[m - lo, hi - m], fmt="o-", color="#1f4e8c", capsize=3,
                 label="evolved: best of each run (mean, 95 % t)")
    for n, b in summary["bodies"].items():
        if b["task"] != arena:
            continue
        ls = "-" if b["role"] == "finding" else "--"
        ax1.axhline(b["fitness"]["mean"], ls=ls, lw=0.9, alpha=0.8)
        ax1.text(x.max(), b["fitness"]["mean"], f" {n}", fontsize=6, va="center")
    ax1.set_xscale("log")
    ax1.set_xlabel("evaluations per run")
    ax1.set_ylabel("best fitness")
    ax1.set_title(f"{arena}: evolved bests by budget; lines: hand-built (CMA-ES) means",
                  fontsize=8)
    ax1.grid(alpha=0.3)
    ax1.legend(fontsize=7, loc="lower left")
    for key, label, colour in (("finding", "finding, either reading", "#c2571a"),
                               ("finding_rest", "at rest", "#7a7a30"),
                               ("finding_motion", "in motion", "#555555")):
        r = [row["rates"][key] for row in rows]
        p = np.array([v["rate"] for v in r])
        ax2.errorbar(x * {"finding": 1.0, "finding_rest": 0.96, "finding_motion": 1.04}[key], p,
                     yerr=[p - np.array([v["ci"][0] for v in r]),
                           np.array([v["ci"][1] for v in r]) - p],
                     fmt="o-", color=colour, capsize=3, label=label)
    ax2.set_xscale("log")
    for ax in (ax1, ax2):
        ax.set_xticks(sorted(set(x.tolist())), [f"{v:,.0f}" for v in sorted(set(x.tolist()))])
        ax.minorticks_off()
        ax.set_xlim(x.min() / 1.5, x.max() * 1.5)
    ax2.set_ylim(-0.02, 1.02)
    ax2.set_xlabel("evaluations per run")
    ax2.set_ylabel("share of runs whose best shows it")
    ax2.set_title(f"{arena}: the chapter's finding by budget (95 % Clopper-Pearson)",
                  fontsize=8)
    ax2.grid(alpha=0.3)
    ax2.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / f"handbuilt-{arena}-budgets.png", dpi=110)
    plt.close(fig)


def _media(summary: dict, arena: str, out: Path, gifs: int) -> None:
    from evorobo.tasks.modular.body import Body
    from evorobo.tasks.modular.render import render

    task = _task(summary["arenas"][arena]["task"])
    names = [n for n, b in summary["bodies"].items() if b["task"] == arena]
    ranked = sorted(names, key=lambda n: -summary["bodies"][n]["fitness"]["max"])
    for n in names:
        b = summary["bodies"][n]
        gif = out / f"handbuilt-{n}-best.gif" if n in ranked[:gifs] else None
        b["renderer"] = render(Body.from_json(b["best_body"]), task,
                               out / f"handbuilt-{n}-best.png", gif)
        b["picture"] = f"handbuilt-{n}-best.png"
        if gif is not None:
            b["gif"] = gif.name


def _pct(r: dict) -> str:
    if not r["n"]:
        return "–"
    return (f"{r['k']}/{r['n']} = {100 * r['rate']:.0f} % [{100 * r['ci'][0]:.0f}, "
            f"{100 * r['ci'][1]:.0f}]")


def _fit(st: dict) -> str:
    if st["n"] > 1 and st["ci"][0] == st["ci"][0]:
        return f"{st['mean']:.2f} [{st['ci'][0]:.2f}, {st['ci'][1]:.2f}]"
    return f"{st['mean']:.2f}"


def markdown(summary: dict) -> str:
    """The tables of the hand-built robots, per task, as Markdown (what the docs show)."""
    out = []
    for arena, a in summary["arenas"].items():
        extra = "rolls >= 1 turn" if arena == "plane" else "climbs step 1"
        key = "rolls_once" if arena == "plane" else "climbs_first_step"
        out += [f"**{arena}** (best fitness of each run: mean [95 % t interval]; rates over "
                "runs with Clopper-Pearson intervals)", "",
                f"| robot | modules / hinges | runs | best fitness | highest | finding, "
                f"either reading | at rest | in motion | {extra} |", "|" + "---|" * 9]
        for n, b in summary["bodies"].items():
            if b["task"] != arena:
                continue
            r = b["rates"]
            out.append(f"| {n} ({b['role']}) | {b['modules']} / {b['hinges']} | {b['runs']} | "
                       f"{_fit(b['fitness'])} | {b['fitness']['max']:.2f} | "
                       f"{_pct(r['finding'])} | {_pct(r['finding_rest'])} | "
                       f"{_pct(r['finding_motion'])} | {_pct(r[key])} |")
        for e in a["evolved"]:
            r = e["rates"]
            out.append(f"| evolved: {e['experiment']} ({e['evaluations_per_run']} evaluations "
                       f"a run) | | {e['runs']} | {_fit(e['fitness'])} | "
                       f"{e['fitness']['max']:.2f} | {_pct(r['finding'])} | "
                       f"{_pct(r['finding_rest'])} | {_pct(r['finding_motion'])} | "
                       f"{_pct(r[key])} |")
        budget = [r for r in budget_rows(summary, arena) if "cpu_seconds_per_run" in r]
        r = a["random"]["rates"]
        out.append(f"| random genomes | | {a['random']['genomes']} | "
                   f"{_fit(a['random']['fitness'])} | {a['random']['fitness']['max']:.2f} | "
                   f"{_pct(r['finding'])} | {_pct(r['finding_rest'])} | "
                   f"{_pct(r['finding_motion'])} | {_pct(r[key])} |")
        out.append("")
        if budget:
            out += [f"**{arena}, evolved by budget** (CPU time: median of the runs; 64 cores, "
                    "100 runs: the CPU time spread over the cores / whole runs per core)", "",
                    "| experiment | evaluations a run | runs | best fitness | finding, either "
                    "| at rest | in motion | CPU s a run | CPU ms an evaluation | 100 runs on "
                    "64 cores (h) |", "|" + "---|" * 10]
            for b in budget:
                r = b["rates"]
                out.append(f"| {b['experiment']} | {b['evaluations']} | {b['runs']} | "
                           f"{_fit(b['fitness'])} | {_pct(r['finding'])} | "
                           f"{_pct(r['finding_rest'])} | {_pct(r['finding_motion'])} | "
                           f"{b['cpu_seconds_per_run']:.0f} | {b['cpu_ms_per_evaluation']:.1f} "
                           f"| {b['wall_hours_ideal']:.2f} / {b['wall_hours_whole_runs']:.2f} |")
            out.append("")
        out += [f"**{arena}, found at all and how often** (existence and rates said apart)",
                "", existence_markdown(existence(summary, arena))]
    return "\n".join(out)


def print_summary(summary: dict) -> None:
    """The hand-built summary as a console table (stdout)."""
    from rich.table import Table

    from evorobo.options import fit_table, results_console

    table = Table(title="hand-built robots: CMA-ES on the controller, body fixed")
    for col in ("task", "robot", "runs", "best fitness mean [95 % CI]", "highest",
                "finding (either)"):
        table.add_column(col)
    for n, b in summary["bodies"].items():
        r = b["rates"]["finding"]
        table.add_row(b["task"], n, str(b["runs"]), _fit(b["fitness"]),
                      f"{b['fitness']['max']:.3f}", f"{r['k']}/{r['n']}")
    for arena, a in summary["arenas"].items():
        for e in a["evolved"]:
            r = e["rates"]["finding"]
            table.add_row(arena, f"evolved {e['experiment']}", str(e["runs"]),
                          _fit(e["fitness"]), f"{e['fitness']['max']:.3f}",
                          f"{r['k']}/{r['n']}")
        r = a["random"]["rates"]["finding"]
        table.add_row(arena, "random genomes", str(a["random"]["genomes"]),
                      _fit(a["random"]["fitness"]), f"{a['random']['fitness']['max']:.3f}",
                      f"{r['k']}/{r['n']}")
    console = results_console()
    console.print(fit_table(table, console, note="handbuilt-summary.json has them all"))
