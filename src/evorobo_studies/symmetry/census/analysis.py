"""The structure census at the chapter's fitness (`evorobo pursuit census`; docs/symmetry-study.md,
"The structure census at the chapter's fitness").

Which robots hold the chapter's elite fitness in our model? For robots whose re-measured fitness
lies in the chapter's band (Table 2 +- 0.05: B 0.23-0.33, A 0.17-0.27), the share of each
structure (`classify.STRUCTURES`: Type I forward, Type I backward, Type II, cross4, other) from
three sources:

- **random**: `robots` uniform random robots (a table uniform over the 625, angles uniform over
  their ranges), screened by successive halving on common trials (the best quarter on
  `screen_trials` trials, the best fifth of those on 5 x as many); the candidates (5 % of the
  robots) are re-measured on `trials` fresh common trials, and those in the band classified.
  `control` rejected robots are re-measured too: the screen's misses (rejects whose
  re-measured fitness lies in the band) are reported, not hidden. Units: robots.
- **optima**: the landscape's class optima (`evorobo pursuit landscape`, every class's best
  morphology, re-measured on its validation trials) whose fitness lies in the band, classified
  again here. Units: classes (one robot each). Those better than the band are counted apart.
- **gp**: the stored GP runs' best of every generation (a study database), re-measured on the
  census's trials; units: runs (the elites of one run are one observation): each run counts once,
  for the structure that holds most of its generations in the band.

Intervals: Clopper-Pearson 95 % (`evorobo.stats.rates.clopper_pearson`) over the units.
Beside the shares, each class optimum's **basin width** (class optima at least as good as the
band's upper end, and the chapter's robots): the share of `perturbations` morphology
perturbations (normal, sd `sd_deg` on every angle, clipped to range) that keep the optimum's
structure and stay within `basin_margin` (15 %) of its fitness, both measured on the same
`trials` common trials (a paired comparison).
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import asdict, dataclass

import numpy as np

from evorobo.errors import UserError
from evorobo.tasks.pursuit.model import MORPH_HIGH, MORPH_LOW, STOP, Arena
from evorobo_studies.symmetry.analysis.classify import STRUCTURES

BANDS = {"A": (0.17, 0.27), "B": (0.23, 0.33)}  # the chapter's Table 2 (0.218, 0.278) +- 0.05
SCREEN_SEED = 10**9 + 31
MEASURE_SEED = 10**9 + 37  # the census's re-measurement trials, shared by every source
SAMPLE_SEED = 2030
LABELS = {"I-forward": "Type I forward", "I-backward": "Type I backward", "II": "Type II",
          "cross4": "cross4", "other": "other"}


@dataclass(frozen=True)
class CensusBudget:
    """How many robots the census draws and how it measures them."""

    robots: int = 40000
    screen_trials: int = 4
    keep1: float = 0.25  # the share kept after the first screen
    keep2: float = 0.2  # of those, the share kept after the second (5 % of the robots)
    trials: int = 40
    control: int = 1000
    perturbations: int = 40
    sd_deg: float = 5.0
    basin_margin: float = 0.15
    classify_trials: int = 5
    seed: int = SAMPLE_SEED

    def check(self) -> None:
        if self.robots < 1:
            raise UserError(f"--budget: the census needs at least 1 robot, got {self.robots}")
        for key in ("screen_trials", "trials", "perturbations", "classify_trials"):
            if getattr(self, key) < 1:
                raise UserError(f"{key.replace('_', '-')}: must be at least 1, got "
                                f"{getattr(self, key)}")


def parse_band(text, case: str) -> tuple[float, float]:
    """`LO,HI` (fitness, lower is better) -> (lo, hi); None: the chapter's band of the case."""
    if text is None:
        return BANDS[case]
    parts = [p.strip() for p in str(text).split(",")]
    try:
        lo, hi = (float(p) for p in parts) if len(parts) == 2 else (math.nan, math.nan)
    except ValueError:
        lo = hi = math.nan
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise UserError(f"--band: expected LO,HI (two numbers), got {text!r}")
    if lo < 0 or hi <= lo:
        raise UserError(f"--band: {text!r} is {'empty' if hi == lo else 'inverted'}"
                        if hi <= lo else f"--band: fitness is never below 0, got {text!r}")
    return lo, hi


