"""Causes judged against the model (docs/symmetry-study.md, "Verdicts with a cause").

Each verdict (`verdicts.verdicts`) gets a cause and what would change it, by the written rules of
`CAUSE_RULES`, from the landscape (every class's optimum), the structure census at the chapter's
fitness (`census.py`), the seeded runs and the search readings. The model's reward is judged
against the model and the chapter, never against our GP's mean (`rewarded`):

- **rank**: the best class of the claim's structure, its rank among the 335 classes;
- **margin**: its fitness over the best class of any rival structure, minus 1 (negative: the
  claim's structure is the model's best); rewarded needs at most FIND_MARGIN (15 %);
- **the chapter's own fitness for robots of that kind**: Table 2's elite mean T with the
  kind's share s (Table 6's incidence for Type II, the Type I share for Type I) bounds the
  chapter's robots of that kind to [(T - (1 - s) F_still) / s, T] where the chapter says the kind
  scores better than the others (Type II in B: "Type II obtains better fitness as compared to
  the others"), else to [(T - (1 - s) F_still) / s, (T - (1 - s) F_opt) / s]: the rest of its elites
  no worse than a robot that never moves (F_still) and no better than the model's optimum
  (F_opt). Rewarded needs the kind to reach the upper end; the kind is *over-rewarded* when
  tuned it beats the lower end by more than FIND_MARGIN: the chapter's Table 2 and its share
  cannot then hold together in our model.
"""

from __future__ import annotations

import math

FIND_MARGIN = 0.15
TABLE2_MARGIN = 0.25
KIND_OF = {"type_i": "I", "type_i_forward": "I-forward", "b_symmetry": "II"}
CASE_OF = {"fitter": None, "type_i": "A", "type_i_forward": "A", "b_symmetry": "B",
           "theta_small": "B", "corr": "B", "a_falls": "A", "b_peaks": "B", "structure": None}
SHARE_OF = {"I": ("type_i", "A"), "I-forward": ("type_i", "A"), "II": ("incidence", "B")}
BETTER_THAN_REST = {("II", "B")}  # the chapter says the kind scores better than the others
KIND_NAMES = {"I": "Type I", "I-forward": "forward Type I", "II": "Type II"}
SEARCH_READINGS = ("mut-node", "mut60", "morph-uniform", "mutdepth1")

CAUSE_RULES = {
    "reproduced": "the baseline's verdict is reproduced (decided).",
    "untestable": "the baseline's verdict is undecided or untestable: more runs (the number "
                  "given) or a reading that lifts a floor would decide it; no cause is given.",
    "model": "the model does not reward the claim's robot as the chapter needs: its structure's "
             "best class is more than 15 % behind the best rival structure's, or it cannot reach "
             "the chapter's fitness for robots of that kind (Table 2 with Table 6), or tuned it "
             "beats that fitness by more than 15 % (over-rewarded), or the seeded runs keep it and "
             "tune it more than 25 % better than Table 2, or more than 25 % worse; for the "
             "fitness order, A's optimum is not better than B's.",
    "model or selection": "the model rewards it, but seeded runs lose it: the model or the "
                          "selection.",
    "search": "the model rewards it and there is positive evidence that the search is what "
              "differs: a search reading with at least 10 runs a case reproduces the claim "
              "(decided), or seeded runs keep it at the chapter's fitness (within 25 % of "
              "Table 2), or the baseline's runs keep it to the end once it is present.",
    "open": "the model rewards it but there is no positive evidence for the search; or a claim "
            "the landscape cannot decide (G-P noise, theta_cpa, correlations, structure).",
}


# -- (a) rewarded ---------------------------------------------------------------------------------
def class_best(land_case: dict | None, census_case: dict | None) -> dict:
    """structure -> {"rank" (1 = best), "fitness"}: from the census's classification of the
    landscape's class optima (the five structures), else the landscape's own types (Type I
    not split by behaviour). "I" is the best of either Type I."""
    out = {}
    opt = ((census_case or {}).get("sources") or {}).get("optima") or {}
    if opt.get("class_best"):
        out = {k: {"rank": v["rank"], "fitness": v["fitness"]}
               for k, v in opt["class_best"].items()}
    elif land_case:
        out = {k: {"rank": v["rank"] + 1, "fitness": v["fitness"]}
               for k, v in (land_case.get("class_optima") or {}).items()}
    i = [out[k] for k in ("I-forward", "I-backward") if k in out]
    if i and "I" not in out:
        out["I"] = min(i, key=lambda e: e["fitness"])
    return out


