"""Model or search: the symmetry study's runs measured against the landscape
(docs/symmetry-study.md, "Model or search").

The landscape (`evorobo pursuit landscape`, evorobo_studies.symmetry.landscape.analysis) gives
each case's optimum over every decision table and morphology. Against it:

- **Find rule.** A run *finds* the optimum when its best final elite, re-measured on the
  landscape's validation trials (the same trials that measured the optimum, so the comparison
  is paired), is within `FIND_MARGIN` (15 %) of the optimum's fitness. The share of runs that
  find it gets a Clopper-Pearson interval (evorobo.stats.rates).
- **Koza's effort.** A run's first success is the first generation whose best individual (as
  stored for every generation) is within 15 % of the optimum: every generation's best is
  screened on `SCREEN_TRIALS` trials and those within twice the margin are confirmed in order on
  the validation trials. E = min over i of I(M, i, z = 0.99) (evorobo.stats.effort), with its
  interval from the pointwise Clopper-Pearson intervals of P(M, i).
- **Causes** are in `causes.py` (judged against the model: the landscape, the structure census,
  the seeded runs).
- **Motor readings.** `motor_evidence` applies the rule for moving a motor default, each case on
  its own: the chapter's constrained robot near the case's optimum (within 15 %) and the optimum
  near the chapter's Table 2 (within `TABLE2_MARGIN` of 0.218 and 0.278); a default moves when
  both cases pass.

The stored landscape summary (`landscape/data/symmetry_landscape.json`) keeps, per motor reading
and case, what the report, the quick run and these rules need; `python -m
evorobo_studies.symmetry.search.analysis store DIR...` writes it from the landscape command's
outputs.
"""

from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from evorobo_studies.symmetry.variants.analysis import LANDSCAPE_READINGS, MODEL_DEFAULTS

FIND_MARGIN = 0.15
TABLE2_MARGIN = 0.25  # the optimum within 25 % of the chapter's Table 2 value
SCREEN_TRIALS = 20
SCREEN_SEED = 10**9 + 17
PATH = Path(__file__).parents[1] / "landscape" / "data" / "symmetry_landscape.json"
READINGS = {  # name -> (arena's motor reading, what it reads)
    "default": ({"turn": "spin", "backward_speed": 1.0, "stop": "coast"},
                "spin turns, MOVE_B at full speed, STOP coasts (the model's default)"),
    "pivot": ({"turn": "pivot", "backward_speed": 1.0, "stop": "coast"},
              "turns pivot about the inner wheel"),
    "back50": ({"turn": "spin", "backward_speed": 0.5, "stop": "coast"},
               "MOVE_B at half the forward speed"),
    "brake": ({"turn": "spin", "backward_speed": 1.0, "stop": "brake"},
              "STOP brakes at once"),
    "pivot-back50": ({"turn": "pivot", "backward_speed": 0.5, "stop": "coast"},
                     "pivot turns and MOVE_B at half speed"),
}


def _never_tried() -> dict:
    """The readings never tried and walk-target, old-model: their landscape folders
    (variants.LANDSCAPE_READINGS), each with every motor and model reading it is run under."""
    base = {"sensor_axis": "radial", "target": "two-wheeled",
            **{k: MODEL_DEFAULTS[k] for k in ("turn", "backward_speed", "stop")}}
    return {name: ({**base, **kw}, what) for name, (kw, what) in LANDSCAPE_READINGS.items()
            if name not in READINGS}


READINGS.update(_never_tried())
# the readings never tried, at their defaults (a landscape's "model" lists them only off those)
_MODEL_DEFAULTS = {k: v for k, v in MODEL_DEFAULTS.items()
                   if k not in ("turn", "backward_speed", "stop")}


def finds(best: float, optimum: float, margin: float = FIND_MARGIN) -> bool:
    """The find rule: a fitness (lower is better) within `margin` of the optimum."""
    return bool(math.isfinite(best) and math.isfinite(optimum) and
                best <= (1.0 + margin) * optimum)


# -- the stored landscape -------------------------------------------------------------------------
def _round(x):
    if isinstance(x, float):
        return round(x, 5)
    if isinstance(x, list):
        return [_round(v) for v in x]
    if isinstance(x, dict):
        return {k: _round(v) for k, v in x.items()}
    return x


def compact(res: dict, tables: bool = True) -> dict:
    """What the study keeps of one case's landscape: the optima, and with `tables` every
    table's optimum for the figure (rank, fitness, interval, type)."""
    return _round(_compact(res, tables))