# -- measuring and labelling ----------------------------------------------------------------------
def measure(tables, morphs, arena: Arena, seed: int, trials: int) -> np.ndarray:
    """Mean fitness on the trials of `seed`, each robot with the sensor errors of key 0 (so a
    robot's value does not depend on its place in the batch), in kernel calls of 4,000."""
    from evorobo_studies.symmetry.landscape.analysis import trial_fitness

    tables = np.asarray(tables, np.int8).reshape(-1, 4)
    morphs = np.asarray(morphs, float).reshape(-1, 6)
    out = np.empty(len(tables))
    for i in range(0, len(tables), 4000):
        out[i:i + 4000] = trial_fitness(tables[i:i + 4000], morphs[i:i + 4000], arena, seed,
                                        trials, same_errors=True).mean(axis=1)
    return out


def _fit(arena: Arena):
    return lambda tables, morphs, seed, trials: measure(tables, morphs, arena, seed, trials)


class Labeller:
    """The structure of a robot (`classify.structure` on the states it meets), each robot
    classified once."""

    def __init__(self, arena: Arena, trials: int):
        self.arena, self.trials, self.cache = arena, trials, {}

    def __call__(self, table, morph) -> str:
        from evorobo_studies.symmetry.analysis.classify import classify, structure

        key = (tuple(int(a) for a in table), tuple(round(float(v), 9) for v in morph))
        if key not in self.cache:
            c = classify(np.asarray(table, np.int8), np.asarray(morph, float), self.arena,
                         trials=self.trials)
            self.cache[key] = structure(c)
        return self.cache[key]


def shares(labels: list[str]) -> dict:
    """structure -> {k, n, share, ci} with Clopper-Pearson 95 % intervals over the units."""
    from evorobo.stats.rates import clopper_pearson

    n, count = len(labels), Counter(labels)
    out = {}
    for s in STRUCTURES:
        k = count.get(s, 0)
        lo, hi = clopper_pearson(k, n) if n else (math.nan, math.nan)
        out[s] = {"k": k, "n": n, "share": k / n if n else math.nan,
                  "ci": [float(lo), float(hi)]}
    return out


def _in(f, band) -> bool:
    return band[0] <= f <= band[1]


# -- the three sources ----------------------------------------------------------------------------
def random_source(arena: Arena, band, budget: CensusBudget, label, progress=None,
                  fit=None) -> dict:
    """Uniform random robots in the band (module docstring): successive halving on common trials
    (the best `keep1` on `screen_trials`, of those the best `keep2` on 4 x as many more), the
    survivors re-measured on `trials` fresh trials; `control` rejects re-measured alike."""
    rng = np.random.default_rng(np.random.SeedSequence([budget.seed, ord(arena.case)]))
    n = budget.robots
    tables = rng.integers(0, 5, size=(n, 4)).astype(np.int8)
    morphs = MORPH_LOW + rng.random((n, 6)) * (MORPH_HIGH - MORPH_LOW)
    if progress:
        progress("random: screen", 0, n)
    fit = fit or _fit(arena)
    s1 = fit(tables, morphs, SCREEN_SEED, budget.screen_trials)
    k1 = max(1, math.ceil(budget.keep1 * n))
    first = np.argsort(s1, kind="stable")[:k1]
    if progress:
        progress("random: second screen", 0, len(first))
    more = 4 * budget.screen_trials
    s2 = (s1[first] + 4 * fit(tables[first], morphs[first], SCREEN_SEED + 1, more)) / 5
    k2 = max(1, math.ceil(budget.keep2 * len(first)))
    cand = first[np.argsort(s2, kind="stable")[:k2]]
    rest = np.setdiff1d(np.arange(n), cand)
    ctrl = rng.choice(rest, size=min(budget.control, len(rest)), replace=False) \
        if len(rest) else rest
    if progress:
        progress("random: re-measure", 0, len(cand) + len(ctrl))
    f = fit(tables[cand], morphs[cand], MEASURE_SEED, budget.trials)
    fc = fit(tables[ctrl], morphs[ctrl], MEASURE_SEED, budget.trials)
    inside = [i for i, v in zip(cand, f) if _in(v, band)]
    labels = []
    for j, i in enumerate(inside):
        labels.append(label(tables[i], morphs[i]))
        if progress and (j % 200 == 0 or j == len(inside) - 1):
            progress("random: classify", j + 1, len(inside))
    missed = int(sum(_in(v, band) for v in fc))
    better = int(sum(v < band[0] for v in f))
    return {"robots": n, "screen_trials": [budget.screen_trials, budget.screen_trials + more],
            "candidates": int(len(cand)), "in_band": len(inside), "better_than_band": better,
            "shares": shares(labels),
            "control": {"sampled": int(len(ctrl)), "in_band": missed,
                        "rejected": int(len(rest)),
                        "missed_estimate": (missed / len(ctrl) * len(rest)) if len(ctrl)
                        else 0.0},
            "fitness": _quantiles([v for v in f if _in(v, band)])}