def rivals(kind: str, best: dict) -> list[str]:
    """The structures a kind is compared with: every other one ("I", the better Type I, stands
    for both only where the landscape does not split them by behaviour)."""
    excl = {kind}
    if "I-forward" in best or "I-backward" in best:
        excl.add("I")
    if kind == "I":
        excl |= {"I-forward", "I-backward"}
    return [k for k in best if k not in excl]


def chapter_range(kind: str, case: str, chapter: dict, still: float, optimum: float):
    """[low, high] of the chapter's robots of `kind` (module docstring)."""
    t = chapter["fitness"][case]
    key, c = SHARE_OF[kind]
    s = chapter[key][c]
    low = max(0.0, (t - (1 - s) * still) / s) if math.isfinite(still) else math.nan
    high = t if (kind, case) in BETTER_THAN_REST else (t - (1 - s) * optimum) / s
    return low, high


def rewarded(kind: str, case: str, best: dict, chapter: dict, still: float) -> dict:
    """Rule (a): rank, margin over the best rival structure, the chapter's fitness for robots
    of that kind; `rewarded` and `over` (over-rewarded)."""
    if kind not in best:
        return {"kind": kind, "rewarded": False, "over": False, "rank": None,
                "why": f"no class of {KIND_NAMES[kind]} in the landscape"}
    me = best[kind]
    riv = {k: best[k] for k in rivals(kind, best)}
    rival = min(riv, key=lambda k: riv[k]["fitness"]) if riv else None
    f, fr = me["fitness"], riv[rival]["fitness"] if rival else math.nan
    margin = f / fr - 1 if rival else -1.0
    optimum = min(e["fitness"] for e in best.values())
    lo, hi = chapter_range(kind, case, chapter, still, optimum)
    reach = f <= hi
    over = reach and f < lo / (1 + FIND_MARGIN)
    ok = margin <= FIND_MARGIN and reach
    span = (f"{lo:.3f}-{hi:.3f} (Table 2 with the kind's share)" if math.isfinite(lo) else
            f"at most {hi:.3f} (Table 2 with the kind's share; the lower end needs the fitness "
            "of a robot that never moves, from the census)")
    why = (f"{KIND_NAMES[kind]}'s best class ranks {me['rank']} of 335 at {f:.3f}, "
           f"{100 * margin:+.0f} % against the best rival ({rival} {fr:.3f}); the chapter's "
           f"robots of that kind score {span}")
    return {"kind": kind, "rank": me["rank"], "fitness": f, "rival": rival,
            "rival_fitness": fr, "margin": margin, "chapter_range": [lo, hi],
            "rewarded": bool(ok), "over": bool(ok and over), "why": why}


# -- the seeded test ------------------------------------------------------------------------------
def seeded_outcome(summary: dict | None, case: str, chapter: dict) -> dict | None:
    """The issue's rule for the seeded runs of a case: summary {"runs", "kept_runs",
    "fitness"} (the seeded kind's final elites' mean re-measured fitness). Kept (in at least
    half the runs) and within 25 % of Table 2: search; kept and more than 25 % better or worse
    than Table 2: model; lost: model or selection."""
    if not summary or not summary.get("runs"):
        return None
    t = chapter["fitness"][case]
    kept = summary["kept_runs"] >= summary["runs"] / 2
    f = summary.get("fitness")
    if not kept:
        verdict = "model or selection"
    elif f is not None and abs(f - t) <= TABLE2_MARGIN * t:
        verdict = "search"
    else:
        verdict = "model"
    ftxt = "–" if f is None else f"{f:.3f}"
    return {"outcome": verdict, "why": f"seeded runs keep it in {summary['kept_runs']}/"
                                       f"{summary['runs']} runs, its final elites at {ftxt} "
                                       f"(Table 2 {t})"}


# -- the cause of one verdict ---------------------------------------------------------------------
def cause(row: dict, ctx: dict) -> tuple[str, str, str]:
    """(cause, why, what would change it) of a verdict row by CAUSE_RULES. ctx: "best" {case:
    class_best}, "motor" {reading: {case: class_best}}, "chapter", "still" {case: fitness},
    "seeded" {case: seeded summary}, "present" {case: {structure: {runs, kept}}}. An untestable
    claim about a kind of robot also says what the model alone says of that kind."""
    c, why, change = _cause(row, ctx)
    kind, case = KIND_OF.get(row["key"]), CASE_OF.get(row["key"])
    best = (ctx.get("best") or {}).get(case) if kind else None
    if c == "untestable" and best:
        rw = rewarded(kind, case, best, ctx["chapter"], (ctx.get("still") or {}).get(case,
                                                                                   math.nan))
        said = "over-rewarded" if rw["over"] else "rewarded" if rw["rewarded"] else \
            "not rewarded"
        why += f"; the model alone: {rw['why']} ({said})"
        seeded = seeded_outcome((ctx.get("seeded") or {}).get(case), case, ctx["chapter"]) \
            if kind in ("II", "I-forward") else None
        if seeded:
            why += f"; {seeded['why']}: {seeded['outcome']}"
    return c, why, change


