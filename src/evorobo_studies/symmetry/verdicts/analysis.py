"""The verdicts on the chapter's claims (docs/symmetry-study.md, "Verdicts with a cause").

Each claim gets a statistic with a 95 % interval from the elites of one variant's runs and a
verdict by the rule written beside it (`RULES`). The rules follow three principles:

- **A run is one observation.** The elites of one run are near-copies, so every share, mean or
  correlation over elites is taken over runs: a share is the mean of the runs' shares with an
  interval that resamples whole runs; theta_cpa and its correlation with fitness count the runs
  that have symmetric elites (each run's median |theta_cpa| and mean fitness), never the elites.
- **A verdict is decided or it says what it needs.** "reproduced" and "not reproduced" need an
  interval on one side of the rule's line; where it straddles the line the verdict is
  "undecided" with the runs that would decide it (the interval shrinks as 1 / sqrt(runs)), and
  where a floor or a ceiling leaves nothing to measure (an incidence of 0 % that cannot fall,
  a handful of runs with symmetric elites) it is "untestable" with the runs it would need at
  the chapter's effect (95 % two-sided, power 80 %: Cohen's h for shares, Fisher's z for a
  correlation).
- **Type I twice.** By structure (one sensor used: the chapter's definition, 52.5 %) and by
  behaviour (forward toward a target seen ahead, its sensor biased about 30 deg: the chapter's
  typical robot), each with its own verdict (`classify.py`).

Across variants (`verdicts`): the baseline's verdict heads the row; a variant counts with a
weight of its runs when its verdict is decided, and not at all when it is undecided or
untestable; the row "depends on a reading" only when decided variants disagree, listing each
with its runs. Claims a stored variant cannot give (the behaviour of Type I needs its elites
analysed again) are "not measured" there.
"""

from __future__ import annotations

import math

import numpy as np

Z95, Z80 = 1.959964, 0.841621

CLAIMS = {
    "fitter": "Case A is fitter than Case B (0.218 vs 0.278)",
    "type_i": "Type I dominates Case A (52.5 %), by structure (one sensor used)",
    "type_i_forward": "Case A's Type I drives forward toward a target seen ahead, its sensor "
                      "biased about 30 deg (behaviour)",
    "b_symmetry": "Case B tends to functional symmetry (57.5 % vs 10.0 %)",
    "theta_small": "theta_cpa is small in Case B (90 % within 10 deg)",
    "corr": "corr(theta_cpa, F) = 0.38 in Case B",
    "a_falls": "in Case A the incidence falls as G-P noise grows",
    "b_peaks": "in Case B the incidence peaks at a small noise ratio",
    "structure": "structural symmetry indices show no clear symmetry",
}
CHAPTER_VALUE = {"type_i": 0.525, "type_i_forward": 0.525, "b_symmetry": 0.575,
                 "theta_small": 0.90, "corr": 0.38, "a_falls": 0.10}
