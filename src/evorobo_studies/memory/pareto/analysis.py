"""`evorobo study memory --pareto`: the memory the ant needs as a Pareto front (Kim & Hallam 2002).

Instead of one experiment per state count, NSGA-II evolves finite-state machines of up to
`max_states` states with two objectives: food eaten (maximised) and the states the machine
actually uses once minimised (reachable and distinct: `evorobo.genomes.fsm_space.minimise`,
minimised). Each run's final first front says, for every state count k, the most food a
machine of at most k states ate. Over the runs, per k: the share of runs whose front holds a
perfect ant (all the food) with at most k states (Clopper-Pearson interval, and a bootstrap
over runs) and the mean most food (bootstrap over runs), beside the study's own
one-count-at-a-time success rates when the database holds them (`evorobo study memory`).
The same evaluation budget per run as the study (population x generations) and its FSM
variation (crossover of state rows, mutation of entries).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from evorobo.studies.driver import Presets, Ran, Recipe


@dataclass(frozen=True)
class ParetoParams:
    """The Pareto study's parameters: the memory study's budget and FSM variation."""

    runs: int = 20
    population: int = 500
    generations: int = 201
    max_states: int = 10
    trails: tuple[tuple[str, int], ...] = (("santafe", 600), ("johnmuir", 200))
    seed: int = 2006
    crossover: float = 0.6
    mutation: float = 0.4
    bootstrap: int = 2000


FULL = ParetoParams()
QUICK = ParetoParams(runs=8, population=60, generations=41, bootstrap=500)


def plan(params: ParetoParams, prefix: str) -> list[dict]:
    """One experiment per trail: NSGA-II over FSMs of up to `max_states` states."""
    return [{"name": f"{prefix}-{trail}", "trail": trail, "steps": steps,
             "label": f"Pareto front on {trail}", "quick": prefix.endswith("-quick"),
             "config": raw_config(params, f"{prefix}-{trail}", trail, steps)}
            for trail, steps in params.trails]


def raw_config(params: ParetoParams, name: str, trail: str, steps: int) -> dict:
    """The raw config of one trail's experiment."""
    return {
        "experiment": {"name": name, "seed": params.seed, "runs": params.runs,
                       "description": f"memory study, Pareto front: FSMs of up to "
                                      f"{params.max_states} states on {trail} (NSGA-II)"},
        "task": {"kind": "ant", "trail": trail, "steps": steps},
        "genome": {"kind": "fsm", "states": params.max_states},
        "evolution": {"strategy": "nsga2", "population": params.population,
                      "generations": params.generations, "crossover": params.crossover,
                      "mutation": params.mutation, "stop_at_success": False, "top_k": 1},
        "strategy": {"objectives": ["fitness", "states"], "senses": ["max", "min"],
                     "reference": [0.0, params.max_states + 1.0]},
    }


def _record(result: dict, ran: Ran) -> None:
    """The seconds of runs, then the figures (into the output folder)."""
    from evorobo.files import ensure_dir

    result["seconds_running"] = None if ran.seconds is None else round(ran.seconds, 1)
    ensure_dir(ran.out)
    result["figures"] = figures(result, ran.out)


def files(result: dict) -> dict[str, str]:
    """`pareto.json` (the whole result) and `pareto.md`."""
    from evorobo.options import dumps

    return {"pareto.json": dumps(result, indent=1), "pareto.md": markdown(result)}


def _lines(result: dict, out: Path, con) -> None:
    con.print(markdown(result), markup=False, highlight=False)


def _fronts(store, name: str) -> dict[int, list[tuple[float, float]]]:
    f = store.front(name)
    out: dict[int, list] = {}
    for run, o in zip(f["run"], f["objectives"]):
        out.setdefault(int(run), []).append((float(o[0]), float(o[1])))
    return out


