"""The Jefferson study's analysis: the store's experiment -> a JSON result (fitness per
generation, seconds per generation, the first perfect ant minimised and shrunk on the trail),
its markdown summary and its figure."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np


def stored_config(db: Path, name: str) -> dict:
    """The resolved config the experiment `name` was run with, from the store."""
    from evorobo.errors import UserError
    from evorobo.runs.store import Store

    if not Path(db).exists():
        raise UserError(f"--db: {db} does not exist")
    with Store(db, readonly=True) as store:
        try:
            exp_id = store.experiment_id(name)
        except UserError:
            raise UserError(f"--analyse: no experiment {name!r} in {db}") from None
        return store.experiment_config(exp_id)


def analyse(db: Path, config: dict) -> dict:
    """The result of the experiment of `config` in the store `db` (all its runs finished)."""
    from evorobo.runs.store import Store
    from evorobo.tasks.ant.trails import load_trail

    name = config["experiment"]["name"]
    with Store(db, readonly=True) as store:
        runs = store.runs(name)
        gens = store.generations(name)
        elites = store.elites(name)
        segs = store.segments(name)
    trail = load_trail(config["task"]["trail"])
    steps = int(config["task"]["steps"])
    states = int(config["genome"]["states"])
    out_runs = []
    for _, r in runs.iterrows():
        idx = int(r["index"])
        g = gens[gens["run"] == idx]
        first = r["first_success_generation"]
        first = None if first is None or first != first else int(first)
        perfect = None
        if first is not None:
            e = elites[(elites["run"] == idx) & (elites["kind"] == "best")
                       & (elites["generation"] == first)]
            if len(e):
                perfect = perfect_ant(e.iloc[0]["genome"], states, trail, steps)
                perfect["generation"] = first
        s = segs[segs["run"] == idx]
        out_runs.append({
            "index": idx, "seed": int(r["seed"]), "generations_run": int(r["generations_run"]),
            "evaluations": int(r["evaluations"]), "best": float(r["best_fitness"]),
            "first_perfect": perfect, "seconds": float(r["seconds"]),
            "cpu_seconds": float(r["cpu_seconds"]),
            "generation_seconds_median": _per_generation(s, "seconds"),
            "generation_cpu_seconds_median": _per_generation(s, "cpu_seconds"),
            "generations": [{"generation": int(x.generation), "max": float(x.best),
                             "mean": float(x.mean), "success": bool(x.success),
                             "evaluations": int(x.evaluations)} for x in g.itertuples()],
        })
    from evorobo.tasks.ant.bits import genome_bits

    ev = config["evolution"]
    return {"experiment": name, "config": config, "trail": trail.name, "steps": steps,
            "food": int(trail.food), "states": states, "bits": genome_bits(states),
            "population": int(ev["population"]), "seed": int(config["experiment"]["seed"]),
            "runs": out_runs,
            "successes": sum(r["first_perfect"] is not None for r in out_runs),
            "summary": summary(out_runs, int(ev["generations"]))}


def summary(runs: list[dict], limit: int, level: float = 0.95) -> dict:
    """Over the finished runs: the share that found a perfect ant within `limit` generations
    with its Clopper-Pearson interval, and the generation of the first perfect ant over the
    runs that found one (so conditional on finding one within the limit): its median with the
    order-statistics interval (and the coverage that interval has exactly) and its mean with a
    Student-t interval."""
    from evorobo.stats.intervals import mean_t, median_order
    from evorobo.stats.rates import clopper_pearson

    done = [r for r in runs if r["first_perfect"] is not None or r["generations_run"] >= limit]
    gens = [r["first_perfect"]["generation"] for r in done if r["first_perfect"] is not None]
    n, k = len(done), len(gens)
    med, lo, hi, cover = median_order(gens, level)
    mean, mlo, mhi = mean_t(gens, level)
    return {"runs": n, "perfect": k, "limit": limit, "level": level,
            "share": k / n if n else None,
            "share_ci": list(clopper_pearson(k, n, level)) if n else None,
            "first_generations": sorted(gens), "median": med, "median_ci": [lo, hi],
            "median_ci_coverage": cover, "mean": mean, "mean_ci": [mlo, mhi]}


def summary_line(s: dict) -> str:
    """The summary (`summary`) as one sentence."""
    if not s["runs"]:
        return "No finished run yet."
    lo, hi = s["share_ci"]
    head = (f"{s['perfect']} of {s['runs']} runs found a perfect ant within {s['limit']:,} "
            f"generations: {s['share']:.2f} [{lo:.2f}, {hi:.2f}] (95 % Clopper-Pearson).")
    if not s["perfect"]:
        return head
    return (f"{head} First perfect ant, over the {s['perfect']} runs that found one: median "
            f"generation {s['median']:.0f} [{s['median_ci'][0]:.0f}, {s['median_ci'][1]:.0f}] "
            f"(order statistics, exact coverage {100 * s['median_ci_coverage']:.1f} %), mean "
            f"{s['mean']:.0f}" + ("" if s["perfect"] < 2 else
                                  f" [{s['mean_ci'][0]:.0f}, {s['mean_ci'][1]:.0f}] (t)") + ".")


def _per_generation(segs, col: str) -> float | None:
    """Median seconds a generation over the segments (Numba compilation excluded by the
    runner), the first segment left out when there are others (it holds generation 0)."""
    rows = [(float(x[col]), int(x.last_generation) - int(x.first_generation) + 1)
            for _, x in segs.iterrows()]
    if len(rows) > 1:
        rows = rows[1:]
    per = [t / n for t, n in rows if n > 0]
    return float(np.median(per)) if per else None


def perfect_ant(genome: str, states: int, trail, steps: int) -> dict:
    """A perfect ant's genome: its machine, minimised, visited on the trail and shrunk."""
    from evorobo.genomes.fsm_space import minimise
    from evorobo.tasks.ant.bits import ACTIONS, from_text

    if isinstance(genome, str) and genome.startswith('"'):
        genome = json.loads(genome)
    action, nxt, start = from_text(genome, states)
    m = minimise(action, nxt, start)
    food, used, seen, _ = _run(action, nxt, start, trail, steps)
    shrunk = shrink_on_trail(action, nxt, start, trail, steps)

    def names(a):
        return [[ACTIONS[int(v)] for v in row] for row in np.asarray(a).tolist()]

    return {"steps_used": int(used), "food": int(food), "states": states,
            "reachable_states": m.reachable, "minimal_states": m.states,
            "visited_states": len(seen), "trail_states": shrunk["states"], "genome": genome,
            "machine": {"start": start, "action": names(action), "next": nxt.tolist()},
            "minimal": {"action": names(m.action), "next": m.next.tolist()},
            "trail_machine": {"start": shrunk["start"], "next": shrunk["next"],
                              "action": names(shrunk["action"])}}


