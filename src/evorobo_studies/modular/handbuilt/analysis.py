"""`evorobo study modular --hand-built`: the chapter's robots built by hand, their controllers
optimised by CMA-ES with the body fixed, so that the study can tell *the model* (does it reward
the chapter's robot at all?) from *the search* (did evolution fail to find it?).

Each hand-built body (`evorobo.tasks.modular.handbuilt`) is scored in its task's full set-up
(`evorobo_studies.modular.FULL`, with `--set` overrides): CMA-ES (pycma, `cma`) searches the
controller, x in [0, 1]^(3 hinges + 1): every hinge's amplitude, phase and offset and the shared
frequency, with the Messy GA's meanings (so on the plane it is the very controller space the
Messy GA searches; on the stairs a superset of GP's, whose hinges all share amplitude 0.7 and
1 Hz and have quarter-turn phases). Bounds [0, 1] through pycma's `bounds` option; the start
x0 is drawn uniformly from the job's seed, sigma0 = 0.3, the population pycma's default
(4 + 3 ln n). A run stops after `budget` evaluations (rounded up to whole generations); when
pycma's own stopping rules fire first it restarts from a fresh x0 (the count is kept), so every
run uses its whole budget. Episodes are deterministic, so the best score seen is the robot's
fitness; each run's best robot is kept as a complete Messy GA genome that the task decodes to
the same robot.

Jobs (one body, one seed) are independent and seeded by (seed, body name), so results do not
depend on `--workers`. Each finished job is written to `OUT/runs/NAME-runK.json`
and a rerun with the same settings reuses it (an interrupted command loses at most the jobs in
progress).
"""

from __future__ import annotations

import json
import math
import sys
import time
import zlib
from pathlib import Path

import numpy as np

from evorobo.runs.executors import run_each

STORED = Path(__file__).parent / "data" / "modular_handbuilt.json"
BUDGET = 3600  # the study's evaluations per evolutionary run (population 60 x 60 generations)
RUNS = 3  # CMA-ES runs (seeds) per body
SIGMA0 = 0.3


def require_cma():
    """pycma's `cma` module; a one-line error naming the extra when it is not installed."""
    try:
        import cma
    except ImportError:
        from evorobo.errors import UserError

        raise UserError("--hand-built needs pycma (CMA-ES): pip install 'evorobo[cmaes]'") \
            from None
    return cma


def task_section(arena: str, sets: list[str]) -> dict:
    """The `[task]` section the hand-built robots are scored in: the study's full set-up with
    the `--set task.KEY=VALUE` overrides (resolved: every key)."""
    from evorobo.tasks.resolve import resolve_config
    from evorobo_studies.modular.presets import SEED, raw_config, variant

    cfg = resolve_config(variant(raw_config(arena, False, 1, SEED), sets))
    return {k: v for k, v in cfg["task"].items() if k != "kind"}


def job_of(name: str, arena: str, task: dict, budget: int, seed: int, run: int,
           sigma0: float = SIGMA0) -> dict:
    """One CMA-ES run of a hand-built body as a JSON-ready job (its file name and resume key)."""
    return {"body": name, "arena": arena, "task": task, "budget": int(budget),
            "seed": int(seed), "run": int(run), "sigma0": float(sigma0)}


def _job_rng(job: dict) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence(
        [job["seed"], job["run"], zlib.crc32(job["body"].encode()), 0x636D61]))