def _compact(res: dict, tables: bool) -> dict:
    keep = ("fitness", "ci", "type", "table", "morph", "bias_deg", "theta_cpa", "rank")
    return {"case": res["case"], "model": res["model"], "classes": res["classes"],
            "tables_total": res["tables_total"], "seconds": res.get("seconds"),
            "budget": res["budget"], "target_speed": res.get("target_speed"),
            "optimum": {k: res["optimum"].get(k) for k in keep},
            "class_optima": {c: {k: e.get(k) for k in keep}
                             for c, e in res["class_optima"].items()},
            "chapter_robot": res.get("chapter_robot") and {
                "tree": res["chapter_robot"]["tree"], "table": res["chapter_robot"]["table"],
                **{w: {k: res["chapter_robot"][w].get(k) for k in keep + ("constraint",)}
                   for w in ("free", "constrained")}},
            "tables": [{k: e[k] for k in ("rank", "fitness", "ci", "type")}
                       for e in res["tables"]] if tables else []}


def load(path: Path = PATH) -> dict | None:
    """The stored landscape summary, or None when there is none."""
    try:
        return json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return None


def store(dirs: list[str], commands: dict | None = None) -> dict:
    """landscape/data/symmetry_landscape.json from landscape folders named after READINGS."""
    from evorobo.errors import UserError

    out = {"what": "the pursuit task's landscape under each motor reading "
                   "(evorobo_studies.symmetry.search.analysis)",
           "date": time.strftime("%Y-%m-%d", time.gmtime()), "readings": {}}
    for d in dirs:
        d = Path(d)
        if d.name not in READINGS:
            raise UserError(f"{d}: a landscape folder must be named after a reading "
                            f"({', '.join(READINGS)})")
        cases = {}
        for case in ("A", "B"):
            f = d / f"landscape_{case}.json"
            if f.exists():
                cases[case] = compact(json.loads(f.read_text()), tables=d.name == "default")
        if not cases:
            raise UserError(f"{d}: no landscape_A.json or landscape_B.json")
        for case, c in cases.items():
            want = READINGS[d.name][0]
            got = {k: c["model"].get(k, _MODEL_DEFAULTS.get(k)) for k in want}
            # and no reading never tried before off its default that the folder's name does not read
            got.update({k: v for k, v in c["model"].items()
                        if k in _MODEL_DEFAULTS and k not in want})
            want = {**want, **{k: _MODEL_DEFAULTS[k] for k in got if k not in want}}
            if got != want:
                raise UserError(f"{d}: case {case} was run under {got}, not {want}")
        out["readings"][d.name] = {"what": READINGS[d.name][1], "cases": cases,
                                   "command": (commands or {}).get(d.name)}
    return out


def landscape_md(stored: dict) -> str:
    """Per reading and case: the optimum, the best Type I and Type II, the chapter's robots
    free and constrained (fitness [95 %], lower is better)."""
    from evorobo_studies.symmetry.landscape.tables import CLASS_NAMES

    def cell(e):
        if not e:
            return "–"
        ty = {"I": "I", "II": "II", "cross4": "4-action", "other": "other"}[e["type"]]
        extra = ""
        if e["type"] == "I" and e.get("bias_deg") is not None:
            extra = f", {e['bias_deg']:.0f} deg"
        elif e.get("theta_cpa") is not None:
            extra = f", {e['theta_cpa']:.0f} deg"
        return f"{e['fitness']:.3f} [{e['ci'][0]:.3f}, {e['ci'][1]:.3f}] ({ty}{extra})"

    L = ["| reading | case | optimum | best Type I | best Type II | chapter's tree, free | "
         "chapter's tree, constrained | seconds |", "|---|---|---|---|---|---|---|---|"]
    for name, r in stored["readings"].items():
        for case, c in r["cases"].items():
            cr = c.get("chapter_robot") or {}
            L.append(f"| {name} | {case} | {cell(c['optimum'])} | "
                     f"{cell(c['class_optima'].get('I'))} | {cell(c['class_optima'].get('II'))}"
                     f" | {cell(cr.get('free'))} | {cell(cr.get('constrained'))} | "
                     f"{c.get('seconds') or '–'} |")
    L += ["", "Fitness re-measured on the landscape's validation trials (normal 95 % "
          "intervals); the type on the states the robot meets (" +
          "; ".join(f"{k}: {v}" for k, v in CLASS_NAMES.items()) + "). Chapter's tree: "
          "Table 3's (if (not L) TURN_L MOVE_F) in A, constrained to a sensor axis 25-35 deg "
          "right of the heading; Table 4's in B, constrained to an actual cross point within "
          "10 deg of the heading."]
    return "\n".join(L) + "\n"