def visited_states(action, nxt, start: int, trail, steps: int) -> int:
    """Distinct states the machine is in during its run on the trail (a plain stepper)."""
    return len(_run(action, nxt, start, trail, steps)[2])


def _run(action, nxt, start: int, trail, steps: int):
    """(food eaten, steps used, states entered, (state, bit) entries used) on the trail, with
    Tracker's actions (0 move, 1 right, 2 left, 3 no-op), stepped by the ant task's `walk`."""
    from evorobo.tasks.ant.trace import TRACKER_CODES, walk

    run = walk(TRACKER_CODES[np.asarray(action)], nxt, start, trail, steps)
    eaten = run["eaten"][-1] if run["eaten"] else 0
    return (eaten, len(run["state"]), {int(start), *run["next"]},
            set(zip(run["state"], run["bit"])))


def shrink_on_trail(action, nxt, start: int, trail, steps: int) -> dict:
    """A smaller machine that is still perfect on this trail: keep the states the run visits,
    then merge pairs of states greedily (state j into i: transitions to j go to i, i keeps its
    used entries and takes j's where its own are unused) as long as the merged machine still
    eats all the food within `steps`, checked by running it. An upper bound on the states a
    perfect ant needs, not a proof of the minimum (that is NP-hard for machines with unused
    entries)."""
    action = np.asarray(action).copy()
    nxt = np.asarray(nxt).copy()
    total = int(trail.grid.sum())

    def restrict(action, nxt, start):
        _, _, seen, entries = _run(action, nxt, start, trail, steps)
        keep = sorted(seen | {start})
        idx = {s: k for k, s in enumerate(keep)}
        a = action[keep].copy()
        n = np.array([[idx.get(int(t), 0) for t in row] for row in nxt[keep]])
        ent = {(idx[s], b) for s, b in entries}
        return a, n, idx[start], ent

    a, n, st, ent = restrict(action, nxt, start)
    first = len(a)
    merged = True
    while merged:
        merged = False
        k = len(a)
        for i in range(k):
            for j in range(i + 1, k):
                a2, n2 = a.copy(), n.copy()
                for b in range(a.shape[1]):
                    if (i, b) not in ent and (j, b) in ent:
                        a2[i, b], n2[i, b] = a[j, b], n[j, b]
                n2[n2 == j] = i
                n2[n2 > j] -= 1
                a2, n2 = np.delete(a2, j, axis=0), np.delete(n2, j, axis=0)
                st2 = i if st == j else (st - 1 if st > j else st)
                food, _, _, _ = _run(a2, n2, st2, trail, steps)
                if food >= total:
                    a, n, st, ent = restrict(a2, n2, st2)
                    merged = True
                    break
            if merged:
                break
    food, used, _, _ = _run(a, n, st, trail, steps)
    return {"visited_states": first, "states": len(a), "start": int(st), "food": int(food),
            "steps_used": int(used), "action": a.tolist(), "next": n.tolist()}