PEAK_POINTS = 0.10  # the peak the chapter's Table 8 would need to show (it gives no number)
RULES = {
    "fitter": "B - A of the runs' mean re-measured elite fitness (runs resampled; > 0: A "
              "fitter). Reproduced: the interval lies above 0; not reproduced: below 0; "
              "undecided otherwise (with the runs that would decide it).",
    "type_i": "share of A's elites that are Type I by structure (one sensor used, two "
              "actions), the mean of the runs' shares (runs resampled). Reproduced: the "
              "interval holds 52.5 % and excludes half of it; not reproduced: it excludes "
              "52.5 %; undecided otherwise.",
    "type_i_forward": "share of A's elites that are Type I driving forward toward a target seen "
                      "ahead (behaviour), and the mean |visual axis| of their sensor (runs "
                      "resampled). Reproduced: the share's interval holds 52.5 % and excludes "
                      "half of it, and the angle's holds 30 deg; partly: one of the two; not "
                      "reproduced: the share's interval excludes 52.5 % and the angle's 30 deg "
                      "(or there is no forward Type I); undecided otherwise.",
    "b_symmetry": "incidence of functional symmetry in B (the mean of the runs' shares) and B - "
                  "A. Reproduced: B's interval holds 57.5 % and excludes half of it, and the "
                  "difference's lies above 0; not reproduced: B's interval excludes 57.5 %; "
                  "undecided otherwise.",
    "theta_small": "share of B's runs with symmetric elites whose median |theta_cpa| is within "
                   "10 deg (Clopper-Pearson over those runs). Reproduced: the interval holds 90 % "
                   "and excludes 45 %; not reproduced: it excludes 90 %; untestable otherwise "
                   "(too few runs with symmetric elites: the runs needed for 5 such runs).",
    "corr": "corr(|theta_cpa|, F) over B's runs with symmetric elites (each run's median angle "
            "and mean fitness; Fisher's z interval). Reproduced: the interval lies above 0 and "
            "holds 0.38; not reproduced: it excludes 0.38; untestable otherwise (the runs "
            "needed to detect 0.38 with power 80 %).",
    "a_falls": "least-squares slope of A's incidence on the noise ratio, points per 100 % "
               "(runs resampled in every cell). Untestable when A's incidence at noise 0 is 0 % "
               "(a floor: nothing to fall), with the runs per ratio that would show a fall from "
               "the chapter's 10 % to 0; reproduced: the interval lies below 0; not reproduced: "
               "above 0; undecided otherwise.",
    "b_peaks": "B's incidence at the better of 25 % and 50 % minus the larger of 0 % and 100 % "
               "(runs resampled). Untestable when no cell has more than one run with symmetric "
               "elites (a floor), with the runs per ratio that would show a 10-point peak over "
               "B's incidence at noise 0; reproduced: the interval lies above 0; not "
               "reproduced: below 0; undecided otherwise.",
    "structure": "mean structural indices of A's and B's elites against a random pair of "
                 "sensors (30, 16.7, 60 deg), runs resampled. Clear structural symmetry: an "
                 "index's interval lies below half the random value. Reproduced (no clear "
                 "symmetry): in no index of either case; partly: in one or two of the six; not "
                 "reproduced: in more.",
}
RANDOM_INDEX = (30.0, 50.0 / 3.0, 60.0)  # E|X - Y| of two uniform genes: range / 3
DECIDED = ("reproduced", "not reproduced", "partly")


# -- statistics over runs -------------------------------------------------------------------------
def boot(stat, *samples, reps: int = 1000, seed: int = 0):
    """95 % percentile interval of stat(*samples), resampling whole runs within each sample."""
    from evorobo.stats.intervals import run_bootstrap

    return run_bootstrap(stat, *samples, reps=reps, seed=seed)


def by_run(rows) -> dict:
    """run -> its rows (the elites of one run: one observation)."""
    out: dict = {}
    for r in rows:
        out.setdefault(r["run"], []).append(r)
    return out


def run_share(pred):
    """A statistic: the mean over runs of each run's share of rows for which `pred` holds."""
    def f(rows):
        runs = by_run(rows)
        return float(np.mean([np.mean([bool(pred(r)) for r in rs]) for rs in runs.values()])) \
            if runs else math.nan
    return f


def run_mean(key, pred=None):
    """A statistic: the mean over runs of each run's mean of `key` (rows with `pred`)."""
    def f(rows):
        vals = []
        for rs in by_run(rows).values():
            v = [r[key] for r in rs if r.get(key) is not None and (pred is None or pred(r))]
            if v:
                vals.append(float(np.mean(v)))
        return float(np.mean(vals)) if vals else math.nan
    return f


