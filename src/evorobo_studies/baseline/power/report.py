"""The powered comparison's result (of the runs `power.analysis` makes): per experiment the
success rate P(M, 50) with its intervals, Koza's effort, the food eaten and the CPU time; the
TOST of evorobo against DEAP, the food compared, the initialisation and crossover crosses
read; its markdown and figure."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np


def _row(label: str, fs, best, cpu, pp) -> dict:
    from evorobo.stats import effort, intervals, rates

    fs = np.asarray(fs, np.int64)
    best = np.asarray(best, np.float64)
    n = len(fs)
    k = int(((fs >= 0) & (fs < pp.generations)).sum())
    e = effort.minimum_effort(fs, pp.generations, pp.population, pp.z)
    e_ci = effort.effort_interval(fs, pp.generations, pp.population, pp.z, pp.level)
    curve = effort.success_curve(fs, pp.generations)
    sd = float(np.std(best, ddof=1)) if n > 1 else math.nan
    _, lo, hi = intervals.mean_t(best.tolist(), pp.level)
    return {"label": label, "runs": n, "successes": k, "rate": k / n,
            "rate_ci": list(rates.beta_posterior(k, n, pp.level, prior="uniform")),
            "rate_ci_clopper_pearson": list(rates.clopper_pearson(k, n, pp.level)),
            "effort": e.effort, "effort_generation": e.generation,
            "effort_ci": [None if x == float("inf") else x for x in e_ci],
            "curve": [None if x != x else float(x) for x in curve.tolist()],
            "food_mean": float(best.mean()), "food_sd": sd,
            "food_mean_ci": [lo, hi] if n > 1 else None,
            "food_median": float(np.median(best)),
            "cpu_seconds_median": float(np.median(cpu)) if len(cpu) else None,
            "cpu_seconds_total": float(np.sum(cpu)) if len(cpu) else None,
            "first_success": fs.tolist(), "best": best.tolist()}


def food_test(a: dict, b: dict, level: float = 0.95) -> dict:
    """Best food of a against b: Mann-Whitney p, the difference of means with its Welch
    interval."""
    from evorobo.stats.compare import mann_whitney
    from evorobo.stats.intervals import welch_difference

    x, y = np.asarray(a["best"]), np.asarray(b["best"])
    d, lo, hi = welch_difference(x, y, level)
    return {"a": a["label"], "b": b["label"], "difference": d, "difference_ci": [lo, hi],
            "mann_whitney_p": mann_whitney(x, y)}


def success_test(a: dict, b: dict, pp) -> dict:
    """P(M, 50) of a against b: the TOST within the margin, the test of equal proportions, and
    the runs a side the TOST would need for 80 % power at their pooled rate."""
    from evorobo.stats import equivalence, rates

    tost = equivalence.tost_two_proportions(a["successes"], a["runs"], b["successes"],
                                            b["runs"], pp.margin, pp.alpha)
    diff = rates.two_proportions(a["successes"], a["runs"], b["successes"], b["runs"],
                                 pp.level)
    pooled = (a["successes"] + b["successes"]) / (a["runs"] + b["runs"])
    needed = (equivalence.tost_runs_needed(pooled, pp.margin, pp.alpha)
              if 0 < pooled < 1 else None)
    return {"a": a["label"], "b": b["label"], "tost": dataclasses.asdict(tost),
            "difference": dataclasses.asdict(diff), "pooled_rate": pooled,
            "runs_needed_each_for_80_percent_power": needed}


def analyse(db: Path, specs: list[dict], dspecs: list[dict], recs: list[dict], pp,
            out: Path) -> dict:
    """Rows of the six experiments (those with runs; `recs` the stored DEAP runs), the tests,
    the figure, the markdown."""
    from evorobo.runs.store import Store
    from evorobo_studies.baseline.analysis import stored_runs

    rows = {}
    with Store(db, readonly=True) as store:
        names = set(store.experiments()["name"])
        for s in specs:
            rows[s["kind"]] = _row(s["label"], *stored_runs(store, db, names, s["name"]), pp)
            rows[s["kind"]]["experiment"] = s["name"]
    for s in dspecs:
        mine = {r["index"]: r for r in recs if r.get("experiment") == s["name"]}
        got = [mine[i] for i in range(s["runs"]) if i in mine]
        if got:
            rows[s["kind"]] = _row(s["label"], [r["first_success"] for r in got],
                                   [r["best"] for r in got], [r["cpu_seconds"] for r in got], pp)
            rows[s["kind"]]["experiment"] = s["name"]
    tests = {}
    if "deap" in rows:
        ours, theirs = rows["evorobo"], rows["deap"]
        m = min(ours["runs"], theirs["runs"])
        same = _row(f"evorobo, first {m} runs", ours["first_success"][:m], ours["best"][:m],
                    [], pp)
        tests["success"] = success_test(same, theirs, pp)
        if ours["runs"] > m:
            tests["success_all_evorobo_runs"] = success_test(ours, theirs, pp)
        tests["food"] = food_test(same, theirs, pp.level)
    pairs = {"evorobo-deapinit vs deap": ("evorobo-deapinit", "deap"),
             "deap-ramped vs evorobo": ("deap-ramped", "evorobo"),
             "evorobo vs evorobo-deapinit": ("evorobo", "evorobo-deapinit"),
             "deap vs deap-ramped": ("deap", "deap-ramped"),
             # DEAP's crossover points in evorobo (`genome.crossover_points = "deap"`)
             "evorobo-deapcx vs deap": ("evorobo-deapcx", "deap"),
             "evorobo-deapcx vs deap-ramped": ("evorobo-deapcx", "deap-ramped"),
             "evorobo-deapboth vs deap": ("evorobo-deapboth", "deap"),
             "evorobo-deapcx vs evorobo": ("evorobo-deapcx", "evorobo"),
             "evorobo-deapboth vs evorobo-deapinit": ("evorobo-deapboth", "evorobo-deapinit")}
    cross = {}
    for key, (a, b) in pairs.items():
        if a in rows and b in rows:
            cross[key] = {"food": food_test(rows[a], rows[b], pp.level),
                          "success": success_test(rows[a], rows[b], pp),
                          "against_deap": a.startswith("deap") != b.startswith("deap")}
    result = {"params": dataclasses.asdict(pp), "rows": rows, "tests": tests, "cross": cross}
    result["reading"] = reading(result)
    result["figures"] = figures(result, out)
    result["markdown"] = markdown(result)
    return result


def reading(res: dict) -> list[str]:
    """What the tests say, in sentences (no claim beyond them: a difference that is not
    significant is not shown to be absent)."""
    out = []
    t = res["tests"]
    if "success" in t and t["success"]["tost"]["p_value"] != t["success"]["tost"]["p_value"]:
        out.append(f"P(M, {res['params']['generations'] - 1}): no run succeeded on either "
                   "side, so the two one-sided tests are undefined (see the Newcombe "
                   "interval).")
    elif "success" in t:
        s = t["success"]["tost"]
        verdict = ("equivalent" if s["equivalent"] else "not shown equivalent")
        out.append(
            f"P(M, {res['params']['generations'] - 1}): {verdict} within "
            f"+-{s['margin']:g} (TOST p = {s['p_value']:.3g}; 90 % interval of the difference "
            f"[{s['ci'][0]:+.3f}, {s['ci'][1]:+.3f}], so these runs establish a margin of "
            f"{s['smallest_margin']:.3f}; power at the pooled rate {s['power_at_pooled']:.2f},"
            f" {t['success']['runs_needed_each_for_80_percent_power']} runs a side for 0.8).")
    if "food" in t:
        f = t["food"]
        said = "differs" if f["mann_whitney_p"] < 0.05 else "no significant difference"
        out.append(f"Food eaten: {said} (difference {f['difference']:+.2f} "
                   f"[{f['difference_ci'][0]:+.2f}, {f['difference_ci'][1]:+.2f}], "
                   f"Mann-Whitney p = {f['mann_whitney_p']:.3g}).")
    c = res["cross"]
    if "food" in t and "evorobo-deapinit vs deap" in c and "deap-ramped vs evorobo" in c:
        sig = [c[k]["food"]["mann_whitney_p"] < 0.05
               for k in ("evorobo-deapinit vs deap", "deap-ramped vs evorobo")]
        if t["food"]["mann_whitney_p"] >= 0.05:
            out.append("With no significant difference in food to explain, the crosses only "
                       "show how much the initialisation moves each system.")
        elif not any(sig):
            out.append("With each system given the other's initialisation the food eaten no "
                       "longer differs significantly: the initialisation accounts for the "
                       "difference.")
        else:
            out.append("With the other's initialisation the food eaten still differs "
                       f"({'evorobo with DEAP init against DEAP' if sig[0] else ''}"
                       f"{' and ' if all(sig) else ''}"
                       f"{'DEAP with evorobo init against evorobo' if sig[1] else ''}): the "
                       "initialisation alone does not account for the difference.")
    if "evorobo-deapcx vs evorobo" in c and "evorobo-deapcx vs deap" in c:
        g = res["params"]["generations"] - 1
        own, dp = c["evorobo-deapcx vs evorobo"], c["evorobo-deapcx vs deap"]
        moved = (own["success"]["difference"]["fisher_p"] < 0.05
                 or own["food"]["mann_whitney_p"] < 0.05)
        still = (dp["success"]["difference"]["fisher_p"] < 0.05
                 or dp["food"]["mann_whitney_p"] < 0.05)
        out.append(
            f"DEAP's crossover points in evorobo: against evorobo's own rule P(M, {g}) "
            f"{_diff(own['success'])}, food {_food(own['food'])}; against DEAP P(M, {g}) "
            f"{_diff(dp['success'])}, food {_food(dp['food'])}; "
            + ("the crossover rule moves evorobo significantly" if moved else
               "the crossover rule does not move evorobo significantly")
            + (", and with it evorobo still differs significantly from DEAP." if still else
               ", and with it evorobo does not differ significantly from DEAP."))
    return out


def _diff(t: dict) -> str:
    d = t["difference"]
    return (f"{d['difference']:+.3f} [{d['difference_ci'][0]:+.3f}, "
            f"{d['difference_ci'][1]:+.3f}] (Fisher p = {d['fisher_p']:.3g})")


def _food(f: dict) -> str:
    return (f"{f['difference']:+.2f} [{f['difference_ci'][0]:+.2f}, "
            f"{f['difference_ci'][1]:+.2f}] (Mann-Whitney p = {f['mann_whitney_p']:.3g})")


def _fmt_e(x) -> str:
    from evorobo_studies.memory.analysis.tables import amount

    return amount(x)


def markdown(res: dict) -> str:
    """`power.md`: the experiments, P(M, i) at the checkpoints, the tests, the reading."""
    pp = res["params"]
    g = pp["generations"] - 1
    lines = [f"Santa Fe, {pp['steps']} steps, population {pp['population']}, "
             f"{pp['generations']} generations, Koza's settings.", "",
             f"| experiment | runs | successes | P(M, {g}) [95 % beta posterior] | "
             "[Clopper-Pearson] | Koza E [CI from P] | i* | food, mean [95 % CI] | median | "
             "CPU s a run (median) |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in res["rows"].values():
        lo, hi = r["rate_ci"]
        cl, ch = r["rate_ci_clopper_pearson"]
        e_lo, e_hi = r["effort_ci"]
        fm = r["food_mean_ci"] or [math.nan, math.nan]
        cpu = "-" if r["cpu_seconds_median"] is None else f"{r['cpu_seconds_median']:.2f}"
        lines.append(
            f"| {r['label']} | {r['runs']} | {r['successes']} | {r['rate']:.3f} "
            f"[{lo:.3f}, {hi:.3f}] | [{cl:.3f}, {ch:.3f}] | {_fmt_e(r['effort'])} "
            f"[{_fmt_e(e_lo)}, {_fmt_e(e_hi)}] | "
            f"{'-' if r['effort_generation'] is None else r['effort_generation']} | "
            f"{r['food_mean']:.1f} [{fm[0]:.1f}, {fm[1]:.1f}] | {r['food_median']:.0f} | {cpu} |")
    cps = pp["checkpoints"]
    lines += ["", "P(M, i):", "", "| experiment | " + " | ".join(f"i = {i}" for i in cps) + " |",
              "|---|" + "---|" * len(cps)]
    for r in res["rows"].values():
        c = r["curve"]
        lines.append(f"| {r['label']} | " + " | ".join(
            f"{c[i]:.3f}" if i < len(c) and c[i] is not None else "-" for i in cps) + " |")
    lines.append("")
    tests = res["tests"]
    for key in ("success", "success_all_evorobo_runs"):
        if key in tests:
            lines.append(_success_line(tests[key], g))
    if "food" in tests:
        lines.append(_food_line(tests["food"]))
    for key, c in res["cross"].items():
        lines.append(f"- {key}: " + _food_line(c["food"], bullet=False) + " "
                     + _diff_line(c["success"], g)
                     + (" " + _tost_line(c["success"]) if c.get("against_deap") else ""))
    lines += [""] + res["reading"]
    return "\n".join(lines) + "\n"


def _success_line(t: dict, g: int) -> str:
    s, d = t["tost"], t["difference"]
    p = "undefined (no success on either side)" if s["p_value"] != s["p_value"] else (
        f"{s['p_value']:.3g}")
    return (f"- P(M, {g}), {t['a']} against {t['b']}: difference {s['difference']:+.3f}; TOST "
            f"within +-{s['margin']:g}: z = {s['z_lower']:.2f} and {s['z_upper']:.2f}, p = {p}"
            f" ({'equivalent' if s['equivalent'] else 'not shown equivalent'}); 90 % Wald "
            f"interval [{s['ci'][0]:+.3f}, {s['ci'][1]:+.3f}], Newcombe "
            f"[{s['newcombe_ci'][0]:+.3f}, {s['newcombe_ci'][1]:+.3f}]; power at the pooled "
            f"rate {t['pooled_rate']:.3f}: "
            f"{s['power_at_pooled']:.2f} ({t['runs_needed_each_for_80_percent_power']} runs a "
            f"side for 0.8); equal proportions: z = {d['z']:.2f}, p = {d['p_value']:.3g}, "
            f"Fisher p = {d['fisher_p']:.3g}.")


def _food_line(f: dict, bullet: bool = True) -> str:
    return (f"{'- ' if bullet else ''}Food, {f['a']} against {f['b']}: difference of means "
            f"{f['difference']:+.2f} [{f['difference_ci'][0]:+.2f}, {f['difference_ci'][1]:+.2f}]"
            f" (Welch), Mann-Whitney p = {f['mann_whitney_p']:.3g}.")


def _diff_line(t: dict, g: int) -> str:
    d = t["difference"]
    return (f"P(M, {g}) difference {d['difference']:+.3f} [{d['difference_ci'][0]:+.3f}, "
            f"{d['difference_ci'][1]:+.3f}] (Newcombe), Fisher p = {d['fisher_p']:.3g}.")


def _tost_line(t: dict) -> str:
    s = t["tost"]
    if s["p_value"] != s["p_value"]:
        return "TOST undefined (no success on either side)."
    return (f"TOST within +-{s['margin']:g}: p = {s['p_value']:.3g} "
            f"({'equivalent' if s['equivalent'] else 'not shown equivalent'}; 90 % interval "
            f"[{s['ci'][0]:+.3f}, {s['ci'][1]:+.3f}]).")


def figures(res: dict, out: Path) -> list[str]:
    """`power_curves.png`: P(M, i) of each experiment, and the distribution of best food."""
    from evorobo.stats import plots

    fig, (ax_p, ax_f) = plots.figure(1, 2, figsize=(11, 4))
    for k, (kind, r) in enumerate(res["rows"].items()):
        ls = "--" if kind.startswith("deap") else "-"
        p = np.asarray([np.nan if x is None else x for x in r["curve"]])
        ax_p.plot(np.arange(len(p)), p, ls, color=f"C{k}",
                  label=f"{r['label']} ({r['successes']}/{r['runs']})")
        food = np.sort(np.asarray(r["best"]))
        ax_f.step(np.r_[food[0], food], np.r_[0.0, np.arange(1, len(food) + 1) / len(food)],
                  ls, where="post", color=f"C{k}",
                  label=f"{r['label']} (mean {r['food_mean']:.1f})")
    ax_p.set(xlabel="generation i", ylabel="P(M, i)",
             title=f"cumulative success, Santa Fe, {res['params']['steps']} steps")
    ax_f.set(xlabel="best food eaten in a run", ylabel="share of runs at or below",
             title="best food per run (empirical CDF)")
    ax_p.set_ylim(bottom=0)
    ax_f.set_ylim(0, 1.02)
    ax_p.legend(fontsize=7)
    ax_f.legend(fontsize=7)
    return [str(plots.save(fig, out / "power_curves.png"))]