def optimise(job: dict, progress: bool = False) -> dict:
    """One CMA-ES run of one hand-built body's controller (see the module docstring)."""
    cma = require_cma()
    from evorobo.tasks.modular import handbuilt as hb
    from evorobo.tasks.modular.robust import runner
    from evorobo.tasks.modular.task import TaskConfig

    task = TaskConfig(**job["task"])
    spec, episode = task.spec, task.episode
    run_episode = runner(task.robust_set)  # the robust fitness when `[task] robust` is on
    (entry,) = hb.by_name([job["body"]])
    ctl = hb.Controlled(entry.body(), task.max_modules, task.offset_range,
                        (task.freq_min, task.freq_max))
    rng = _job_rng(job)
    t_wall, t_cpu = time.perf_counter(), time.process_time()
    best_f, best_x, best_worst = -math.inf, None, None
    curve, evals, restarts, unstable = [], 0, 0, 0
    es = None
    while evals < job["budget"]:
        if es is None or es.stop():
            if es is not None:
                restarts += 1
            es = cma.CMAEvolutionStrategy(
                rng.random(ctl.n), job["sigma0"],
                {"bounds": [0.0, 1.0], "seed": int(rng.integers(1, 2**31 - 1)),
                 "verbose": -9})
        xs = es.ask()
        fs = []
        for x in xs:
            out = run_episode(ctl.body(x), spec, episode)
            unstable += int(out.unstable)
            fs.append(out.fitness)
            if out.fitness > best_f:
                best_f, best_x, best_worst = (out.fitness, np.array(x, dtype=np.float64),
                                              out.worst)
        es.tell(xs, [-f for f in fs])
        evals += len(xs)
        curve.append([evals, best_f, float(np.mean(fs))])
        if progress and len(curve) % 50 == 0:
            print(f"  {job['body']} run {job['run']}: {evals} evaluations, best "
                  f"{best_f:.3f}", file=sys.stderr, flush=True)
    return {"job": job, "evaluations": evals, "popsize": int(es.popsize),
            "restarts": restarts, "unstable": unstable, "best_fitness": float(best_f),
            "best_x": best_x.tolist(), "genome": ctl.genome(best_x),
            "body": ctl.body(best_x).to_json(), "curve": curve,
            **({} if best_worst is None else {"best_worst": float(best_worst)}),
            "cpu_seconds": time.process_time() - t_cpu,
            "wall_seconds": time.perf_counter() - t_wall}


def job_path(folder: Path, job: dict) -> Path:
    """Where a finished job's result is kept under `folder` (so an interrupted run resumes)."""
    return Path(folder) / "runs" / f"{job['body']}-run{job['run']}.json"


def load_done(path: Path, job: dict) -> dict | None:
    """A finished job's result when its file holds the same job, else None."""
    try:
        res = json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return None
    return res if res.get("job") == job else None


def _run_one(args: tuple[dict, str, bool]) -> dict:
    job, path, progress = args
    res = optimise(job, progress=progress)
    from evorobo.files import write_output

    write_output(path, lambda f: f.write(json.dumps(res)), key="--out")
    return res


def run_jobs(jobs: list[dict], folder: Path, workers: int = 1, quiet: bool = False) -> list:
    """Every job's result, in job order: finished ones read back, the rest run (in a process
    pool when workers > 1)."""
    results: list = [None] * len(jobs)
    todo = []
    for i, job in enumerate(jobs):
        path = job_path(folder, job)
        done = load_done(path, job)
        if done is not None:
            results[i] = done
        else:
            todo.append((i, (job, str(path), not quiet)))
    say = (lambda *a: None) if quiet else (lambda m: print(m, file=sys.stderr, flush=True))
    say(f"hand-built: {len(jobs)} CMA-ES runs, {len(jobs) - len(todo)} already done, "
        f"{len(todo)} to run on {workers} worker{'s' if workers != 1 else ''}")

    def report(i: int, res: dict) -> None:
        results[i] = res
        say(f"{res['job']['body']} run {res['job']['run']}: best {res['best_fitness']:.3f} "
            f"after {res['evaluations']} evaluations ({res['restarts']} restarts), "
            f"{res['cpu_seconds']:.0f} s CPU")

    run_each(todo, _run_one, workers, report)
    return results


QUICK = {"budget": 96, "runs": 1, "duration": 4.0}