def _cause(row: dict, ctx: dict) -> tuple[str, str, str]:
    key = row["key"]
    by = row.get("by_variant") or {}
    base = by.get("baseline")
    bv = base[1] if base else "no data"
    stat = (base[2] if base and len(base) > 2 else None) or {}
    if bv == "reproduced":
        against = [n for n, v in by.items() if v[1] in ("not reproduced",)]
        return ("reproduced", "reproduced under the baseline",
                f"a reading: decided against under {', '.join(against)}" if against
                else "nothing tried: no decided variant disagrees")
    if bv == "no data":
        if not base:
            return ("untestable", "the baseline's runs are not in this summary",
                    "the baseline's runs (evorobo study symmetry --variant baseline)")
        need = ("the measurement itself: the baseline's runs analysed again, their elites' "
                "behaviour recorded (docs/figures/symmetry/scripts/causes.sh, steps 1 and 4)"
                if key == "type_i_forward" else
                "the noise ratios 0, 25, 50, 75 and 100 % of the baseline" if key in
                ("a_falls", "b_peaks") else "the measurement itself: the baseline's runs "
                                             "analysed again")
        return "untestable", f"the baseline's verdict is no data: {base[0]}", need
    if bv in ("undecided", "untestable"):
        need = stat.get("needed")
        per = " per ratio" if stat.get("per") == "ratio" else ""
        has = (f"the baseline has {stat['runs_total']}, {stat.get('runs', 0)} of them with "
               "symmetric elites" if stat.get("runs_total") is not None
               else f"the baseline has {stat.get('runs', 0)}{per}")
        if stat.get("floor"):
            change = ("a reading that lifts the floor (an incidence above 0 % where the "
                      "trend starts); then " + (f"{need:,} runs{per} would show the chapter's "
                                                 f"effect ({has})" if need else "more runs"))
        elif need:
            change = f"{need:,} runs{per} ({has})"
        else:
            change = "a reading that lifts the floor (no number of runs would do at our values)"
        return "untestable", f"the baseline's verdict is {bv}: {base[0] if base else ''}", change
    case = CASE_OF.get(key)
    chapter = ctx["chapter"]
    if key == "fitter":
        best = ctx["best"]
        a = min(e["fitness"] for e in best["A"].values())
        b = min(e["fitness"] for e in best["B"].values())
        if a >= b:
            return "model", f"A's optimum {a:.3f} is not better than B's {b:.3f}", \
                "a reading under which A's optimum is better than B's"
        return "open", f"A's optimum {a:.3f} is better than B's {b:.3f}", \
            "positive evidence for the search (a search reading or seeded runs)"
    if key not in KIND_OF:
        return "open", "not a claim the landscape can decide", \
            "a reading of the G-P noise or of the cross point, or more runs"
    kind = KIND_OF[key]
    best = (ctx.get("best") or {}).get(case)
    if not best:
        return "open", f"no landscape of case {case}", "the landscape of the case"
    rw = rewarded(kind, case, best, chapter, (ctx.get("still") or {}).get(case, math.nan))
    change = _readings(kind, case, ctx, row.get("by_variant") or {})
    seeded = seeded_outcome((ctx.get("seeded") or {}).get(case), case, chapter) \
        if kind in ("II", "I-forward") else None
    if not rw["rewarded"]:
        extra = f"; {seeded['why']}" if seeded else ""
        return "model", rw["why"] + extra, change
    if rw["over"]:
        return "model", rw["why"] + " (over-rewarded)", change
    if seeded and seeded["outcome"] != "search":
        return seeded["outcome"], rw["why"] + f"; {seeded['why']}", change
    ev = []
    if seeded:
        ev.append(seeded["why"])
    helped = [n for n in SEARCH_READINGS if n in by and by[n][1] == "reproduced"
              and (by[n][2] if len(by[n]) > 2 else {}).get("runs", 0) >= 10]
    if helped:
        ev.append(f"reproduced under {', '.join(helped)}")
    pr = ((ctx.get("present") or {}).get(case) or {}).get(kind)
    if pr and pr["runs"] and pr["kept"] >= pr["runs"] / 2:
        ev.append(f"kept to the end in {pr['kept']}/{pr['runs']} baseline runs once present")
    if ev:
        return "search", rw["why"] + "; " + "; ".join(ev), \
            "a search reading under which most runs reach it"
    return "open", rw["why"] + "; no positive evidence for the search", \
        "seeded runs, a search reading that reproduces it, or runs that keep it once found"