def markdown(res: dict) -> str:
    """The printed summary of a result."""
    ev = res["config"]["evolution"]
    g = res["config"]["genome"]
    rate = g["bit_rate"] if g.get("bit_rate") is not None else 1.0 / res["bits"]
    sel = ev["selection"] + (f" of {ev['tournament_size']}" if ev["selection"] == "tournament"
                             else "")
    lines = [f"Jefferson study ({res['experiment']}): {res['population']:,} FSM ants of "
             f"{res['states']} states ({res['bits']} bits), {res['trail']}, {res['steps']} "
             f"steps; selection {sel}, elitism {ev['elitism']}, crossover {ev['crossover']}, "
             f"mutation {rate:.5f} per bit; seed {res['seed']}, {len(res['runs'])} run(s).", ""]
    limit = int(ev["generations"])
    for r in res["runs"]:
        fp = r["first_perfect"]
        head = f"Run {r['index']}: "
        if fp is None and r["generations_run"] < limit:  # stopped or not started yet
            lines.append(f"{head}not finished ({r['generations_run']} of {limit:,} generations "
                         "stored; left out of the summary).")
        elif fp is None:
            lines.append(f"{head}no perfect ant in {r['generations_run']} generations (best "
                         f"{r['best']:.0f} of {res['food']}).")
        else:
            lines.append(f"{head}first perfect ant in generation {fp['generation']} "
                         f"({fp['steps_used']} steps). Its {fp['states']} states: "
                         f"{fp['reachable_states']} reachable, {fp['minimal_states']} after "
                         f"merging equivalent states, {fp['visited_states']} visited on the "
                         f"trail; merged greedily while it stays perfect on the trail: "
                         f"{fp['trail_states']} states.")
        sec = r["generation_seconds_median"]
        if sec is not None:
            lines.append(f"  One generation (select, vary, evaluate, store): median {sec:.3f} s "
                         f"wall, {r['generation_cpu_seconds_median']:.3f} s CPU of all threads "
                         f"(per segment, Numba compilation excluded); {r['seconds']:.1f} s "
                         "computing in all.")
    if "summary" in res:
        lines += ["", summary_line(res["summary"])]
    return "\n".join(lines) + "\n"


def figure(res: dict, path) -> str:
    """The fitness curves (best and mean food of every run), saved to `path` (a file name or an
    open binary file)."""
    from evorobo.stats import plots

    fig, ax = plots.figure(1, 1, figsize=(6, 3.5))
    one = len(res["runs"]) == 1
    for k, r in enumerate(res["runs"]):
        g = [x["generation"] for x in r["generations"]]
        fp = r["first_perfect"]
        found = "no perfect ant" if fp is None else f"perfect at {fp['generation']}"
        color = "C0" if one else f"C{k % 10}"
        ax.plot(g, [x["max"] for x in r["generations"]], color=color,
                label="best" if one else f"run {r['index']}: best ({found})")
        ax.plot(g, [x["mean"] for x in r["generations"]], color="C1" if one else color,
                lw=1 if one else 0.8, ls="-" if one else ":",
                label="mean" if one else None)
        if fp is not None:
            ax.axvline(fp["generation"], color="C3" if one else color, ls="--", lw=1,
                       label=f"first perfect ant (generation {fp['generation']})" if one
                       else None)
    if not one:
        ax.plot([], [], color="grey", ls=":", lw=0.8, label="mean (dotted)")
    ax.axhline(res["food"], color="grey", ls=":", lw=1)
    ax.set(xlabel="generation", ylabel=f"food eaten in {res['steps']} steps",
           title=f"{res['population']:,} FSM ants, {res['trail']}")
    ax.legend(fontsize=8)
    if not isinstance(path, str | Path):
        import matplotlib.pyplot as plt

        fig.savefig(path, format="png", dpi=110, bbox_inches="tight")
        plt.close(fig)
        return str(getattr(path, "name", ""))
    return str(plots.save(fig, path))