def optima_source(land: dict, arena: Arena, band, label) -> dict:
    """The landscape's class optima in the band (and those better than it), every one classified
    here; with the best class of each structure (its rank among the classes, 1 = best)."""
    rows = [e for e in land.get("tables") or [] if e.get("morph") and
            e.get("fitness") is not None and math.isfinite(e["fitness"])]
    rows.sort(key=lambda e: e["fitness"])
    inside, better, best = [], Counter(), {}
    for rank, e in enumerate(rows, start=1):
        s = label(_table(e["table"]), e["morph"])
        best.setdefault(s, {"rank": rank, "fitness": float(e["fitness"]),
                            "table": e["table"], "morph": e["morph"]})
        if e["fitness"] < band[0]:
            better[s] += 1
        elif e["fitness"] <= band[1]:
            inside.append(s)
    return {"classes": len(rows), "in_band": len(inside), "shares": shares(inside),
            "better_than_band": {"n": sum(better.values()), "counts": dict(better)},
            "class_best": best,
            "landscape_trials": (land.get("budget") or {}).get("validate_trials")}


def gp_source(best: dict, arena: Arena, band, budget: CensusBudget, label,
              progress=None, fit=None) -> dict:
    """best: run -> [(generation, genome dict)], every generation's best of the stored runs.
    Units: runs (each run once, for the structure holding most of its in-band generations)."""
    from evorobo.tasks.pursuit.genome import parse_tree, table_of

    keys = {}
    for gens in best.values():
        for _, g in gens:
            keys.setdefault((g["tree"], tuple(g["morph"])), None)
    uniq = list(keys)
    if progress:
        progress("gp: re-measure", 0, len(uniq))
    tables = np.array([table_of(parse_tree(t)) for t, _ in uniq], np.int8).reshape(-1, 4)
    morphs = np.array([m for _, m in uniq], float).reshape(-1, 6)
    fit = fit or _fit(arena)
    f = dict(zip(uniq, fit(tables, morphs, MEASURE_SEED, budget.trials)))
    tab = dict(zip(uniq, tables))
    modal, anyof, pooled, per_run = [], Counter(), Counter(), {}
    present, kept = Counter(), Counter()
    for run, gens in sorted(best.items()):
        labs, every = [], []
        for _, g in sorted(gens, key=lambda x: x[0]):
            k = (g["tree"], tuple(g["morph"]))
            every.append(label(tab[k], k[1]))
            if _in(f[k], band):
                labs.append(every[-1])
        present.update(set(every))
        if every:
            kept.update({s for s in set(every) if every[-1] == s})
        per_run[int(run)] = {"generations": len(gens), "in_band": len(labs),
                             "counts": dict(Counter(labs)), "final": every[-1] if every else None,
                             "first": {s: next(i for i, x in enumerate(every) if x == s)
                                       for s in set(every)}}
        if labs:
            c = Counter(labs)
            modal.append(max(STRUCTURES, key=lambda s: (c.get(s, 0), -STRUCTURES.index(s))))
            anyof.update(set(labs))
            pooled.update(labs)
    n_gen = sum(pooled.values())
    return {"runs": len(best), "runs_in_band": len(modal), "shares": shares(modal),
            "runs_with_any": {s: anyof.get(s, 0) for s in STRUCTURES},
            "generations_in_band": n_gen,
            "generation_share": {s: pooled.get(s, 0) / n_gen if n_gen else math.nan
                                 for s in STRUCTURES},
            "present": {s: {"runs": present.get(s, 0), "kept": kept.get(s, 0)}
                        for s in STRUCTURES},
            "per_run": per_run, "unique_genomes": len(uniq)}