def sym_runs(rows) -> list[tuple[float, float]]:
    """(median |theta_cpa|, mean fitness) of each run with symmetric elites."""
    out = []
    for rs in by_run(rows).values():
        s = [r for r in rs if r["symmetric"] and r.get("theta_cpa") is not None]
        if s:
            out.append((float(np.median([abs(r["theta_cpa"]) for r in s])),
                        float(np.mean([r["fitness"] for r in s]))))
    return out


def fisher_ci(r: float, n: int) -> tuple[float, float]:
    """95 % interval of a correlation r over n units (Fisher's z); NaN below 4 units."""
    if n < 4 or not math.isfinite(r) or abs(r) >= 1:
        return (math.nan, math.nan)
    z, h = math.atanh(r), Z95 / math.sqrt(n - 3)
    return (math.tanh(z - h), math.tanh(z + h))


def runs_for_share(p1: float, p2: float) -> int | None:
    """Runs per group to tell shares p1 and p2 apart (Cohen's h, 95 % two-sided, power 80 %)."""
    h = abs(2 * math.asin(math.sqrt(p1)) - 2 * math.asin(math.sqrt(p2)))
    return None if h == 0 else math.ceil(((Z95 + Z80) / h) ** 2)


def runs_for_corr(r: float) -> int:
    """Units to detect a correlation r (Fisher's z, 95 % two-sided, power 80 %)."""
    return math.ceil(((Z95 + Z80) / math.atanh(r)) ** 2 + 3)


def runs_to_decide(n: int, ci, value: float, line: float) -> int | None:
    """Runs at which an interval of the same shape, shrinking as 1 / sqrt(runs), would no longer
    hold `line` (None: the estimate lies on the line)."""
    half = (ci[1] - ci[0]) / 2
    gap = abs(value - line)
    if not (math.isfinite(half) and gap > 0 and n > 0):
        return None
    return max(n + 1, math.ceil(n * (half / gap) ** 2))


def cp(k: int, n: int):
    """Clopper-Pearson 95 % interval of k of n (NaN for n = 0)."""
    from evorobo.stats.rates import clopper_pearson

    return (math.nan, math.nan) if n == 0 else tuple(float(x) for x in clopper_pearson(k, n))


def _inside(ci, x) -> bool:
    return ci[0] == ci[0] and ci[0] <= x <= ci[1]


def stat(value, ci, runs, needed=None, **kw) -> dict:
    """A claim's statistic: value, interval, runs (units) and the runs needed to decide."""
    return {"value": value, "ci": [float(ci[0]), float(ci[1])], "runs": int(runs),
            "needed": needed, **kw}


def share_verdict(v, ci, n, c) -> tuple[str, int | None]:
    """A share against the chapter's value c: reproduced when the interval holds c and excludes
    c / 2, not reproduced when it excludes c, undecided otherwise (with the runs to decide)."""
    if not _inside(ci, c):
        return "not reproduced", None
    if ci[0] > c / 2:
        return "reproduced", None
    return "undecided", runs_to_decide(n, ci, v, c / 2)


def line_verdict(v, ci, n, up: bool) -> tuple[str, int | None]:
    """A statistic against 0: reproduced when the interval lies on the claim's side (above 0
    with `up`), not reproduced on the other, undecided otherwise."""
    if ci[0] != ci[0]:
        return "undecided", None
    if (ci[0] > 0) if up else (ci[1] < 0):
        return "reproduced", None
    if (ci[1] < 0) if up else (ci[0] > 0):
        return "not reproduced", None
    return "undecided", runs_to_decide(n, ci, v, 0.0)


def _pct(ci) -> str:
    return f"[{100 * ci[0]:.0f}, {100 * ci[1]:.0f}]"


