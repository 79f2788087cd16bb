"""The GP under the readings that reorder case B: does any reading reproduce the chapter?

A reading is the evidence to move a default when, at 20 runs per case, all three hold:
B's Type II incidence reaches 57.5 % within its interval (the upper end at least 0.575), A's
forward Type I (structure and behaviour) reaches 52.5 % within its interval, and the final
elites' re-measured fitness of both cases lies within 25 % of Table 2. No reading meets them:
`nearest` names the reading whose worst criterion comes closest (each criterion's shortfall as a
share of its target), which is what the docs report with what is left to vary.
"""

from __future__ import annotations

import math

FITNESS_TOLERANCE = 0.25  # within 25 % of Table 2's fitness
# the model readings of the study's variants that reorder case B (or were the first model's),
# judged with whatever runs the stored summary holds for them
READINGS = ("pivot", "sd3", "sd5", "walk-target", "heading-axis", "target-drive", "old-model",
            "disc", "range1", "arc50", "back50", "pivot-back50")
TARGETS = {"incidence_B": 0.575, "type_i_forward_A": 0.525}


def _pair(v) -> tuple[float, tuple[float, float]]:
    """(value, (lo, hi)) from a stored [v, [lo, hi]] or None."""
    if not v:
        return math.nan, (math.nan, math.nan)
    value, ci = v
    return float(value), (float(ci[0]), float(ci[1]))


def _claim_stat(claims: dict, key: str) -> tuple[float, tuple[float, float]]:
    c = claims.get(key)
    if not c or len(c) < 3 or not isinstance(c[2], dict):
        return math.nan, (math.nan, math.nan)
    s = c[2]
    ci = s.get("ci") or (math.nan, math.nan)
    return float(s.get("value", math.nan)), (float(ci[0]), float(ci[1]))


def shortfall(hi: float, target: float) -> float:
    """How far an interval's upper end `hi` stays below `target`, as a share of it (0: reached;
    1: no data)."""
    if not math.isfinite(hi):
        return 1.0
    return max(0.0, (target - hi) / target)


def fitness_miss(value: float, table2: float) -> float:
    """How far `value` lies outside Table 2 +- 25 %, as a share of Table 2 (0: inside)."""
    if not math.isfinite(value):
        return 1.0
    return max(0.0, abs(value - table2) / table2 - FITNESS_TOLERANCE)


def judge(name: str, sens: dict, claims: dict, chapter: dict) -> dict:
    """One reading's row: its measures, each criterion met or not, and its worst shortfall."""
    # B's incidence as the verdicts take it (the claim's run-resampled interval), else the
    # sensitivity row's (a stored reading whose claim kept no interval)
    inc, inc_ci = _claim_stat(claims, "b_symmetry")
    if not math.isfinite(inc_ci[1]):
        inc, inc_ci = _pair(sens.get("incidence_B"))
    fwd, fwd_ci = _claim_stat(claims, "type_i_forward")
    fit = {c: _pair(sens.get(f"fit_{c}")) for c in ("A", "B")}
    miss = {
        "incidence_B": shortfall(inc_ci[1], TARGETS["incidence_B"]),
        "type_i_forward_A": shortfall(fwd_ci[1], TARGETS["type_i_forward_A"]),
        "fitness_A": fitness_miss(fit["A"][0], chapter["fitness"]["A"]),
        "fitness_B": fitness_miss(fit["B"][0], chapter["fitness"]["B"]),
    }
    return {"variant": name, "runs": (sens.get("runs_A", 0), sens.get("runs_B", 0)),
            "incidence_B": (inc, inc_ci), "type_i_forward_A": (fwd, fwd_ci),
            "fitness": fit, "miss": miss, "meets": all(v == 0.0 for v in miss.values()),
            "worst": max(miss.values())}


def judge_all(sensitivity: dict, claims: dict, chapter: dict, names) -> dict:
    """{"rows": [judge() of each reading in `names` with a sensitivity row], "meets": names
    meeting every criterion, "nearest": the reading (not the baseline) with the smallest worst
    shortfall, or None}."""
    rows = [judge(n, sensitivity[n], claims.get(n) or {}, chapter)
            for n in names if sensitivity.get(n)]
    readings = [r for r in rows if r["variant"] != "baseline"]
    nearest = min(readings, key=lambda r: (r["worst"], sum(r["miss"].values())), default=None)
    return {"rows": rows, "meets": [r["variant"] for r in readings if r["meets"]],
            "nearest": nearest["variant"] if nearest else None}


def _ci(v, pct: bool) -> str:
    value, (lo, hi) = v
    if not math.isfinite(value):
        return "–"
    if pct:
        return f"{100 * value:.1f} % [{100 * lo:.0f}, {100 * hi:.0f}]"
    return f"{value:.3f} [{lo:.3f}, {hi:.3f}]"


def md(test: dict, chapter: dict) -> str:
    """The table of `judge_all`'s rows and its conclusion."""
    if not test.get("rows"):
        return ""
    L = ["| reading | runs A/B | B: Type II [95 %] | A: forward Type I [95 %] | A: fitness "
         "[95 %] | B: fitness [95 %] | every criterion | worst shortfall |",
         "|---|---|---|---|---|---|---|---|",
         f"| chapter | 20/20 | 57.5 % | 52.5 % | {chapter['fitness']['A']} | "
         f"{chapter['fitness']['B']} | | |"]
    for r in test["rows"]:
        L.append(f"| {r['variant']} | {r['runs'][0]}/{r['runs'][1]} | "
                 f"{_ci(r['incidence_B'], True)} | {_ci(r['type_i_forward_A'], True)} | "
                 f"{_ci(r['fitness']['A'], False)} | {_ci(r['fitness']['B'], False)} | "
                 f"{'yes' if r['meets'] else 'no'} | {100 * r['worst']:.0f} % |")
    met = test["meets"]
    L += ["", "Criteria: B's Type II incidence reaches 57.5 % within its interval, A's forward "
          "Type I reaches 52.5 % within its interval, both cases' final elites (re-measured) "
          "within 25 % of Table 2. Shortfall: how far a criterion's interval end or band stays "
          "from its target, as a share of the target; the worst of the four is shown. "
          "Intervals: percentile bootstrap over runs."]
    if met:
        L.append(f"Meeting every criterion: {', '.join(met)}.")
    elif test.get("nearest"):
        L.append(f"No reading meets every criterion; nearest: {test['nearest']}.")
    return "\n".join(L) + "\n"