def stored_bests(db, experiment: str, arena: Arena) -> dict:
    """run -> [(generation, genome)] of `experiment`'s stored best of every generation; the
    experiment must have run under the census's model (else a one-line error)."""
    from evorobo.runs.store import Store
    from evorobo_studies.symmetry.analysis.stored_config import stored_task

    with Store(db, readonly=True) as store:
        configs = store.experiments().set_index("name")["config"].to_dict()
        if experiment not in configs:
            raise UserError(f"--gp-db: {db} holds no experiment {experiment!r}")
        ran = model_of(stored_task(configs[experiment]).arena())
        want = model_of(arena)
        if ran != want:
            diff = {k: ran[k] for k in ran if ran[k] != want.get(k)}
            raise UserError(f"--experiment: {experiment} ran under {diff}, not the census's "
                            "model")
        el = store.elites(experiment)
    el = el[el["kind"] == "best"]
    out: dict[int, list] = {}
    for run, gen, g in zip(el["run"], el["generation"], el["genome"]):
        out.setdefault(int(run), []).append((int(gen), g))
    return out


# -- basins ---------------------------------------------------------------------------------------
def basins(items: list[dict], arena: Arena, budget: CensusBudget, label, progress=None,
           fit=None) -> list:
    """items: [{"name", "table" (0..4 x4), "morph"}]: each one's basin width (module docstring)."""
    from evorobo.stats.rates import clopper_pearson

    rng = np.random.default_rng(np.random.SeedSequence([budget.seed, 5, ord(arena.case)]))
    p = budget.perturbations
    tabs, mors = [], []
    for it in items:
        m0 = np.asarray(it["morph"], float)
        pert = np.clip(m0 + rng.normal(0.0, budget.sd_deg, (p, 6)), MORPH_LOW, MORPH_HIGH)
        tabs += [it["table"]] * (p + 1)
        mors += [m0, *pert]
    if progress:
        progress("basins: measure", 0, len(items))
    fit = fit or _fit(arena)
    f = fit(np.array(tabs, np.int8).reshape(-1, 4), np.array(mors).reshape(-1, 6), MEASURE_SEED,
            budget.trials) if items else np.zeros(0)
    out = []
    for j, it in enumerate(items):
        sl = slice(j * (p + 1), (j + 1) * (p + 1))
        f0, fp = f[sl][0], f[sl][1:]
        s0 = label(it["table"], mors[sl.start])
        same = [label(it["table"], m) == s0 for m in mors[sl.start + 1:sl.stop]]
        kept = [s and v <= (1 + budget.basin_margin) * f0 for s, v in zip(same, fp)]
        k = int(sum(kept))
        lo, hi = clopper_pearson(k, p)
        kept_f = [float(v) for s, v in zip(same, fp) if s]
        out.append({**{k_: it[k_] for k_ in ("name", "rank") if k_ in it},
                    "structure": s0, "fitness": float(f0), "width": k / p,
                    "ci": [float(lo), float(hi)], "same_structure": int(sum(same)),
                    "median_same_structure": float(np.median(kept_f)) if kept_f else None,
                    "perturbations": p})
        if progress and (j % 10 == 0 or j == len(items) - 1):
            progress("basins: classify", j + 1, len(items))
    return out


