"""The verdicts of stored variants under the new rules (`verdicts.py`): the full study's stored
summary keeps each variant's claim texts and its sensitivity row (values with run-resampled
intervals and the runs per case), not its elites, so what needs the elites (Type I's behaviour,
the runs with symmetric elites, a correlation over runs) is "not measured" or bounded here."""

from __future__ import annotations

import math
import re

from evorobo_studies.symmetry.verdicts.analysis import (
    CHAPTER_VALUE,
    PEAK_POINTS,
    _inside,
    _pct,
    cp,
    line_verdict,
    runs_for_corr,
    runs_for_share,
    share_verdict,
    stat,
)

NUM = r"([+-]?\d+(?:\.\d+)?)"
CORR_NOTE = " (stored: the correlation over runs was not recorded)"
FLOOR_NOTE = " (incidence at most one run's worth per cell: a floor)"
NOTES = (CORR_NOTE, FLOOR_NOTE)
CI = NUM + r"\s*\[" + NUM + r",\s*" + NUM + r"\]"


def _parse(text: str, after: str = ""):
    m = re.search(re.escape(after) + r".*?" + CI if after else CI, text or "")
    return tuple(float(x) for x in m.groups()) if m else None


def from_stored(key: str, old: tuple, sens: dict, chapter_b0: float | None = None):
    """A stored variant's claim under the new rules, from its old claim (value text, verdict)
    and its sensitivity row (values with their run-resampled intervals, runs per case). The
    variant's elites are not at hand, so what needs them (Type I's behaviour, the runs with
    symmetric elites) is "not measured" or bounded."""
    text = old[0]
    for note in NOTES:  # the notes an earlier merge added: each added once again below
        text = text.replace(note, "")
    sens = sens or {}
    ra, rb = sens.get("runs_A", 0), sens.get("runs_B", 0)
    if old[1] == "no data" and key in ("a_falls", "b_peaks"):  # ratios missing: still none
        return (text, "no data", stat(math.nan, (math.nan, math.nan), 0))
    if key == "fitter":
        p = _parse(text, "B - A =")
        if not p:
            return None
        verdict, need = line_verdict(p[0], p[1:], min(ra, rb), up=True)
        return (text, verdict, stat(p[0], p[1:], min(ra, rb), need))
    if key == "type_i" and sens.get("type_i_A"):
        v, ci = sens["type_i_A"][0], sens["type_i_A"][1]
        verdict, need = share_verdict(v, ci, ra, CHAPTER_VALUE["type_i"])
        return (f"{100 * v:.1f} % {_pct(ci)} (structure)", verdict, stat(v, ci, ra, need))
    if key == "type_i_forward":
        return ("not measured (stored variant: its elites' behaviour was not recorded)",
                "no data", stat(math.nan, (math.nan, math.nan), ra))
    if key == "b_symmetry" and sens.get("incidence_B"):
        v, ci = sens["incidence_B"][0], sens["incidence_B"][1]
        d = _parse(text, "B - A")
        verdict, need = share_verdict(v, ci, rb, CHAPTER_VALUE["b_symmetry"])
        if verdict == "reproduced" and not (d and d[1] > 0):
            verdict = "undecided"
        return (text, verdict, stat(v, ci, rb, need))
    if key == "theta_small" and sens.get("within10_B"):
        v, _, n = sens["within10_B"]
        if not n:
            return ("no symmetric elite", "untestable", stat(math.nan, (math.nan, math.nan), 0))
        lo_runs, hi_runs = math.ceil(n / 10), min(n, rb)
        got = {share_verdict_runs(v, m) for m in (lo_runs, hi_runs)}
        verdict = got.pop() if len(got) == 1 else "untestable"
        need = math.ceil(5 * rb / lo_runs) if verdict == "untestable" else None
        return (f"{100 * v:.0f} % of {n} symmetric elites from {lo_runs}-{hi_runs} runs "
                "(stored: runs not recorded)", verdict,
                stat(v, (math.nan, math.nan), lo_runs, need, runs_total=rb))
    if key == "corr":
        n = (sens.get("within10_B") or [None, None, 0])[2]
        lo_runs = math.ceil(n / 10) if n else 0  # runs with symmetric elites: at least n / 10
        need = math.ceil(runs_for_corr(CHAPTER_VALUE["corr"]) * rb / lo_runs) \
            if lo_runs and rb else None  # at most this many at the variant's share of them
        return (text + CORR_NOTE, "untestable",
                stat(math.nan, (math.nan, math.nan), lo_runs, need, runs_total=rb))
    if key in ("a_falls", "b_peaks"):
        p = _parse(text)
        if key == "a_falls":  # every stored G-P reading's noise-0 runs are the baseline's: 0 %
            return ("A's incidence is 0 % at noise 0: nothing to fall (a floor)", "untestable",
                    stat(0.0, (0.0, 0.0), ra, runs_for_share(CHAPTER_VALUE["a_falls"], 0.0),
                         per="ratio", floor=True))
        if not p or p[1] <= 0 <= p[2]:
            p0 = chapter_b0 or 0.0
            return (text + FLOOR_NOTE,
                    "untestable", stat(p0, (math.nan, math.nan), rb,
                                       runs_for_share(min(1.0, p0 + PEAK_POINTS), p0),
                                       per="ratio", floor=True))
        verdict, need = line_verdict(p[0], p[1:], rb, up=True)
        return (text, verdict, stat(p[0], p[1:], rb, need, per="ratio"))
    if key == "structure":
        return (text, old[1], stat(math.nan, (math.nan, math.nan), min(ra, rb) or ra or rb))
    return None


def share_verdict_runs(v: float, m: int) -> str:
    """theta_small's verdict for a share v over m runs (Clopper-Pearson)."""
    k = round(v * m)
    ci = cp(k, m)
    if not _inside(ci, 0.90):
        return "not reproduced"
    return "reproduced" if ci[0] > 0.45 else "untestable"