# -- the census (evorobo pursuit census), stored beside its reading's landscape -------------------
CENSUS_DROP = ("per_run",)


def compact_census(res: dict) -> dict:
    """What the study keeps of one case's census: everything but each run's own counts."""
    out = {k: v for k, v in res.items() if k != "sources"}
    out["sources"] = {}
    for name, src in (res.get("sources") or {}).items():
        src = {k: v for k, v in src.items() if k not in CENSUS_DROP}
        if "class_best" in src:
            src["class_best"] = {k: {"rank": e["rank"], "fitness": e["fitness"]}
                                 for k, e in src["class_best"].items()}
        out["sources"][name] = src
    return _round(out)


def reading_of(model: dict) -> str | None:
    """The READINGS name whose motor reading a model is, the rest of it at the defaults."""
    from evorobo.tasks.pursuit.model import Arena
    from evorobo_studies.symmetry.census.analysis import model_of

    base = model_of(Arena(model.get("case", "A"), dt=model.get("dt", 0.05)))
    base.update(_MODEL_DEFAULTS)  # a model lists the readings never tried only off their defaults
    for name, (want, _) in READINGS.items():
        if all(model.get(k, base.get(k)) == (want[k] if k in want else base.get(k))
               for k in set(base) | set(want) | set(model) if k not in ("case", "dt")):
            return name
    return None


def store_census(stored: dict, d: Path, command: str | None = None) -> dict:
    """The stored landscape with a census folder's cases (census_A.json, census_B.json) under
    their reading's `census` (the reading from the census's model)."""
    from evorobo.errors import UserError

    out = json.loads(json.dumps(stored))
    found = False
    for case in ("A", "B"):
        f = Path(d) / f"census_{case}.json"
        if not f.exists():
            continue
        res = json.loads(f.read_text())
        name = reading_of(res.get("model") or {})
        if name is None or name not in out["readings"]:
            raise UserError(f"{f}: its model {res.get('model')} is no stored landscape reading")
        out["readings"][name].setdefault("census", {})[case] = compact_census(res)
        out["readings"][name]["census_command"] = command
        found = True
    if not found:
        raise UserError(f"{d}: no census_A.json or census_B.json")
    return out


def census_md(by_case: dict) -> str:
    """The stored census of a reading (case -> compact census) as its two tables."""
    from evorobo_studies.symmetry.census.summary import basins_md
    from evorobo_studies.symmetry.census.summary import census_md as shares_md

    if not by_case:
        return ""
    return shares_md(by_case) + "\n" + basins_md(by_case)


# -- motor readings -------------------------------------------------------------------------------
def motor_evidence(stored: dict, chapter: dict) -> list[dict]:
    """The rule for moving a motor default, per reading, each case on its own: the chapter's
    constrained robot within FIND_MARGIN of the case's optimum, and the optimum within
    TABLE2_MARGIN of the chapter's Table 2. A default moves only when both cases pass (one
    arena serves both), but a case's evidence stands alone (`cases`)."""
    rows = []
    for name, r in stored["readings"].items():
        cases = r["cases"]
        per, txt = {}, []
        for case in ("A", "B"):
            if case not in cases:
                continue
            c = cases[case]
            opt = c["optimum"]["fitness"]
            rob = (c.get("chapter_robot") or {}).get("constrained") or {}
            f = rob.get("fitness", math.nan)
            t2 = chapter["fitness"][case]
            near, t2ok = finds(f, opt), abs(opt - t2) <= TABLE2_MARGIN * t2
            per[case] = {"robot_near": near, "optimum_near_table2": t2ok,
                         "evidence": near and t2ok}
            txt.append(f"{case}: optimum {opt:.3f} (Table 2 {t2}), chapter's robot {f:.3f} "
                       f"({100 * (f / opt - 1):+.0f} %)")
        if not per:
            continue
        both = all(c in per for c in ("A", "B"))
        rows.append({"reading": name, "what": r["what"], "cases": per,
                     "robots_near": both and all(p["robot_near"] for p in per.values()),
                     "optima_near_table2": both and all(p["optimum_near_table2"]
                                                        for p in per.values()),
                     "moves_default": both and all(p["evidence"] for p in per.values()),
                     "text": "; ".join(txt)})
    return rows