def _readings(kind: str, case: str, ctx: dict, by_variant: dict | None = None) -> str:
    """Rule (g), each case on its own: the stored motor readings under which the kind would be
    rewarded in this case (what to run the GP under); a reading whose GP has run (a variant of
    `by_variant`, the claim's values by variant) is said with what its GP gave."""
    ok, ran = [], []
    for name, cases in (ctx.get("motor") or {}).items():
        best = cases.get(case)
        if name == "default" or not best:
            continue
        rw = rewarded(kind, case, best, ctx["chapter"],
                      (ctx.get("still") or {}).get(case, math.nan))
        if not rw["rewarded"]:
            continue
        got = (by_variant or {}).get(name)
        if got:
            ran.append(f"{name}: {got[0]}, {got[1]}")
        else:
            ok.append(f"{name} ({100 * rw['margin']:+.0f} %)")
    out = []
    if ran:
        out.append("the GP ran under " + "; ".join(ran))
    if ok:
        out.append(f"the GP under {', '.join(ok)}: {KIND_NAMES[kind]} is rewarded in case "
                   f"{case} there")
    if out:
        return "; ".join(out)
    return f"no reading tried rewards {KIND_NAMES[kind]} in case {case}: a model change"


def add_causes(rows: list[dict], ctx: dict) -> list[dict]:
    """The verdict rows with their cause, its reason and what would change it."""
    out = []
    for r in rows:
        c, why, change = cause(r, ctx)
        out.append({**r, "cause": c, "cause_why": why, "change": change})
    return out


def verdicts_md(rows: list[dict], title: str) -> str:
    """The verdict table with its cause and what would change it (rules beside it)."""
    from evorobo_studies.symmetry.verdicts.analysis import CLAIMS, RULES

    L = [title, "", "| claim of the chapter | our value [95 %] (baseline) | verdict | cause | "
         "what would change it |", "|---|---|---|---|---|"]
    for r in rows:
        cause_txt = f"**{r['cause']}**: {r['cause_why']}" if "cause" in r else "–"
        L.append(f"| {r['claim']} | {r['value']} | **{r['verdict']}** | {cause_txt} | "
                 f"{r.get('change', '–')} |")
    L += ["", "Rules:"] + [f"- {CLAIMS[r['key']]}: {RULES[r['key']]}" for r in rows]
    L += ["", "Causes:"] + [f"- {k}: {v}" for k, v in CAUSE_RULES.items()]
    return "\n".join(L) + "\n"


def context(land: dict | None, seeded: dict | None, chapter: dict,
            still: dict | None = None) -> dict:
    """What `cause` reads, from the stored landscape (`search.load()`: every reading's class
    optima, the default reading's census under "census") and the seeded runs ({variant: {case:
    `analysis.seeded_summary`}})."""
    readings = (land or {}).get("readings") or {}
    default = readings.get("default") or {}
    census = default.get("census") or {}
    best = {c: class_best(v, census.get(c)) for c, v in (default.get("cases") or {}).items()}
    motor = {n: {c: class_best(v, (r.get("census") or {}).get(c))
                 for c, v in (r.get("cases") or {}).items()} for n, r in readings.items()}
    st = {c: v["still"] for c, v in census.items() if v.get("still") is not None}
    st.update(still or {})
    present = {c: ((v.get("sources") or {}).get("gp") or {}).get("present")
               for c, v in census.items()}
    from evorobo_studies.symmetry.variants.analysis import DEFAULT_SEEDED

    seeds = {}
    for name, by_case in (seeded or {}).items():
        if name not in DEFAULT_SEEDED:  # another model's seeded test: not the baseline's cause
            continue
        seeds.update({c: s for c, s in by_case.items() if s and s.get("runs")})
    return {"best": best, "motor": motor, "chapter": chapter, "still": st,
            "present": {c: p for c, p in present.items() if p}, "seeded": seeds}