def plan(args) -> tuple[list, dict, list[dict], Path]:
    """(bodies, task sections by arena, jobs, output folder) from the command line, every check
    made before anything runs or is written."""
    from evorobo.errors import UserError
    from evorobo.files import check_output_dir
    from evorobo.options import check_seed, check_workers
    from evorobo.tasks.modular import handbuilt as hb

    check_workers(args.workers)
    check_seed(args.seed)
    if args.gifs < 0:
        raise UserError("--gifs: must be at least 0")
    runs = args.runs if args.runs is not None else (QUICK["runs"] if args.quick else RUNS)
    if runs < 1:
        raise UserError("--runs: must be at least 1")
    budget = args.budget if args.budget is not None else (
        QUICK["budget"] if args.quick else BUDGET)
    if not 1 <= budget <= 10_000_000:
        raise UserError(f"--budget: must be in 1..10000000, got {budget}")
    for o in args.set:
        if not o.strip().startswith("task."):
            raise UserError(f"--set {o}: with --hand-built only task.KEY=VALUE overrides apply")
    tasks = ("plane", "stairs") if args.task == "both" else (args.task,)
    if args.bodies is not None:
        names = [b.strip() for b in args.bodies.split(",") if b.strip()]
        if not names:
            raise UserError(f"--bodies: no body named in {args.bodies!r} (NAME,...)")
        bodies = hb.by_name(names)
        wrong = [b.name for b in bodies if b.task not in tasks]
        if wrong:
            raise UserError(f"--bodies: {', '.join(wrong)} not made for --task {args.task}")
    else:
        bodies = [b for b in hb.load() if b.task in tasks]
    out = args.out or Path("results") / ("modular-handbuilt-quick" if args.quick
                                         else "modular-handbuilt")
    check_output_dir(out)
    sets = list(args.set) + ([f"task.duration={QUICK['duration']}"] if args.quick else [])
    sections = {a: task_section(a, sets) for a in sorted({b.task for b in bodies})}
    for b in bodies:
        if b.body().n_modules > sections[b.task]["max_modules"]:
            raise UserError(f"{b.name}: {b.body().n_modules} modules exceed task.max_modules "
                            f"{sections[b.task]['max_modules']}")
    jobs = [job_of(b.name, b.task, sections[b.task], budget, args.seed, k)
            for b in bodies for k in range(runs)]
    return bodies, sections, jobs, out


def run_command(args) -> int:
    """`evorobo study modular --hand-built`: plan, run what is not done, analyse, write and
    print the summary; the exit status."""
    from evorobo.errors import UserError

    if args.analyse is False:
        require_cma()
    bodies, sections, jobs, out = plan(args)
    evolved = [load_evolved(p) for p in args.evolved]
    quiet = getattr(args, "quiet", False)
    if args.analyse:
        results = [load_done(job_path(out, j), j) for j in jobs]
        missing = [f"{j['body']} run {j['run']}" for j, r in zip(jobs, results) if r is None]
        if missing:
            raise UserError(f"--analyse: no finished CMA-ES run in {out} for "
                            f"{', '.join(missing[:3])}{' ...' if len(missing) > 3 else ''}")
    else:
        from evorobo.files import ensure_dir

        ensure_dir(Path(out) / "runs")  # checked by plan(); made only once the work starts
        results = run_jobs(jobs, out, args.workers, quiet)
    from evorobo_studies.modular.handbuilt.report import analyse, print_summary

    summary = analyse(bodies, sections, results, out, evolved, media=not args.no_media,
                      gifs=args.gifs, progress=not quiet)
    print_summary(summary)
    return 0


def load_summary(path: Path) -> dict:
    """An evolved experiment's summary (`evorobo study modular` writes NAME-summary.json) or
    a hand-built one (handbuilt-summary.json)."""
    from evorobo.errors import UserError

    try:
        s = json.loads(Path(path).read_text())
        if isinstance(s, dict) and isinstance(s.get("bodies"), dict):
            return s
        if not isinstance(s.get("runs"), list) or s.get("arena") not in ("plane", "stairs"):
            raise ValueError("not a modular experiment's summary")
    except (OSError, ValueError, AttributeError) as exc:
        raise UserError(f"--evolved: {path}: {exc}") from None
    return s


def load_evolved(path: Path) -> dict:
    """An evolved experiment's `*-summary.json` (`--evolved`); a hand-built summary is refused."""
    from evorobo.errors import UserError

    s = load_summary(path)
    if "bodies" in s:
        raise UserError(f"--evolved: {path} is a hand-built summary, not an evolved one")
    return s


def load_stored(path: Path | None = None) -> dict | None:
    """The hand-built robots' stored summary (what `handbuilt-stored.json` of the full run
    holds, kept in the package for the report), or None when there is none."""
    try:
        return json.loads(Path(path or STORED).read_text())
    except (OSError, ValueError):
        return None


def replay_config(arena_task: dict) -> dict:
    """A config under which a stored hand-built robot (a complete Messy GA genome) replays."""
    return {"task": {"kind": "modular", **arena_task}, "genome": {"kind": "messy"}}