# -- the claims of one variant --------------------------------------------------------------------
def claim_values(zero: dict, noise: dict) -> dict:
    """claim -> (value text, verdict, stat) from noise-0 rows {case: rows} and noise rows {case:
    {ratio: rows}} of one variant (rows with run, fitness, kind, forward, bias, symmetric,
    theta_cpa, indices)."""
    out = {}
    a, b = zero.get("A") or [], zero.get("B") or []
    na, nb = len(by_run(a)), len(by_run(b))
    if a and b:
        fit = run_mean("fitness")

        def dfit(ra, rb):
            return fit(rb) - fit(ra)
        v, ci = dfit(a, b), boot(dfit, a, b)
        verdict, need = line_verdict(v, ci, min(na, nb), up=True)
        out["fitter"] = (f"B - A = {v:+.3f} [{ci[0]:+.3f}, {ci[1]:+.3f}] (A {fit(a):.3f}, "
                         f"B {fit(b):.3f})", verdict, stat(v, ci, min(na, nb), need))
        sym = run_share(lambda r: r["symmetric"])

        def d(ra, rb):
            return sym(rb) - sym(ra)
        dv, dci = d(a, b), boot(d, a, b)
        v, ci = sym(b), boot(sym, b)
        verdict, need = share_verdict(v, ci, nb, CHAPTER_VALUE["b_symmetry"])
        if verdict == "reproduced" and not dci[0] > 0:
            verdict, need = "undecided", runs_to_decide(min(na, nb), dci, dv, 0.0)
        out["b_symmetry"] = (f"B {100 * v:.1f} % {_pct(ci)}, B - A {100 * dv:+.1f} "
                             f"[{100 * dci[0]:+.0f}, {100 * dci[1]:+.0f}] points", verdict,
                             stat(v, ci, nb, need, diff=dv, diff_ci=list(dci)))
    if a:
        out["type_i"] = _type_i(a, na)
        out["type_i_forward"] = _type_i_forward(a, na)
    if b:
        out["theta_small"], out["corr"] = _theta(b, nb)
    out.update(_noise(noise))
    if a or b:
        out["structure"] = _structure(a, b)
    return out


def _type_i(a, n):
    share = run_share(lambda r: r["kind"] == "I")
    v, ci = share(a), boot(share, a)
    verdict, need = share_verdict(v, ci, n, CHAPTER_VALUE["type_i"])
    return (f"{100 * v:.1f} % {_pct(ci)} (structure)", verdict, stat(v, ci, n, need))


def _type_i_forward(a, n):
    if any("forward" not in r for r in a):
        return ("not measured (the elites' behaviour was not recorded)", "no data",
                stat(math.nan, (math.nan, math.nan), n))
    fwd = run_share(lambda r: r["kind"] == "I" and bool(r["forward"]))
    v, ci = fwd(a), boot(fwd, a)
    s_verdict, need = share_verdict(v, ci, n, CHAPTER_VALUE["type_i_forward"])
    bias = run_mean("bias", lambda r: r["kind"] == "I" and bool(r["forward"]))

    def absbias(rows):
        return bias([{**r, "bias": None if r.get("bias") is None else abs(r["bias"])}
                     for r in rows])
    bv = absbias(a)
    bci = boot(absbias, a) if bv == bv else (math.nan, math.nan)
    b_ok = _inside(bci, 30.0)
    if s_verdict == "reproduced":
        verdict = "reproduced" if b_ok else "partly"
    elif s_verdict == "not reproduced":
        verdict = "partly" if b_ok else "not reproduced"
    else:
        verdict = "undecided"
    btxt = "no forward Type I" if bv != bv else f"bias {bv:.0f} deg [{bci[0]:.0f}, {bci[1]:.0f}]"
    return (f"{100 * v:.1f} % {_pct(ci)} forward, {btxt}", verdict,
            stat(v, ci, n, need, bias=bv, bias_ci=list(bci)))


