"""`evorobo bench parallel`: one run's generations scored on 1 and on 2 evaluation workers.

Side by side in one command, alternating, `--repeats` times each (medians reported):

- a modular-robot run: the modular study's plane set-up (Messy GA, population 60, 10 s episodes
  in MuJoCo) for `--generations` generations, with the episode cache off (every genome
  simulated: the expensive evaluation the engine is for), and the same with the study's cache
  on (its later generations then mostly repeat bodies already simulated, so they cost little
  and the helpers' start weighs more);
- a pursuit run: the symmetry study's case A (population 300, 2 trials of 20-90 s), and the
  same at smaller and larger populations (`--populations`), to find the break-even population
  where two evaluation workers start to pay (a pursuit generation takes milliseconds to tenths
  of a second, and Numba already spreads one process's kernel over the cores).

Each timing is a whole `run_experiment` into a fresh database, as `evorobo run --eval-workers N`
does it (one checkpoint a generation): `wall_s` is what the user waits for (helper processes
started included), `compute_s` the run's stored compute seconds (Numba compilation apart),
`generation_s` the median stored seconds of a generation after the first (the steady state of a
long run: the helpers are started and warm). The results of every pair are
checked equal (the same records for any number of workers). The machine's load (1-minute load
average) is reported before and after: the figures are only meaningful on a quiet machine.
"""

from __future__ import annotations

import json
import os
import statistics
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

TARGET_MODULAR = 1.8  # speed-up on 2 evaluation workers (2 cores)


def _timed_run(raw: dict, eval_workers: int, threads: int | None) -> dict:
    """One run into a fresh database: wall and compute seconds, and its records."""
    from evorobo.runs.batch import run_experiment
    from evorobo.runs.store import Store
    from evorobo.tasks import resolve
    from evorobo.tasks.resolve import resolve_config

    raw = json.loads(json.dumps(raw))
    raw["experiment"]["eval_workers"] = eval_workers
    resolve._PROBLEMS.clear()  # a fresh task (its episode cache too), as a new command has
    config = resolve_config(raw)
    import numba

    before = numba.get_num_threads()
    if threads is not None:
        numba.set_num_threads(min(threads, before))
    try:
        with tempfile.TemporaryDirectory() as tmp:
            db = Path(tmp) / "b.db"
            t0 = time.perf_counter()
            run_experiment(config, db, quiet=True, segment_generations=1)
            wall = time.perf_counter() - t0
            with Store(db, readonly=True) as s:
                runs = s.runs()
                segs = s.segments()
                gens = s.generations()[["generation", "best", "mean", "worst", "evaluations"]]
    finally:
        numba.set_num_threads(before)
    later = segs.sort_values("first_generation")["seconds"].tolist()[1:]
    return {"wall_s": wall, "compute_s": float(runs["seconds"].sum()),
            "cpu_s": float(runs["cpu_seconds"].sum()),
            "generation_s": statistics.median(later) if later else float("nan"),
            "records": gens.to_dict("list")}


def _pair(raw: dict, repeats: int, variants: dict, progress=None) -> dict:
    """Median wall and compute seconds of each variant ({label: (eval_workers, threads)})."""
    got: dict[str, list] = {k: [] for k in variants}
    reference = None
    for _ in range(repeats):
        for label, (n, threads) in variants.items():
            r = _timed_run(raw, n, threads)
            if reference is None:
                reference = r["records"]
            elif r["records"] != reference:
                raise AssertionError(f"{label}: other results than the first run (a bug)")
            got[label].append(r)
            if progress is not None:
                progress()
    out = {}
    for label, rs in got.items():
        out[label] = {k: round(statistics.median(r[k] for r in rs), 4)
                      for k in ("wall_s", "compute_s", "cpu_s", "generation_s")}
        out[label]["walls"] = [round(r["wall_s"], 3) for r in rs]
    return out