def analyse(db: Path, specs: list[dict], params: ParetoParams, out: Path) -> dict:
    """Per trail and state count k: the share of runs whose final front holds a perfect ant
    with at most k states, the mean most food, the hypervolume curve, and the study's own
    one-count-at-a-time rates where the database holds them (figures: `figures`)."""
    import numpy as np

    from evorobo.errors import UserError
    from evorobo.runs.store import Store
    from evorobo.stats.intervals import mean_t, run_bootstrap
    from evorobo.stats.rates import clopper_pearson
    from evorobo.tasks.ant.trails import load_trail

    trails = []
    with Store(db, readonly=True) as store:
        have = set(store.experiments()["name"])
        for spec in specs:
            name, trail, steps, quick = spec["name"], spec["trail"], spec["steps"], spec["quick"]
            if name not in have:
                raise UserError(f"{db}: no experiment {name!r} yet (run without "
                                f"--analyse-only)")
            food = load_trail(trail).food
            fronts = _fronts(store, name)
            runs = sorted(fronts)
            rows = []
            for k in range(1, params.max_states + 1):
                best = [max([f for f, s in fronts[r] if s <= k], default=0.0) for r in runs]
                perfect = [b >= food for b in best]
                n_ok = int(sum(perfect))
                lo, hi = clopper_pearson(n_ok, len(runs))
                per_run = [{"run": r, "best": b, "ok": float(p)}
                           for r, b, p in zip(runs, best, perfect)]
                boot_share = run_bootstrap(lambda rs: float(np.mean([x["ok"] for x in rs])),
                                           per_run, reps=params.bootstrap)
                boot_food = run_bootstrap(lambda rs: float(np.mean([x["best"] for x in rs])),
                                          per_run, reps=params.bootstrap)
                m, _, _ = mean_t(best)
                rows.append({"states": k, "runs": len(runs), "perfect": n_ok,
                             "share": n_ok / len(runs) if runs else float("nan"),
                             "share_ci": [float(lo), float(hi)],
                             "share_ci_runs": list(boot_share),
                             "mean_food": m, "mean_food_ci_runs": list(boot_food),
                             "best_per_run": best})
            hv = store.metrics(name)
            hv = hv[hv["name"] == "hypervolume"]
            curve = hv.groupby("generation")["value"].median()
            trails.append({"trail": trail, "steps": steps, "food": food, "experiment": name,
                           "rows": rows, "fronts": {str(r): fronts[r] for r in runs},
                           "hypervolume": {"generation": [int(g) for g in curve.index],
                                           "median": [float(v) for v in curve.values]},
                           "one_count": _one_count(store, have, trail, quick)})
    for t in trails:
        t["answer"] = _answer(t)
    return {"params": {k: getattr(params, k) for k in ("runs", "population", "generations",
                                                      "max_states", "seed", "crossover",
                                                      "mutation")},
            "budget_per_run": params.population * params.generations, "trails": trails}


def _one_count(store, have: set, trail: str, quick: bool) -> list[dict] | None:
    """The study's success rate per state count (one experiment each), where stored."""
    from evorobo.stats.rates import clopper_pearson

    prefix = "memory-quick" if quick else "memory"
    rows = []
    for k in range(1, 11):
        name = f"{prefix}-{trail}-fsm{k:02d}"
        if name not in have:
            continue
        r = store.runs(name)
        done = r[r["status"] == "done"]
        ok = int(done["first_success_generation"].notna().sum())
        lo, hi = clopper_pearson(ok, len(done))
        rows.append({"states": k, "runs": len(done), "successes": ok,
                     "rate": ok / len(done) if len(done) else float("nan"),
                     "ci": [float(lo), float(hi)]})
    return rows or None


def _answer(t: dict) -> str:
    rows = t["rows"]
    any_k = next((r["states"] for r in rows if r["perfect"] > 0), None)
    half = next((r["states"] for r in rows if r["share"] >= 0.5), None)
    text = (f"{t['trail']}: the front's fewest states for a perfect ant (all {t['food']} food) "
            f"in any run: {any_k if any_k is not None else 'none found'}; in at least half "
            f"the runs: {half if half is not None else 'never'}.")
    one = t.get("one_count")
    if one:
        k1 = next((r["states"] for r in one if r["successes"] > 0), None)
        text += (f" One count at a time (the study's experiments): fewest states with a "
                 f"success: {k1 if k1 is not None else 'none'}"
                 + (" (the same answer)." if k1 == any_k else
                    f" ({'a different' if k1 is not None else 'no'} answer)."))
    else:
        text += (" (The study's one-count-at-a-time experiments are not in this database: "
                 "`evorobo study memory` adds them.)")
    return text


