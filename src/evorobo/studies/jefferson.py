"""Jefferson et al. (1991) at their own scale: 65,536 bit-string FSM ants (32 states, Genesys's
453-bit encoding) on the John Muir trail, fitness the food eaten in 200 time steps.

`evorobo study jefferson` runs one GA run until the first perfect ant (or the generation limit),
times every generation (evaluate, select, vary), and minimises the perfect ant (unreachable
states removed, equivalent states merged) to say how many states it needs. What of the setup
comes from the public record and what is ours: docs/memory-study.md.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from dataclasses import asdict, replace
from pathlib import Path

from evorobo.options import dumps

HELP = "Jefferson et al.'s Tracker: 65,536 FSM ants on John Muir, to the first perfect ant"

DEFAULT_OUT = Path("results") / "jefferson"


def _params():
    from evorobo.tasks.ant.jefferson import GAParams

    # Ours where the record is silent (selection, elitism, rates): docs/memory-study.md.
    full = GAParams(population=65_536, states=32, generations=1000, selection="tournament",
                    tournament_size=3, crossover=1.0, mutation=None, elitism=1)
    quick = replace(full, population=1024, generations=15)
    return full, quick


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--quick", action="store_true",
                   help="a small version (1,024 ants, 15 generations)")
    p.add_argument("--population", type=int, default=None, help="ants (default 65,536)")
    p.add_argument("--states", type=int, default=None, help="FSM states (default 32)")
    p.add_argument("--generations", type=int, default=None,
                   help="generation limit, the initial one included (default 1,000)")
    p.add_argument("--trail", default="johnmuir", help="trail name or file (default johnmuir)")
    p.add_argument("--steps", type=int, default=200, help="time steps per ant (default 200)")
    from evorobo import options

    options.add_seed(p, 1991, "1991")
    p.add_argument("--selection", choices=("tournament", "proportional"), default=None)
    p.add_argument("--tournament-size", type=int, default=None)
    p.add_argument("--elitism", type=int, default=None)
    p.add_argument("--mutation", type=float, default=None,
                   help="per-bit flip probability (default 1 / genome bits)")
    p.add_argument("--crossover", type=float, default=None,
                   help="probability of one-point crossover per pair (default 1)")
    p.add_argument("--no-stop", action="store_true",
                   help="run every generation, not only to the first perfect ant")
    p.add_argument("--out", type=Path, default=None,
                   help=f"folder for jefferson.json and the figure (default {DEFAULT_OUT})")
    options.add_quiet(p)


def memory_available() -> int | None:
    """Bytes the system can still hand out (`evorobo.runs.memory.available`)."""
    from evorobo.runs.memory import available

    return available()


def _size(b: float) -> str:
    from evorobo.runs.memory import size_text

    return size_text(b)


def check(params, trail_name: str, steps: int):
    """Validate the parameters (UserError, one line); returns the trail."""
    from evorobo.errors import UserError
    from evorobo.tasks.ant.jefferson import bytes_per_individual
    from evorobo.tasks.ant.trails import load_trail

    if params.states < 1:
        raise UserError(f"--states: an FSM needs at least 1 state, got {params.states}")
    if params.states > 1 << 16:
        raise UserError(f"--states: at most 65,536, got {params.states}")
    if params.population < 2:
        raise UserError(f"--population: a GA needs at least 2 ants, got {params.population}")
    if params.generations < 1:
        raise UserError(f"--generations: must be at least 1, got {params.generations}")
    if steps < 1:
        raise UserError(f"--steps: the step limit must be at least 1, got {steps}")
    if params.selection == "tournament" and params.tournament_size < 1:
        raise UserError(f"--tournament-size: must be at least 1, got {params.tournament_size}")
    if not 0 <= params.elitism < params.population:
        raise UserError(f"--elitism: must be in 0..{params.population - 1}, "
                        f"got {params.elitism}")
    if params.mutation is not None and not 0 <= params.mutation <= 1:
        raise UserError(f"--mutation: must be in [0, 1], got {params.mutation}")
    if not 0 <= params.crossover <= 1:
        raise UserError(f"--crossover: must be in [0, 1], got {params.crossover}")
    need = params.population * bytes_per_individual(params.states)
    have = memory_available()
    if have is not None and need > 0.8 * have:
        raise UserError(f"--population: {params.population:,} ants of {params.states} states "
                        f"need about {_size(need)}, more than this machine has free "
                        f"({_size(have)} available)")
    return load_trail(trail_name)


def run(args: argparse.Namespace) -> int:
    full, quick = _params()
    p = quick if args.quick else full
    over = {k: getattr(args, k) for k in ("population", "states", "generations", "selection",
                                          "tournament_size", "elitism", "mutation", "crossover")
            if getattr(args, k) is not None}
    p = replace(p, **over, stop_at_success=not args.no_stop)
    trail = check(p, args.trail, args.steps)
    out = args.out or (DEFAULT_OUT.with_name("jefferson-quick") if args.quick else DEFAULT_OUT)
    from evorobo.options import check_seed

    check_seed(args.seed)
    res = run_ga(p, trail, args.steps, args.seed, quiet=args.quiet)
    res["command_args"] = {k: (str(v) if isinstance(v, Path) else v)
                           for k, v in vars(args).items() if k != "func"}
    from evorobo.files import ensure_dir, write_outputs

    ensure_dir(out)
    fig_path = out / "jefferson_fitness.png"
    res["figure"] = str(fig_path)
    text = markdown(res)  # everything is made before anything is written
    data = dumps(res, indent=1)
    # the three files together: a full disk or a bad path leaves none of them behind
    write_outputs([(out / "jefferson.json", lambda f: f.write(data), False),
                   (fig_path, lambda f: figure(res, f), True),
                   (out / "jefferson.md", lambda f: f.write(text), False)])
    print(text)
    print(f"jefferson.json, jefferson.md and the figure in {out}")
    return 0


def run_ga(p, trail, steps: int, seed: int, quiet: bool = False) -> dict:
    import numba
    import numpy as np

    from evorobo.genomes.fsm_space import minimise
    from evorobo.tasks.ant.jefferson import ACTIONS, GA, unpack

    t_start = time.perf_counter()
    ga = GA(p, trail, steps, seed)
    gens = []
    perfect = None
    food = None
    for g in range(p.generations):
        t0, c0 = time.perf_counter(), time.process_time()
        food, used = ga.evaluate()
        t1, c1 = time.perf_counter(), time.process_time()
        best = int(np.argmax(food))
        rec = {"generation": g, "max": int(food[best]), "mean": float(food.mean()),
               "perfect": int(np.count_nonzero(food >= trail.food)),
               "evaluate_s": round(t1 - t0, 5)}
        if perfect is None and food[best] >= trail.food:
            # the first perfect ant of this generation, fewest steps first
            ok = np.flatnonzero(food >= trail.food)
            i = int(ok[np.argmin(used[ok])])  # argmin: the first of the fewest
            row = ga.genome(i)
            action, nxt, start = unpack(row, p.states)
            m = minimise(action, nxt, start)
            perfect = {"generation": g, "index": i, "steps_used": int(used[i]),
                       "states": p.states, "reachable_states": m.reachable,
                       "minimal_states": m.states,
                       "visited_states": visited_states(action, nxt, start, trail, steps),
                       "genome": "".join(map(str, row.tolist())),
                       "machine": {"start": start, "action": [[ACTIONS[a] for a in row]
                                                              for row in action.tolist()],
                                   "next": nxt.tolist()},
                       "minimal": {"action": [[ACTIONS[a] for a in row]
                                              for row in m.action.tolist()],
                                   "next": m.next.tolist()}}
            shrunk = shrink_on_trail(action, nxt, start, trail, steps)
            perfect["trail_states"] = shrunk["states"]
            perfect["trail_machine"] = {
                "start": shrunk["start"], "next": shrunk["next"],
                "action": [[ACTIONS[a] for a in row] for row in shrunk["action"]]}
        last = g == p.generations - 1 or (p.stop_at_success and perfect is not None)
        if not last:
            t2, c2 = time.perf_counter(), time.process_time()
            ga.vary(food)
            rec["select_vary_s"] = round(time.perf_counter() - t2, 5)
            rec["generation_s"] = round(rec["evaluate_s"] + rec["select_vary_s"], 5)
            # CPU time of all threads: what the generation costs, whatever else is running
            rec["generation_cpu_s"] = round(time.process_time() - c2 + c1 - c0, 5)
        gens.append(rec)
        if not quiet and (g % 10 == 0 or last):
            print(f"generation {g}: best {rec['max']}, mean {rec['mean']:.1f}, "
                  f"{rec.get('generation_s', rec['evaluate_s']):.3f} s", flush=True,
                  file=sys.stderr)  # progress: stderr, the result goes to stdout
        if last:
            break
    full = [r["generation_s"] for r in gens if "generation_s" in r]
    cpu = [r["generation_cpu_s"] for r in gens if "generation_cpu_s" in r][1:]
    steady = full[1:] if len(full) > 1 else full  # generation 0 includes compilation
    return {
        "params": asdict(p) | {"bits": p.bits, "mutation_rate": p.mutation_rate},
        "trail": trail.name, "steps": steps, "food": trail.food, "seed": seed,
        "threads": numba.get_num_threads(), "cores": os.cpu_count(),
        "load_average": list(os.getloadavg()),
        "generations_run": len(gens), "first_perfect": perfect,
        "best": max(r["max"] for r in gens),
        "generation_seconds_median": float(np.median(steady)) if steady else None,
        "generation_seconds_p90": float(np.quantile(steady, 0.9)) if steady else None,
        "generation_cpu_seconds_median": float(np.median(cpu)) if cpu else None,
        "evaluate_seconds_median": float(np.median([r["evaluate_s"] for r in gens[1:]]))
        if len(gens) > 1 else None,
        "wall_seconds": round(time.perf_counter() - t_start, 2),
        "generations": gens,
    }


def visited_states(action, nxt, start: int, trail, steps: int) -> int:
    """Distinct states the machine is in during its run on the trail (a plain stepper)."""
    return len(_run(action, nxt, start, trail, steps)[2])


def _run(action, nxt, start: int, trail, steps: int):
    """(food eaten, steps used, states entered, (state, bit) entries used) on the trail."""
    grid = trail.grid.astype(bool).copy()
    h, w = grid.shape
    dr, dc = (0, 1, 0, -1), (1, 0, -1, 0)
    r = c = d = eaten = used = 0
    s = int(start)
    seen = {s}
    entries = set()
    total = int(grid.sum())
    for _ in range(steps):
        if eaten >= total:
            break
        used += 1
        ar, ac = (r + dr[d]) % h, (c + dc[d]) % w
        bit = int(grid[ar, ac])
        entries.add((s, bit))
        a = int(action[s, bit])
        s = int(nxt[s, bit])
        seen.add(s)
        if a == 0:
            r, c = ar, ac
            if grid[r, c]:
                grid[r, c] = False
                eaten += 1
        elif a == 1:
            d = (d + 1) % 4  # right
        elif a == 2:
            d = (d + 3) % 4  # left
    return eaten, used, seen, entries


def shrink_on_trail(action, nxt, start: int, trail, steps: int) -> dict:
    """A smaller machine that is still perfect on this trail: keep the states the run visits,
    then merge pairs of states greedily (state j into i: transitions to j go to i, i keeps its
    used entries and takes j's where its own are unused) as long as the merged machine still
    eats all the food within `steps`, checked by running it. An upper bound on the states a
    perfect ant needs, not a proof of the minimum (that is NP-hard for machines with unused
    entries)."""
    import numpy as np

    action = np.asarray(action).copy()
    nxt = np.asarray(nxt).copy()
    total = int(trail.grid.sum())

    def restrict(action, nxt, start):
        food, used, seen, entries = _run(action, nxt, start, trail, steps)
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
                food, used, _, _ = _run(a2, n2, st2, trail, steps)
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
    p = res["params"]
    lines = [f"Jefferson study: {p['population']:,} FSM ants of {p['states']} states "
             f"({p['bits']} bits), {res['trail']}, {res['steps']} steps; selection "
             f"{p['selection']}" + (f" of {p['tournament_size']}" if p["selection"] ==
                                    "tournament" else "")
             + f", elitism {p['elitism']}, crossover {p['crossover']}, mutation "
             f"{p['mutation_rate']:.5f} per bit; seed {res['seed']}.", ""]
    fp = res["first_perfect"]
    if fp is None:
        lines.append(f"No perfect ant in {res['generations_run']} generations (best "
                     f"{res['best']} of {res['food']}).")
    else:
        lines.append(f"First perfect ant: generation {fp['generation']} ({fp['steps_used']} "
                     f"steps). Its {fp['states']} states: {fp['reachable_states']} reachable, "
                     f"{fp['minimal_states']} after merging equivalent states, "
                     f"{fp['visited_states']} visited on the trail; merged greedily while "
                     f"it stays perfect on the trail: {fp['trail_states']} states.")
    def sec(key):  # a timing a short run may not have (too few generations to measure it)
        v = res.get(key)
        return "n/a" if v is None else f"{v:.3f} s"

    if res["generation_seconds_median"] is not None:
        lines.append(f"One generation (evaluate, select, vary): median "
                     f"{sec('generation_seconds_median')}, 90th percentile "
                     f"{sec('generation_seconds_p90')} (evaluation alone "
                     f"{sec('evaluate_seconds_median')}; CPU time of all threads "
                     f"{sec('generation_cpu_seconds_median')}) on {res['threads']} threads, "
                     f"load average {res['load_average'][0]:.1f}; {res['wall_seconds']:.1f} s "
                     "wall in all, compilation included.")
    return "\n".join(lines) + "\n"


def figure(res: dict, path) -> str:
    """The fitness curves, saved to `path` (a file name or an open binary file)."""
    from evorobo.stats import plots

    fig, ax = plots.figure(1, 1, figsize=(6, 3.5))
    g = [r["generation"] for r in res["generations"]]
    ax.plot(g, [r["max"] for r in res["generations"]], label="best")
    ax.plot(g, [r["mean"] for r in res["generations"]], label="mean")
    ax.axhline(res["food"], color="grey", ls=":", lw=1)
    fp = res["first_perfect"]
    if fp is not None:
        ax.axvline(fp["generation"], color="C3", ls="--", lw=1,
                   label=f"first perfect ant (generation {fp['generation']})")
    ax.set(xlabel="generation", ylabel=f"food eaten in {res['steps']} steps",
           title=f"{res['params']['population']:,} FSM ants, {res['trail']}")
    ax.legend(fontsize=8)
    if not isinstance(path, str | Path):
        import matplotlib.pyplot as plt

        fig.savefig(path, format="png", dpi=110, bbox_inches="tight")
        plt.close(fig)
        return str(getattr(path, "name", ""))
    return str(plots.save(fig, path))