def _theta(b, n):
    runs = sym_runs(b)
    k = sum(t <= 10 for t, _ in runs)
    m = len(runs)
    need_units = 5  # all within 10 deg: Clopper-Pearson's lower end above 45 % from 5 runs
    if m == 0:
        none = ("no run with symmetric elites", "untestable",
                stat(math.nan, (math.nan, math.nan), 0, None, runs_total=n))
        return none, none
    v, ci = k / m, cp(k, m)
    needed = math.ceil(need_units * n / m)  # at the baseline's share of runs with symmetry
    if not _inside(ci, 0.90):
        verdict, need = "not reproduced", None
    elif ci[0] > 0.45:
        verdict, need = "reproduced", None
    else:
        verdict, need = "untestable", needed
    theta = (f"{k}/{m} runs = {100 * v:.0f} % {_pct(ci)} (runs with symmetric elites, of {n})",
             verdict, stat(v, ci, m, need, runs_total=n))
    need_c = runs_for_corr(CHAPTER_VALUE["corr"])
    if m < 4:
        corr = (f"{m} run(s) with symmetric elites: no correlation over runs", "untestable",
                stat(math.nan, (math.nan, math.nan), m, math.ceil(need_c * n / m),
                     runs_total=n))
        return theta, corr
    t, f = np.array(runs).T
    r = float(np.corrcoef(t, f)[0, 1]) if t.std() > 0 and f.std() > 0 else math.nan
    rci = fisher_ci(r, m)
    if r != r:
        verdict, need = "untestable", math.ceil(need_c * n / m)
    elif rci[0] > 0 and _inside(rci, 0.38):
        verdict, need = "reproduced", None
    elif not _inside(rci, 0.38):
        verdict, need = "not reproduced", None
    else:
        verdict, need = "untestable", math.ceil(need_c * n / m)
    corr = (f"{r:.2f} [{rci[0]:.2f}, {rci[1]:.2f}] over {m} runs", verdict,
            stat(r, rci, m, need, runs_total=n))
    return theta, corr


def _slope(cells: dict, pred):
    xs = sorted(cells)

    def f(*samples):
        ys = [run_share(pred)(s) for s in samples]
        return float(np.polyfit(xs, ys, 1)[0]) * 100.0
    return f, [cells[x] for x in xs]


def _noise(noise: dict) -> dict:
    out = {}
    na, nb = noise.get("A") or {}, noise.get("B") or {}
    sym = run_share(lambda r: r["symmetric"])

    def sym_run_count(rows):
        return sum(any(r["symmetric"] for r in rs) for rs in by_run(rows).values())
    if len(na) >= 3:
        runs = min(len(by_run(c)) for c in na.values())
        if 0 in na and sym_run_count(na[0]) == 0:
            need = runs_for_share(CHAPTER_VALUE["a_falls"], 0.0)
            out["a_falls"] = ("A's incidence is 0 % at noise 0: nothing to fall (a floor)",
                              "untestable", stat(0.0, (0.0, 0.0), runs, need, per="ratio",
                                                 floor=True))
        else:
            f, samples = _slope(na, lambda r: r["symmetric"])
            v, ci = f(*samples), boot(f, *samples)
            verdict, need = line_verdict(v, ci, runs, up=False)
            out["a_falls"] = (f"slope {v:+.1f} [{ci[0]:+.1f}, {ci[1]:+.1f}] points per 100 % "
                              f"({len(na)} ratios)", verdict, stat(v, ci, runs, need,
                                                                   per="ratio"))
    elif na:
        out["a_falls"] = (f"{len(na)} noise ratio(s) stored", "no data",
                          stat(math.nan, (math.nan, math.nan), 0))
    if all(x in nb for x in (0, 25, 50, 100)):
        runs = min(len(by_run(nb[x])) for x in (0, 25, 50, 100))
        if max(sym_run_count(c) for c in nb.values()) <= 1:
            p0 = sym(nb[0])
            need = runs_for_share(min(1.0, p0 + PEAK_POINTS), p0)
            out["b_peaks"] = ("at most one run with symmetric elites in any cell (a floor)",
                              "untestable", stat(p0, (math.nan, math.nan), runs, need,
                                                 per="ratio", floor=True))
        else:
            def peak(c0, c25, c50, c100):
                return max(sym(c25), sym(c50)) - max(sym(c0), sym(c100))
            cells = [nb[0], nb[25], nb[50], nb[100]]
            v, ci = peak(*cells), boot(peak, *cells)
            verdict, need = line_verdict(v, ci, runs, up=True)
            out["b_peaks"] = (f"{100 * v:+.1f} [{100 * ci[0]:+.0f}, {100 * ci[1]:+.0f}] points",
                              verdict, stat(v, ci, runs, need, per="ratio"))
    elif nb:
        out["b_peaks"] = ("needs the ratios 0, 25, 50 and 100 %", "no data",
                          stat(math.nan, (math.nan, math.nan), 0))
    return out