def basin_items(land: dict | None, band) -> list[dict]:
    """The class optima at least as good as the band's upper end, and the chapter's robots."""
    items = []
    for e in (land or {}).get("tables") or []:
        if e.get("morph") and e.get("fitness") is not None and e["fitness"] <= band[1]:
            items.append({"name": f"class rank {e['rank'] + 1}", "rank": e["rank"] + 1,
                          "table": _table(e["table"]), "morph": e["morph"]})
    for w in ("free", "constrained"):
        r = ((land or {}).get("chapter_robot") or {}).get(w)
        if r and r.get("morph"):
            items.append({"name": f"chapter's tree, {w}", "table": _table(r["table"]),
                          "morph": r["morph"]})
    return items


def _table(t) -> list[int]:
    from evorobo.tasks.pursuit.model import ACTIONS
    from evorobo_studies.symmetry.landscape.tables import STATES

    if isinstance(t, dict):
        return [ACTIONS.index(t[s]) for s in STATES]
    return [int(a) for a in t]


def _quantiles(v) -> list[float] | None:
    return [float(x) for x in np.quantile(v, [0.0, 0.5, 1.0])] if len(v) else None


def model_of(arena: Arena) -> dict:
    """The readings a census, a landscape and a GP run must share (the landscape's model)."""
    from evorobo_studies.symmetry.landscape.summary import model_json

    return model_json(arena)


def same_model(stored: dict, arena: Arena) -> bool:
    """Whether a landscape's `model` is the arena's; a key the landscape lacks was added after it
    ran and is read at its default (the model it ran under)."""
    want = model_of(arena)
    base = model_of(Arena(arena.case, dt=arena.dt))
    return all(stored.get(k, base.get(k)) == v for k, v in want.items()) and \
        all(want.get(k, base.get(k)) == v for k, v in stored.items() if k != "date")


# -- the census -----------------------------------------------------------------------------------
def census(arena: Arena, band, budget: CensusBudget = CensusBudget(), land: dict | None = None,
           best: dict | None = None, progress=None, label=None, fit=None) -> dict:
    """The census of one case (module docstring). `land`: the case's landscape JSON (or None);
    `best`: run -> [(generation, genome)] of stored GP runs (or None); `label(table, morph)`:
    the structure (default: `classify` in `arena`); `fit(tables, morphs, seed, trials)`: mean
    fitness (default: the arena's kernel, `measure`; the tests give hand-made ones). Also the
    fitness of a robot that never moves (every entry STOP) on the census's trials, the floor of
    any sensible elite."""
    budget.check()
    lo, hi = band
    if not (0 <= lo < hi):
        raise UserError(f"--band: {lo:g},{hi:g} is empty or inverted")
    label = label or Labeller(arena, budget.classify_trials)
    fit = fit or _fit(arena)
    out = {"case": arena.case, "model": model_of(arena), "band": [lo, hi],
           "budget": asdict(budget), "interval": "Clopper-Pearson 95 %",
           "units": {"random": "robots", "optima": "classes", "gp": "runs"}, "sources": {}}
    out["still"] = float(fit(np.full((1, 4), STOP, np.int8), np.zeros((1, 6)), MEASURE_SEED,
                             budget.trials)[0])
    out["sources"]["random"] = random_source(arena, band, budget, label, progress, fit)
    if land is not None:
        out["sources"]["optima"] = optima_source(land, arena, band, label)
    if best:
        out["sources"]["gp"] = gp_source(best, arena, band, budget, label, progress, fit)
    out["basins"] = basins(basin_items(land, band), arena, budget, label, progress, fit) \
        if land is not None else []
    return out