def _ci(ci) -> str:
    lo, hi = ci
    if lo != lo:
        return "–"
    return f"[{lo:.2f}, {hi:.2f}]"


def _ci1(ci) -> str:
    lo, hi = ci
    return "–" if lo != lo else f"[{lo:.1f}, {hi:.1f}]"


def markdown(result: dict) -> str:
    """The tables and answers, per trail (`pareto.md` and the console)."""
    lines = []
    p = result["params"]
    for t in result["trails"]:
        lines.append(f"### {t['trail']} ({t['steps']} steps, {t['food']} food): Pareto front, "
                     f"{p['runs']} runs of NSGA-II, population {p['population']} x "
                     f"{p['generations']} generations\n")
        one = {r["states"]: r for r in (t.get("one_count") or [])}
        lines.append("| states <= k | runs with a perfect ant | share [CP 95 %] | share "
                     "[runs resampled] | mean most food [runs resampled] | one count at a "
                     "time: success [CP 95 %] |")
        lines.append("| --- | --- | --- | --- | --- | --- |")
        for r in t["rows"]:
            o = one.get(r["states"])
            oc = (f"{o['successes']}/{o['runs']} {_ci(o['ci'])}" if o else "–")
            lines.append(f"| {r['states']} | {r['perfect']}/{r['runs']} | {r['share']:.2f} "
                         f"{_ci(r['share_ci'])} | {_ci(r['share_ci_runs'])} | "
                         f"{r['mean_food']:.1f} {_ci1(r['mean_food_ci_runs'])} | {oc} |")
        lines.append("")
        lines.append(t["answer"])
        lines.append("")
    return "\n".join(lines)


def figures(result: dict, out: Path) -> list[str]:
    """Each run's final front with the mean most food per k, and the hypervolume curves."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from evorobo.stats.plots import save_png

    made = []
    fig, axes = plt.subplots(1, len(result["trails"]), figsize=(5.2 * len(result["trails"]), 4))
    axes = axes if hasattr(axes, "__len__") else [axes]
    for ax, t in zip(axes, result["trails"]):
        for fr in t["fronts"].values():
            pts = sorted(fr, key=lambda p: p[1])
            ax.step([p[1] for p in pts], [p[0] for p in pts], where="post", color="0.7",
                    lw=0.8)
            ax.plot([p[1] for p in pts], [p[0] for p in pts], ".", color="0.5", ms=3)
        ks = [r["states"] for r in t["rows"]]
        ax.plot(ks, [r["mean_food"] for r in t["rows"]], "o-", color="C0",
                label="mean most food, <= k states")
        lo = [r["mean_food_ci_runs"][0] for r in t["rows"]]
        hi = [r["mean_food_ci_runs"][1] for r in t["rows"]]
        ax.fill_between(ks, lo, hi, color="C0", alpha=0.2, label="runs resampled, 95 %")
        ax.axhline(t["food"], color="k", ls=":", lw=0.8)
        ax.set_xlabel("states used (minimised)")
        ax.set_ylabel("food eaten")
        ax.set_title(f"{t['trail']}: each run's final front")
        ax.legend(loc="lower right", fontsize=8)
    made.append(save_png(fig, out / "pareto-fronts.png").name)
    fig, ax = plt.subplots(figsize=(5.5, 3.6))
    for t in result["trails"]:
        ax.plot(t["hypervolume"]["generation"], t["hypervolume"]["median"], label=t["trail"])
    ax.set_xlabel("generation")
    ax.set_ylabel("hypervolume (median over runs)")
    ax.legend()
    made.append(save_png(fig, out / "pareto-hypervolume.png").name)
    return made


RECIPE = Recipe(name="memory-pareto", prefix="mempareto", title="memory study, Pareto",
              presets=Presets(full=FULL, quick=QUICK), plan=plan, analyse=analyse, files=files,
              lines=_lines, record=_record)
"""`evorobo study memory --pareto` on the study driver."""