def motor_md(rows: list[dict]) -> str:
    """The motor readings' evidence (`motor_evidence`) as a markdown table, a case a column."""
    def yn(p, k):
        return "–" if p is None else ("yes" if p[k] else "no")

    L = ["| reading | A: chapter's robot within 15 % of the optimum | A: optimum within 25 % of "
         "Table 2 | B: chapter's robot within 15 % of the optimum | B: optimum within 25 % of "
         "Table 2 | evidence to move the default (both cases) | numbers |",
         "|---|---|---|---|---|---|---|"]
    for r in rows:
        a, b = r["cases"].get("A"), r["cases"].get("B")
        L.append(f"| {r['reading']} ({r['what']}) | {yn(a, 'robot_near')} | "
                 f"{yn(a, 'optimum_near_table2')} | {yn(b, 'robot_near')} | "
                 f"{yn(b, 'optimum_near_table2')} | "
                 f"**{'yes' if r['moves_default'] else 'no'}** | {r['text']} |")
    L += ["", "Each case's evidence stands on its own: a reading under which the chapter's robot "
          "of one case is near that case's optimum is that case's evidence, whatever the other "
          "case does; a default moves only when both cases pass."]
    return "\n".join(L) + "\n"


# -- the runs against the landscape ---------------------------------------------------------------
def _tables_morphs(genomes):
    from evorobo.tasks.pursuit.genome import parse_tree, table_of

    tables = np.array([table_of(parse_tree(g["tree"])) for g in genomes], dtype=np.int8)
    return tables, np.array([g["morph"] for g in genomes], dtype=float)


def run_rows(store, name: str, arena, optimum: float, validate_trials: int,
             effort: bool = True) -> list[dict]:
    """Per run of experiment `name`: its best final elite re-measured on the validation trials,
    whether it finds the optimum, and the first generation whose best does (-1: none)."""
    from evorobo_studies.symmetry.landscape.analysis import VALIDATE_SEED, trial_fitness

    el = store.elites(name)
    top = el[el["kind"] == "top"]
    rows = []
    if top.empty:
        return rows
    tables, morphs = _tables_morphs(top["genome"])
    f = trial_fitness(tables, morphs, arena, VALIDATE_SEED, validate_trials,
                      same_errors=True).mean(axis=1)
    top = top.assign(validated=f)
    cache: dict[str, float] = {}
    for run, g in top.groupby("run"):
        best = float(g["validated"].min())
        row = {"run": int(run), "best": best, "found": finds(best, optimum), "first": -1}
        if effort:
            row["first"] = _first_success(el[(el["kind"] == "best") & (el["run"] == run)],
                                          arena, optimum, validate_trials, cache)
        rows.append(row)
    return rows


def _first_success(best, arena, optimum, validate_trials, cache) -> int:
    """The first generation whose stored best is within the margin of the optimum."""
    from evorobo_studies.symmetry.landscape.analysis import VALIDATE_SEED, trial_fitness

    best = best.sort_values("generation")
    keys = [json.dumps(g, sort_keys=True) for g in best["genome"]]
    todo = [k for k in dict.fromkeys(keys) if ("s", k) not in cache]
    if todo:
        t, m = _tables_morphs([json.loads(k) for k in todo])
        f = trial_fitness(t, m, arena, SCREEN_SEED, SCREEN_TRIALS, same_errors=True).mean(1)
        cache.update({("s", k): float(v) for k, v in zip(todo, f)})
    for gen, k in zip(best["generation"], keys):
        if cache[("s", k)] > (1.0 + 2 * FIND_MARGIN) * optimum:
            continue
        if ("v", k) not in cache:
            t, m = _tables_morphs([json.loads(k)])
            cache[("v", k)] = float(trial_fitness(t, m, arena, VALIDATE_SEED, validate_trials,
                                                  same_errors=True).mean())
        if finds(cache[("v", k)], optimum):
            return int(gen)
    return -1


def summarise(rows: list[dict], population: int, generations: int) -> dict:
    """Find rate with its Clopper-Pearson interval, Koza's effort with its interval."""
    from evorobo.stats.effort import effort_interval, minimum_effort
    from evorobo.stats.rates import clopper_pearson

    n = len(rows)
    k = sum(r["found"] for r in rows)
    lo, hi = clopper_pearson(k, n) if n else (math.nan, math.nan)
    first = [r["first"] for r in rows]
    out = {"runs": n, "found": k, "rate": k / n if n else math.nan, "rate_ci": [lo, hi],
           "best_mean": float(np.mean([r["best"] for r in rows])) if n else math.nan,
           "ever": sum(f >= 0 for f in first)}
    if n and any(f >= 0 for f in first):
        e = minimum_effort(first, generations, population)
        out["effort"] = e.effort
        out["effort_generation"] = e.generation
        out["effort_ci"] = list(effort_interval(first, generations, population))
    else:
        out["effort"] = None
        out["effort_ci"] = [math.nan, math.nan]
    return out


