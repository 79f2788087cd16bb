"""The landscape of the pursuit task: every decision table, its morphology optimised
(docs/symmetry-study.md, "Model or search"). The tables and the morphologies searched are in
`landscape_tables`, the figure and the summary table in `landscape_summary`.

With two one-bit sensors every decision tree is one of 5^4 = 625 tables (L, R) -> action, so
the whole task is 625 tables x a 6-angle morphology, and its optimum can be searched for
directly instead of by GP:

1. Tables that behave the same are merged. The arena is mirror-symmetric in distribution (the
   start positions and headings are uniform, the random target turns left and right equally
   often), so a table and its mirror image (L and R swapped, TURN_L and TURN_R swapped, the
   morphology's L and R genes swapped) have the same expected fitness: 625 tables make 335
   classes (45 tables are their own mirror). Within a class the representative is the one that
   uses sensor L when only one sensor is used (then only L's 3 angles are searched, R is
   switched off with beta_R = 0); a table that uses no sensor has nothing to search.
2. Screening: CMA-ES (pycma) on each class's morphology (the angles scaled to [0, 1], pycma's
   `bounds` option, i.e. its BoundTransform) with `screen_evals` evaluations of
   `screen_trials` trials each; every CMA-ES iteration draws fresh trials that all its
   candidates share (common random numbers during the search).
3. Refinement: the `refine_top` best classes of the screen (on `select_trials` common
   selection trials) are searched again from their screen optimum with IPOP restarts (pycma's
   `restarts`, the population doubled at each restart) and `refine_evals` evaluations of
   `refine_trials` trials.
4. Each class's candidates (the final means and the best points of its CMA-ES runs) are
   compared on the selection trials; the best is re-measured on `validate_trials` fresh trials
   (the same validation trials for every table, so tables are compared on common trials) and
   reported with a normal 95 % interval (1.96 standard errors of the trial mean), classified
   on the states it meets (`classify.classify`): Type I with its bias, Type II (functionally
   symmetric), "cross4" (an actual cross point with four distinct actions around it that is
   not symmetric) or other.

The chapter's own robots (Table 3's tree in Case A, Table 4's tree in Case B) are optimised the
same way, free and constrained to the chapter's arrangement: Type I's sensor axis 30 +- 5 deg to
the right of the heading (exactly, by the parametrisation), Type II's actual cross point (from
the geometry, `analysis.analyse`) within 10 deg of the heading (candidates outside get a
penalty and are not simulated).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import asdict, dataclass, replace

import numpy as np

from evorobo.errors import UserError
from evorobo.tasks.pursuit.model import Arena
from evorobo_studies.symmetry.analysis.robot import sensing

# figure and summary_md: what `evorobo pursuit landscape` draws and prints of a landscape
from evorobo_studies.symmetry.landscape.summary import (  # noqa: F401
    classify_label,
    figure,
    interval,
    model_json,
    summary_md,
)
from evorobo_studies.symmetry.landscape.tables import (
    CHAPTER_TREES,
    TYPE_I_AXIS,
    TYPE_II_THETA,
    keeps_constraint,
    mirror_morph,
    morph_of,
    sensors_of,
    table_classes,
    table_json,
    type_i_morph,
    type_ii_feasible,
    x_of,
)

SELECT_SEED = 10**9 + 13  # the selection trials, shared by every table
VALIDATE_SEED = 10**9 + 11  # the validation trials, shared by every table (and the GP elites)
PENALTY = 10.0  # added to an infeasible candidate's score (fitness is about 0.1-2)


BUDGET_MAX = 1000.0  # --budget: the default takes about 8 minutes, this about 5.5 days


@dataclass(frozen=True)
class Budget:
    """How hard the landscape searches (defaults: both cases in about 8 minutes on a quiet
    2-core machine; docs/symmetry-study.md)."""

    samples: int = 256
    sample_trials: int = 2
    screen_evals: int = 160
    screen_starts: int = 2
    screen_trials: int = 4
    refine_top: int = 20
    refine_samples: int = 2048
    refine_evals: int = 2000
    refine_trials: int = 8
    restarts: int = 3
    select_trials: int = 40
    validate_trials: int = 200
    classify_trials: int = 5
    seed: int = 2020
    popsize: int | None = None  # CMA-ES's first population (None: pycma's 4 + 3 ln d)

    def scaled(self, factor: float) -> Budget:
        """The evaluation budgets times `factor` (at least one CMA-ES iteration each)."""
        if not (math.isfinite(factor) and 0 < factor <= BUDGET_MAX):
            raise UserError(f"--budget must be a positive number at most {BUDGET_MAX:g} "
                            f"(1 takes about 8 minutes), got {factor:g}")
        return replace(self, samples=max(1, round(self.samples * factor)),
                       refine_samples=max(1, round(self.refine_samples * factor)),
                       screen_evals=max(1, round(self.screen_evals * factor)),
                       refine_evals=max(1, round(self.refine_evals * factor)))

    def check(self) -> None:
        for key in ("samples", "sample_trials", "screen_evals", "refine_evals", "screen_trials",
                    "refine_trials",
                    "select_trials", "validate_trials", "classify_trials"):
            if getattr(self, key) < 1:
                raise UserError(f"{key.replace('_', '-')}: the CMA-ES budget must be at least "
                                f"1, got {getattr(self, key)}")
        if self.refine_top < 0 or self.restarts < 0:
            raise UserError("refine-top and restarts must be >= 0")
        if self.popsize is not None and self.popsize < 2:
            raise UserError(f"--popsize: a CMA-ES population needs at least 2 points, got "
                            f"{self.popsize}")


# -- CMA-ES ---------------------------------------------------------------------------------------
def _cma():
    try:
        import cma
    except ModuleNotFoundError:
        raise UserError("the landscape needs pycma: pip install 'evorobo[cmaes]' (or cma)") \
            from None
    return cma


def trial_fitness(tables, morphs, arena: Arena, seed: int, trials: int,
                  same_errors: bool = False) -> np.ndarray:
    """Per-trial fitness [n, trials] of n individuals on the trials of `seed`. The sensor
    errors differ by individual (keys 0..n-1), or with `same_errors` are those of key 0 for
    all, so that a measurement does not depend on where an individual sits in the batch."""
    from evorobo.tasks.pursuit import sim

    tables = np.asarray(tables, dtype=np.int8).reshape(-1, 4)
    if len(tables) == 0:
        return np.zeros((0, trials))
    keys = np.zeros(len(tables), np.int64) if same_errors else None
    return sim.evaluate(tables, np.asarray(morphs, float).reshape(-1, 6), arena, seed, trials,
                        keys=keys)[1]


class Search:
    """CMA-ES (pycma's CMAEvolutionStrategy, ask and tell) on one table's morphology: `dim`
    variables in [0, 1] (pycma's `bounds`, its BoundTransform), `evals` evaluations in all,
    IPOP restarts as pycma's `fmin` makes them (a run that stops by its own criteria is followed
    by one with twice the population and the next seed) from the next of `starts`, then from
    uniform random points. Ask and tell let many tables' searches share one kernel call per
    iteration (`run_searches`). `feasible(morph) -> (ok, excess)` scores a candidate that is
    not ok as PENALTY + excess without simulating it."""

    def __init__(self, table, to_morph, dim: int, evals: int, restarts: int, seed: int,
                 starts=(), sigma0: float = 0.15, feasible=None, name: str = "",
                 per_run: int | None = None, ipop: bool = True, popsize: int | None = None):
        self.per_run, self.ipop = per_run, ipop
        self.table = np.asarray(table, np.int8)
        self.to_morph, self.dim, self.evals, self.restarts = to_morph, dim, evals, restarts
        self.seed, self.sigma0, self.feasible, self.name = seed, sigma0, feasible, name
        self.starts = [np.asarray(x, float) for x in starts]
        self.rng = np.random.default_rng(np.random.SeedSequence([seed, 7]))
        self.used = 0
        self.runs = 0
        self.popsize = None
        self.first_popsize = popsize
        self.es = None
        self.cands: list[np.ndarray] = []
        self.done = evals <= 0
        if not self.done:
            self._new_run()

    def _new_run(self) -> None:
        cma = _cma()
        x0 = self.starts.pop(0) if self.starts else self.rng.random(self.dim)
        # each run samples from its own generator (pycma's `randn` option; its `seed` would
        # reseed numpy's global one, which searches run side by side would share)
        gen = np.random.default_rng(np.random.SeedSequence([self.seed, 8, self.runs]))
        opts = {"bounds": [0.0, 1.0], "seed": float("nan"),
                "randn": lambda lam, n: gen.standard_normal((lam, n)), "verbose": -9,
                "maxfevals": max(1, min(self.evals - self.used, self.per_run or self.evals)),
                "tolx": 1e-3, "tolfun": 1e-6}
        if self.popsize is not None and self.ipop:
            opts["popsize"] = 2 * self.popsize  # IPOP
        elif self.popsize is not None or self.first_popsize is not None:
            opts["popsize"] = self.popsize or self.first_popsize
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            self.es = cma.CMAEvolutionStrategy(np.clip(x0, 0.0, 1.0), self.sigma0, opts)
        self.popsize = self.es.popsize
        self.runs += 1

    def ask(self) -> list[np.ndarray]:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            self.X = self.es.ask()
        return [self.to_morph(x) for x in self.X]

    def tell(self, f) -> None:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            self.es.tell(self.X, list(map(float, f)))
            stop = self.es.stop()
        self.used += len(f)
        if stop or self.used >= self.evals:
            r = self.es.result
            self.cands += [self.to_morph(np.asarray(r.xfavorite))]
            if r.xbest is not None:
                self.cands.append(self.to_morph(np.asarray(r.xbest)))
            if self.used >= self.evals or self.runs > self.restarts:
                self.done = True
            else:
                self._new_run()


def run_searches(searches: list[Search], arena, trials: int, seed: int,
                 progress=None, stage: str = "") -> None:
    """Iterate every search in lockstep: one kernel call per iteration evaluates the candidates
    of all of them on fresh trials that they all share (common random numbers). `arena` is an
    Arena, or a function (tables, morphs, seed, trials) -> fitness [n, trials] (the tests give
    hand-made ones)."""
    measure = arena if callable(arena) else (
        lambda t, m, sd, n: trial_fitness(t, m, arena, sd, n))
    total = sum(s.evals for s in searches)
    it = 0
    while True:
        live = [s for s in searches if not s.done]
        if not live:
            break
        asks = [s.ask() for s in live]
        tabs, mors, where = [], [], []
        scores = [np.full(len(a), np.nan) for a in asks]
        for j, (s, ms) in enumerate(zip(live, asks)):
            for i, m in enumerate(ms):
                if s.feasible is not None:
                    ok, excess = s.feasible(m)
                    if not ok:
                        scores[j][i] = PENALTY + excess
                        continue
                tabs.append(s.table)
                mors.append(m)
                where.append((j, i))
        it_seed = int(np.random.SeedSequence([seed, it]).generate_state(1, np.uint64)[0] >> 1)
        f = np.asarray(measure(np.array(tabs, np.int8).reshape(-1, 4),
                               np.array(mors).reshape(-1, 6), it_seed, trials)).mean(axis=1)
        for (j, i), v in zip(where, f):
            scores[j][i] = v
        for s, sc in zip(live, scores):
            s.tell(sc)
        it += 1
        if progress is not None:
            progress(stage, min(total, sum(min(s.used, s.evals) for s in searches)), total)


def pick_best(searches_or_items, arena: Arena, budget: Budget) -> list[tuple[np.ndarray, float]]:
    """For each (table, candidates): the candidate best on the common selection trials, and its
    selection fitness (one kernel call for all)."""
    tabs, mors, owner = [], [], []
    for k, (table, cands) in enumerate(searches_or_items):
        for c in cands:
            tabs.append(np.asarray(table, np.int8))
            mors.append(c)
            owner.append(k)
    f = trial_fitness(np.array(tabs), np.array(mors), arena, SELECT_SEED,
                      budget.select_trials, same_errors=True).mean(axis=1)
    owner = np.array(owner)
    out = []
    for k in range(len(searches_or_items)):
        idx = np.flatnonzero(owner == k)
        best = idx[int(np.argmin(f[idx]))]
        out.append((np.asarray(mors[best]), float(f[best])))
    return out


def validate(items, arena: Arena, budget: Budget) -> list[dict]:
    """(table, morph) pairs re-measured on the common validation trials (one kernel call),
    each with its interval and class."""
    f = trial_fitness(np.array([t for t, _ in items], np.int8), np.array([m for _, m in items]),
                      arena, VALIDATE_SEED, budget.validate_trials, same_errors=True)
    out = []
    for (table, morph), row in zip(items, f):
        mean, ci, sd = interval(row)
        out.append({"fitness": mean, "ci": ci, "sd": sd, "trials": int(row.size),
                    "table": table_json(table), "morph": [round(float(v), 4) for v in morph],
                    **classify_label(table, morph, arena, budget.classify_trials)})
    return out


def _seed(budget: Budget, *key) -> int:
    return int(np.random.SeedSequence([budget.seed, *key]).generate_state(1, np.uint64)[0] >> 2)


def _sample_starts(classes, arena: Arena, budget: Budget, progress=None, which=None,
                   n: int | None = None, key: int = 0):
    """Stage 0, successive halving: `samples` uniform random morphologies per class on
    `sample_trials` common trials, the best eighth of them on 4 times as many trials more;
    returns each class's points ranked by their mean over all their trials, best first (a
    2-trial score alone is mostly luck: trials differ far more than robots)."""
    n = budget.samples if n is None else n
    rng = np.random.default_rng(np.random.SeedSequence([budget.seed, 11, key]))
    todo = [(k, tc) for k, tc in enumerate(classes) if tc.sensors and (which is None or
                                                                       k in which)]
    xs = {k: rng.random((n, 3 if tc.sensors == "L" else 6)) for k, tc in todo}
    keep = max(1, n // 8)

    def score(points, seed, trials):  # {k: x[m, d]} -> {k: f[m]}, in kernel calls of ~4000
        ks = list(points)
        out = {}
        per = max(1, 4000 // max(1, max(len(v) for v in points.values())))
        for c0 in range(0, len(ks), per):
            part = ks[c0:c0 + per]
            tabs = np.concatenate([np.repeat(np.asarray(classes[k].rep, np.int8)[None],
                                             len(points[k]), 0) for k in part])
            mors = np.concatenate([[morph_of(x, classes[k].sensors) for x in points[k]]
                                   for k in part])
            f = trial_fitness(tabs, mors, arena, seed, trials).mean(1)
            i = 0
            for k in part:
                out[k] = f[i:i + len(points[k])]
                i += len(points[k])
            if progress is not None:
                progress("sample", min(len(ks), c0 + per), len(ks))
        return out

    first = score(xs, _seed(budget, 12, key), budget.sample_trials)
    best = {k: xs[k][np.argsort(first[k], kind="stable")[:keep]] for k in xs}
    more = score(best, _seed(budget, 13, key), 4 * budget.sample_trials)
    out = []
    for k in range(len(classes)):
        if k not in xs:
            out.append((np.zeros((0, 0)), np.zeros(0)))
            continue
        f0 = np.sort(first[k], kind="stable")[:keep]
        f = (f0 + 4 * more[k]) / 5  # the mean over all 5 x sample_trials trials
        order = np.argsort(f, kind="stable")
        out.append((best[k][order], f[order]))
    return out


def chapter_table(case: str) -> tuple[int, ...]:
    """The decision table of the chapter's tree of case `case` (Table 3 or 4)."""
    from evorobo.tasks.pursuit.genome import parse_tree, table_of

    return tuple(int(a) for a in table_of(parse_tree(CHAPTER_TREES[case])))