def bench_parallel(generations: int = 20, repeats: int = 2, pursuit_generations: int = 5,
                   populations: tuple[int, ...] = (50, 100, 300, 1000, 3000), seed: int = 2026,
                   quiet: bool = False, *, modular_config: Callable[..., dict],
                   pursuit_config: Callable[[int, int, int], dict]) -> dict:
    """`evorobo bench parallel`: one modular run and pursuit runs of several populations on 1 and 2
    evaluation workers, side by side; seconds, speed-ups and the break-even population.
    `modular_config(generations, seed, cache=False)` and `pursuit_config(generations,
    population, seed)` give the raw configs timed: the studies' set-ups, handed over by the
    command the book registers (`evorobo bench parallel`; this floor imports no study)."""
    from rich.console import Console
    from rich.progress import Progress

    load0 = os.getloadavg()[0]
    pursuit_variants = {"1 worker": (1, None), "1 worker, 1 thread": (1, 1),
                        "2 workers": (2, None)}
    total = repeats * (4 + len(pursuit_variants) * len(populations))
    with Progress(disable=quiet, transient=True, console=Console(stderr=True)) as bar:
        task = bar.add_task("bench parallel", total=total)

        def step():
            bar.advance(task)

        both = {"1 worker": (1, None), "2 workers": (2, None)}
        modular = _pair(modular_config(generations, seed), repeats, both, step)
        cached = _pair(modular_config(generations, seed, cache=True), repeats, both, step)
        pursuit = {p: _pair(pursuit_config(pursuit_generations, p, seed), repeats,
                            pursuit_variants, step) for p in populations}
    load1 = os.getloadavg()[0]

    def speedup(d, a="1 worker", b="2 workers", key="wall_s"):
        return round(d[a][key] / d[b][key], 3) if d[b][key] > 0 else None

    rows = []
    for p, d in pursuit.items():
        one = min(d["1 worker"]["generation_s"], d["1 worker, 1 thread"]["generation_s"])
        two = d["2 workers"]["generation_s"]
        rows.append({"population": p,
                     **{f"{k} generation_s": v["generation_s"] for k, v in d.items()},
                     **{f"{k} wall_s": v["wall_s"] for k, v in d.items()},
                     "speedup_generation": speedup(d, key="generation_s"),
                     "speedup_wall": speedup(d),
                     "speedup_generation_vs_1_thread": speedup(d, "1 worker, 1 thread",
                                                               key="generation_s"),
                     # against the faster of the two one-process variants
                     "speedup_generation_vs_best": round(one / two, 3) if two > 0 else None})
    # the smallest population from which two workers beat one process at every larger one
    pays = []
    for r in reversed(rows):
        if (r["speedup_generation_vs_best"] or 0) <= 1.0:
            break
        pays.append(r["population"])
    out = {
        "modular": {"config": "modular study, plane: Messy GA, population 60, 10 s episodes, "
                              f"{generations} generations, 1 run, episode cache off (every "
                              "genome simulated)",
                    **modular, "speedup_wall": speedup(modular),
                    "speedup_compute": speedup(modular, key="compute_s"),
                    "speedup_generation": speedup(modular, key="generation_s"),
                    "target_speedup": TARGET_MODULAR,
                    "meets_target": bool((speedup(modular) or 0) >= TARGET_MODULAR)},
        "modular_cached": {"config": "the same with the study's episode cache on (later "
                                     "generations mostly repeat bodies already simulated)",
                           **cached, "speedup_wall": speedup(cached),
                           "speedup_generation": speedup(cached, key="generation_s")},
        "pursuit": {"config": "symmetry study, case A, no G-P noise: 2 trials of 20-90 s, "
                              f"{pursuit_generations} generations, 1 run, population varied",
                    "rows": rows,
                    # the smallest population from which two workers score generations
                    # faster than one process (the faster of its Numba threads on every core
                    # or one thread); None: not within the populations measured
                    "break_even_population": min(pays) if pays else None,
                    "note": "1 worker: the runner's process, its Numba kernels on all cores; "
                            "1 worker, 1 thread: the same on one core; 2 workers: two helper "
                            "processes of one thread each"},
        "repeats": repeats, "cores": os.cpu_count(),
        "load_before": round(load0, 2), "load_after": round(load1, 2),
        "timing": "medians of the repeats, alternating the variants; wall_s: the whole run as "
                  "`evorobo run` does it (helpers started included); compute_s: its stored "
                  "compute seconds (Numba compilation apart); generation_s: the median "
                  "generation after the first; results checked equal",
    }
    return out