def search_results(db, variants: dict, stored_landscape: dict, arena_of) -> dict:
    """variants: name -> {case: experiment name} (noise 0); arena_of(config) -> the Arena an
    experiment ran in (the study's `stored_task(config).arena()`). -> name -> case -> summary."""
    from evorobo.runs.store import Store

    land = stored_landscape["readings"]["default"]["cases"]
    out = {}
    with Store(db, readonly=True) as store:
        configs = store.experiments().set_index("name")["config"].to_dict()
        for name, by_case in variants.items():
            for case, exp in by_case.items():
                if exp not in configs or case not in land:
                    continue
                cfg = configs[exp]
                arena = arena_of(cfg)
                opt = land[case]["optimum"]["fitness"]
                trials = land[case]["budget"]["validate_trials"]
                rows = run_rows(store, exp, arena, opt, trials)
                if not rows:
                    continue
                evo = cfg["evolution"]
                s = summarise(rows, int(evo["population"]), int(evo["generations"]))
                s.update(optimum=opt, rows=rows, experiment=exp)
                out.setdefault(name, {})[case] = s
    return out


def _effort(s) -> str:
    if s.get("effort") is None:
        return "unbounded (no run found it)"
    lo, hi = s["effort_ci"]
    hi_t = "inf" if not math.isfinite(hi) else f"{hi / 1e3:,.0f}k"
    return f"{s['effort'] / 1e3:,.0f}k [{lo / 1e3:,.0f}k, {hi_t}] (gen. {s['effort_generation']})"


def search_md(results: dict) -> str:
    """The search readings against the landscape optimum (`search_results`) as a markdown
    table."""
    L = ["| search reading | case | landscape optimum | runs that find it [CP 95 %] | best "
         "final elite, mean over runs | Koza's effort E [95 %] |", "|---|---|---|---|---|---|"]
    for name, by_case in results.items():
        for case, s in sorted(by_case.items()):
            lo, hi = s["rate_ci"]
            L.append(f"| {name} | {case} | {s['optimum']:.3f} | {s['found']}/{s['runs']} = "
                     f"{100 * s['rate']:.0f} % [{100 * lo:.0f}, {100 * hi:.0f}] | "
                     f"{s['best_mean']:.3f} | {_effort(s)} |")
    L += ["", f"A run finds the optimum when its best final elite, re-measured on the "
          f"landscape's validation trials, is within {100 * FIND_MARGIN:.0f} % of it. Effort: "
          "individuals to process for a 99 % chance of a run that finds it, I(M, i, z), "
          "minimised over the generations (a run's success: the first generation whose best "
          "individual is within 15 %)."]
    return "\n".join(L) + "\n"


# -- causes: evorobo_studies.symmetry.verdicts.causes -------------------------------------------
def elite_means(cases: dict) -> dict:
    """case -> the mean re-measured fitness of the final elites, from a study result's cases."""
    return {c: v["fitness_elites"][0] for c, v in (cases or {}).items()
            if v.get("fitness_elites")}


def redraw(d: Path, elites: dict, chapter: dict) -> str:
    """A landscape folder's figure drawn again from its JSON files (the figure's code may have
    changed since the landscape ran; the numbers do not)."""
    from evorobo_studies.symmetry.landscape.summary import figure

    res = {c: json.loads((d / f"landscape_{c}.json").read_text()) for c in ("A", "B")
           if (d / f"landscape_{c}.json").exists()}
    return figure(res, d / "landscape.png", elites, chapter)


def main(argv: list[str]) -> int:
    """`store DIR...`: write landscape/data/symmetry_landscape.json from landscape folders (their
    figures are drawn again by `python -m evorobo_studies.symmetry.analysis.stored --figures
    DIR...`);
    `census DIR [COMMAND]`: add a census folder (`evorobo pursuit census --out DIR`) to it."""
    from evorobo.errors import UserError

    if len(argv) < 2 or argv[0] not in ("store", "census"):
        print("usage: python -m evorobo_studies.symmetry.search.analysis store DIR [DIR ...]\n"
              "       python -m evorobo_studies.symmetry.search.analysis census DIR [COMMAND]",
              file=sys.stderr)
        return 2
    try:
        if argv[0] == "census":
            old = load()
            if old is None:
                raise UserError(f"no stored landscape at {PATH}")
            out = store_census(old, Path(argv[1]), argv[2] if len(argv) > 2 else None)
        else:
            out = store(argv[1:])
    except (UserError, OSError, ValueError, KeyError) as exc:
        print(f"symmetry_search: {exc}", file=sys.stderr)
        return 2
    PATH.write_text(json.dumps(out, indent=1, default=float) + "\n")
    print(f"wrote {PATH} ({PATH.stat().st_size:,} bytes)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