def _structure(a, b):
    clear, texts, runs = 0, [], []
    for case, rows in (("A", a), ("B", b)):
        if not rows:
            continue
        runs.append(len(by_run(rows)))
        parts = []
        for j, rand in enumerate(RANDOM_INDEX):
            f = (lambda jj: lambda rr: float(np.mean([r["indices"][jj] for r in rr])))(j)
            v, ci = f(rows), boot(f, rows)
            clear += ci[1] == ci[1] and ci[1] < rand / 2
            parts.append(f"{v:.0f} [{ci[0]:.0f}, {ci[1]:.0f}]")
        texts.append(f"{case}: " + ", ".join(parts))
    verdict = "reproduced" if clear == 0 else "partly" if clear <= 2 else "not reproduced"
    return ("; ".join(texts) + " deg (random pair: 30, 17, 60)", verdict,
            stat(float(clear), (clear, clear), min(runs)))


# -- across variants ------------------------------------------------------------------------------
def verdicts(by_variant: dict, baseline: str = "baseline") -> list[dict]:
    """by_variant: name -> claim_values(); one row per claim: the baseline's value and verdict;
    "depends on a reading" only when decided variants disagree, each named with its runs (a
    variant's weight); undecided and untestable variants are named apart and weigh nothing."""
    rows = []
    for key, claim in CLAIMS.items():
        have = {n: tuple(v[key]) for n, v in by_variant.items() if key in v}
        base = have.get(baseline)
        value = base[0] if base else "not measured"
        decided = {n: v for n, v in have.items() if v[1] in DECIDED}
        weight: dict[str, int] = {}
        names: dict[str, list[str]] = {}
        for n, v in decided.items():
            runs = (v[2] if len(v) > 2 else {}).get("runs", 0)
            weight[v[1]] = weight.get(v[1], 0) + runs
            names.setdefault(v[1], []).append(f"{n} ({runs})")
        undecided = sorted(n for n, v in have.items() if v[1] in ("undecided", "untestable"))
        head = base[1] if base else "no data"
        if len(weight) > 1:
            order = sorted(weight, key=lambda k: -weight[k])
            verdict = "depends on a reading: " + "; ".join(
                f"{k} under {', '.join(sorted(names[k]))}" for k in order)
        else:
            verdict = head
        if undecided and len(have) > 1:
            verdict += f" (undecided or untestable under {', '.join(undecided)})"
        rows.append({"claim": claim, "key": key, "value": value, "verdict": verdict,
                     "base_verdict": head, "rule": RULES[key], "weights": weight,
                     "by_variant": have})
    return rows


def verdicts_md(rows: list[dict], title: str) -> str:
    """The verdict rows (`verdicts`) as a markdown table titled `title`, with their rules."""
    L = [title, "", "| claim of the chapter | our value [95 %] (baseline) | verdict |",
         "|---|---|---|"]
    for r in rows:
        L.append(f"| {r['claim']} | {r['value']} | **{r['verdict']}** |")
    L += ["", "Rules:"] + [f"- {CLAIMS[r['key']]}: {RULES[r['key']]}" for r in rows]
    return "\n".join(L) + "\n"