def chapter_searches(case: str, arena: Arena, budget: Budget,
                     starts=()) -> list[tuple[str, Search]]:
    """The chapter's tree of the case (Table 3 in A, Table 4 in B), free (from `starts`, then
    random points) and constrained to the chapter's arrangement."""
    table = chapter_table(case)
    sensors = sensors_of(table)
    dim = 3 if len(sensors) == 1 else 6
    per = -(-budget.refine_evals // (budget.restarts + 1))
    free = Search(table, lambda x: morph_of(x, sensors), dim, budget.refine_evals,
                  budget.restarts, _seed(budget, 21, ord(case)), starts=starts, name="free",
                  per_run=per, popsize=budget.popsize)
    if case == "A":
        con = Search(table, lambda x: type_i_morph(x, arena.sensor_axis), 3, budget.refine_evals,
                     budget.restarts, _seed(budget, 22, ord(case)), name="constrained",
                     per_run=per, popsize=budget.popsize)
    else:
        rng = np.random.default_rng(_seed(budget, 23))
        starts = []
        for _ in range(200000):  # feasible random starts (rejection sampling on the geometry)
            x = rng.random(6)
            if type_ii_feasible(table, morph_of(x, "LR"), arena.sensor_axis,
                                **sensing(arena))[0]:
                starts.append(x)
                if len(starts) > budget.restarts:
                    break
        con = Search(table, lambda x: morph_of(x, "LR"), 6, budget.refine_evals, budget.restarts,
                     _seed(budget, 24, ord(case)), starts=starts,
                     feasible=lambda m: type_ii_feasible(table, m, arena.sensor_axis,
                                                         **sensing(arena)),
                     name="constrained", per_run=per,
                     popsize=budget.popsize)
    return [("free", free), ("constrained", con)]


# -- the landscape --------------------------------------------------------------------------------
def landscape(arena: Arena, budget: Budget = Budget(), progress=None,
              chapter: bool = True) -> dict:
    """Every table class's optimum (module docstring). `progress(stage, done, total)` is called
    as the work advances."""
    budget.check()
    _cma()
    classes = table_classes()
    samples = _sample_starts(classes, arena, budget, progress)
    # stage 1: screen every class from its best random point
    n0 = max(1, budget.screen_starts)
    screens = {k: Search(tc.rep, (lambda s: lambda x: morph_of(x, s))(tc.sensors),
                         3 if tc.sensors == "L" else 6, budget.screen_evals, n0 - 1,
                         _seed(budget, 1, k), starts=list(samples[k][0][:n0]),
                         per_run=-(-budget.screen_evals // n0), ipop=False,
                         popsize=budget.popsize)
               for k, tc in enumerate(classes) if tc.sensors}
    run_searches(list(screens.values()), arena, budget.screen_trials, _seed(budget, 2),
                 progress, "screen")
    chosen = {}
    items = [(classes[k].rep, s.cands + [morph_of(samples[k][0][0], classes[k].sensors)])
             for k, s in screens.items()]
    for k, best in zip(screens, pick_best(items, arena, budget)):
        chosen[k] = best
    for k, tc in enumerate(classes):
        if not tc.sensors:
            chosen[k] = (np.zeros(6), math.nan)
    # stage 2: refine the best classes with IPOP restarts, with the chapter's robots
    order = sorted(screens, key=lambda k: chosen[k][1])
    top = order[:budget.refine_top]
    # ... each from its screen optimum and the best of a larger random sample (IPOP restarts, a
    # run stopped after its share of the budget if its own criteria have not stopped it: under
    # noisy trials they rarely do)
    more = _sample_starts(classes, arena, budget, progress, set(top), budget.refine_samples, 1)
    refines = {k: Search(classes[k].rep, (lambda s: lambda x: morph_of(x, s))(classes[k].sensors),
                         3 if classes[k].sensors == "L" else 6, budget.refine_evals,
                         budget.restarts, _seed(budget, 3, k),
                         starts=[x_of(chosen[k][0], classes[k].sensors), *more[k][0]],
                         per_run=-(-budget.refine_evals // (budget.restarts + 1)),
                         popsize=budget.popsize)
               for k in top}
    chap = []
    if chapter:  # the free search starts from its class's best points, mirrored if need be
        t = chapter_table(arena.case)
        k = next(i for i, tc in enumerate(classes) if t in tc.members)
        pts = [chosen[k][0]] + [morph_of(x, classes[k].sensors) for x in samples[k][0][:n0]]
        if t != classes[k].rep:
            pts = [mirror_morph(m) for m in pts]
        chap = chapter_searches(arena.case, arena, budget,
                                starts=[x_of(m, sensors_of(t)) for m in pts])
    run_searches(list(refines.values()) + [s for _, s in chap], arena, budget.refine_trials,
                 _seed(budget, 4), progress, "refine")
    # every candidate found for a table counts for its class: the chapter's searches too (a
    # constrained optimum is a point of the free problem), mirrored onto the representative
    extra: dict[int, list] = {}
    for _, s in chap:
        t = tuple(int(a) for a in s.table)
        k = next(i for i, tc in enumerate(classes) if t in tc.members)
        flip = t != classes[k].rep
        extra.setdefault(k, []).extend(mirror_morph(c) if flip else c for c in s.cands)
    items = [(classes[k].rep, (refines[k].cands if k in refines else []) + extra.get(k, [])
              + [chosen[k][0]]) for k in sorted(set(refines) | set(extra))]
    for (table, _), best in zip(items, pick_best(items, arena, budget)):
        chosen[next(i for i, tc in enumerate(classes) if tc.rep == table)] = best
    # validation
    if progress is not None:
        progress("validate", 0, 1)
    ents = validate([(tc.rep, chosen[k][0]) for k, tc in enumerate(classes)], arena, budget)
    tables = []
    for k, (tc, e) in enumerate(zip(classes, ents)):
        ev = (screens[k].used if k in screens else 0) + (refines[k].used if k in refines else 0)
        ev += budget.samples + max(1, budget.samples // 8) if k in screens else 0
        sel = chosen[k][1]
        tables.append({**e, "members": [table_json(t) for t in tc.members],
                       "selection_fitness": None if sel != sel else sel, "evaluations": ev,
                       "refined": k in refines})
    tables.sort(key=lambda e: e["fitness"])
    for rank, e in enumerate(tables):
        e["rank"] = rank
    best_of = {}
    for e in tables:
        best_of.setdefault(e["type"], e)
    out = {"case": arena.case, "model": model_json(arena), "budget": asdict(budget),
           "classes": len(classes), "tables_total": 625,
           "optimum": tables[0], "class_optima": best_of, "tables": tables}
    if chap:
        # the constrained optimum is a point of the free problem, and so is the optimum of the
        # table's class (mirrored onto the chapter's table if need be): the free robot is the
        # best of all of them, the constrained one of those that keep the constraint
        t = chapter_table(arena.case)
        k = next(i for i, tc in enumerate(classes) if t in tc.members)
        own = chosen[k][0] if t == classes[k].rep else mirror_morph(chosen[k][0])
        chap[0][1].cands += chap[1][1].cands + [own]
        if keeps_constraint(arena.case, t, own, arena.sensor_axis, **sensing(arena)):
            chap[1][1].cands.append(own)
        picks = pick_best([(s.table, s.cands) for _, s in chap], arena, budget)
        ents = validate([(s.table, m) for (_, s), (m, _) in zip(chap, picks)], arena, budget)
        robot = {"tree": CHAPTER_TREES[arena.case], "table": table_json(chap[0][1].table)}
        for (name, s), e, (_, sel) in zip(chap, ents, picks):
            robot[name] = {**e, "selection_fitness": sel, "evaluations": s.used}
        robot["constrained"]["constraint"] = (
            f"sensor L's visual axis {-TYPE_I_AXIS[1]:g}-{-TYPE_I_AXIS[0]:g} deg to the right "
            "of the heading" if arena.case == "A" else
            f"actual cross point (geometry) within {TYPE_II_THETA:g} deg of the heading")
        out["chapter_robot"] = robot
    if progress is not None:
        progress("validate", 1, 1)
    return out
