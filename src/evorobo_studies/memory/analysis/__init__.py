"""The memory study's analysis: from the stored runs to one JSON-able result per preset (per
trail and structure: success rate, Koza's effort E and Kim's Eq. 1 effort with intervals, Lee's
cost, best fitness, the fitness-beta model; the pairwise significance matrices; the answer;
the figures), and the files it is written as (`summary.json`, `report.md`)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

from evorobo.options import dumps
from evorobo_studies.memory.analysis.figures import figures
from evorobo_studies.memory.analysis.tables import (
    amount,
    matrix_markdown,
    report_markdown,
    table_markdown,
)
from evorobo_studies.memory.presets import MemoryParams


def analyse(db: Path, specs: list[dict], params: MemoryParams, out: Path) -> dict:
    """Tables, significance matrices, figures and the answer, from the stored runs."""
    import numpy as np

    from evorobo.errors import UserError
    from evorobo.runs.store import Store
    from evorobo.stats import beta_model, compare, effort, summary

    trails = []
    with Store(db, readonly=True) as store:
        configs = store.experiments().set_index("name")["config"]
        names = set(configs.index)
        missing = [s["name"] for s in specs if s["name"] not in names]
        if missing:
            raise UserError(f"{db}: the memory study's experiments are not there yet "
                            f"(missing {missing[0]}{' and others' if len(missing) > 1 else ''})")
        for trail, steps in params.trails:
            rows = []
            for s in (s for s in specs if s["trail"] == trail):
                runs = store.runs(s["name"])
                st = summary.summarise(s["name"], runs, configs[s["name"]], params.z, params.level,
                                       bootstrap=params.bootstrap)
                done = runs[runs["status"] == "done"]
                best = done["best_fitness"].to_numpy(np.float64)
                fs = done["first_success_generation"]
                x = beta_model.normalise(best, 0.0, float(s["food"]))
                rng = np.random.default_rng(summary.BOOTSTRAP_SEED)
                kim = beta_model.success_probability(x, (s["food"] - 0.5) / s["food"], rng,
                                                     params.level, resamples=params.bootstrap)
                fs_arr = np.where(fs.isna(), -1, fs.fillna(-1)).astype(np.int64)
                kim_e = effort.kim_effort(fs_arr, st["generation_indices"], st["population"],
                                          params.z)
                rows.append({**st, "label": s["label"], "states": s["states"],
                             "kim_effort": kim_e.minimum, "kim_effort_generation": kim_e.generation,
                             "kim_effort_final": kim_e.final,
                             "best": best.tolist(), "normalised": x.tolist(),
                             "first_success": np.where(fs.isna(), -1, fs.fillna(-1))
                             .astype(int).tolist(),
                             "kim": {"probability": kim.probability, "ci": [kim.low, kim.high],
                                     "a": kim.fit.a, "b": kim.fit.b, "method": kim.fit.method,
                                     "squeezed": kim.fit.squeezed, "note": kim.reason}})
            pw = compare.pairwise([r["label"] for r in rows], [r["successes"] for r in rows],
                                  [r["runs"] for r in rows], [r["best"] for r in rows])
            food = next(s["food"] for s in specs if s["trail"] == trail)
            trails.append({"trail": trail, "steps": steps, "food": food, "rows": rows,
                           "pairwise": _pairwise_json(pw)})
    for t in trails:
        t["table_md"] = table_markdown(t["rows"])
        t["matrix_md"] = matrix_markdown(t["pairwise"])
    result = {"params": _params_json(params), "budget_per_run": params.budget,
              "trails": trails}
    result["answer"] = answer(trails, params)
    result["figures"] = figures(trails, params, out)
    return result


def _pairwise_json(pw) -> dict:
    def m(a):
        return [[None if v != v else float(v) for v in row] for row in a]

    return {"names": pw.names, "fisher": m(pw.fisher), "fisher_holm": m(pw.fisher_holm),
            "mann_whitney": m(pw.mann_whitney), "mann_whitney_holm": m(pw.mann_whitney_holm),
            "prob_greater": m(pw.prob_greater), "level": pw.level}


def _params_json(params: MemoryParams) -> dict:
    d = dataclasses.asdict(params)
    d["trails"] = [list(t) for t in params.trails]
    d["states"] = list(params.states)
    return d




def answer(trails: list[dict], params: MemoryParams) -> list[str]:
    """The study's answer, one sentence per finding, with the numbers behind it."""
    out = []
    for t in trails:
        rows = t["rows"]
        pw = t["pairwise"]
        names = pw["names"]
        fsm = [r for r in rows if r["states"] is not None]
        gp = next((r for r in rows if r["states"] is None), None)
        head = f"{t['trail']} ({t['steps']} steps):"
        solved = [r for r in fsm if r["successes"] > 0]
        if not solved:
            out.append(f"{head} no FSM of {fsm[0]['states']}..{fsm[-1]['states']} states solved "
                       f"the trail in {fsm[0]['runs']} runs each at this budget.")
        else:
            first = solved[0]
            best = max(fsm, key=lambda r: (r["success_rate"], -r["states"]))
            bi = names.index(best["label"])
            same = [r for r in fsm if r is best or (
                pw["fisher_holm"][names.index(r["label"])][bi] is not None
                and pw["fisher_holm"][names.index(r["label"])][bi] >= pw["level"])]
            fewest = min(same, key=lambda r: r["states"])
            out.append(
                f"{head} the fewest states that solve it at least once: {first['states']} "
                f"({first['successes']}/{first['runs']}). The best FSM is {best['label']} "
                f"(success {best['success_rate']:.2f} "
                f"[{best['success_rate_ci'][0]:.2f}, {best['success_rate_ci'][1]:.2f}], "
                f"E = {amount(best['effort'])}); the fewest states not significantly worse than it "
                f"(Fisher, Holm, {pw['level']}): {fewest['states']} "
                f"(success {fewest['success_rate']:.2f}).")
        if gp is not None:
            gi = names.index("GP")
            better = [r for r in fsm if _sig(pw, names.index(r["label"]), gi)
                      and r["success_rate"] > gp["success_rate"]]
            worse = [r for r in fsm if _sig(pw, names.index(r["label"]), gi)
                     and r["success_rate"] < gp["success_rate"]]
            txt = (f"{head} GP succeeds in {gp['successes']}/{gp['runs']} runs "
                   f"({gp['success_rate']:.2f} [{gp['success_rate_ci'][0]:.2f}, "
                   f"{gp['success_rate_ci'][1]:.2f}], E = {amount(gp['effort'])}). ")
            if better:
                txt += ("FSMs significantly beat GP at equal budget with "
                        + ", ".join(f"{r['states']}" for r in better) + " states")
                top = max(better, key=lambda r: r["success_rate"])
                pg = pw["prob_greater"][names.index(top["label"])][gi]
                txt += (f" (e.g. {top['label']}: P(rate FSM > rate GP) "
                        + ("> 0.999" if pg > 0.999 else f"= {pg:.3f}") + ")")
            else:
                txt += "No FSM size beats GP significantly"
            if worse:
                txt += "; GP is significantly better than " + ", ".join(
                    r["label"] for r in worse)
            out.append(txt + ".")
        if "best_fitness_mean" in rows[0]:
            out.append(_fitness_sentence(head, rows, pw))
    return out


def _fitness_sentence(head: str, rows: list[dict], pw: dict) -> str:
    """What best fitness says (Mann-Whitney, Holm): it separates structures that never succeed."""
    names = pw["names"]
    top = max(rows, key=lambda r: r["best_fitness_mean"])
    ti = names.index(top["label"])
    fsm = [r for r in rows if r["states"] is not None]
    same = [r for r in fsm if r is top or not _sig(pw, names.index(r["label"]), ti,
                                                   "mann_whitney_holm")]
    txt = (f"{head} by best fitness, the top structure is {top['label']} (mean "
           f"{top['best_fitness_mean']:.1f} food); ")
    if same:
        fewest = min(same, key=lambda r: r["states"])
        txt += (f"the fewest states not significantly below it (Mann-Whitney, Holm) are "
                f"{fewest['states']} (mean {fewest['best_fitness_mean']:.1f})")
    else:
        txt += "every FSM size is significantly below it (Mann-Whitney, Holm)"
    if "GP" in names:
        gi = names.index("GP")
        gp = rows[gi]
        hi = [r["label"] for r in fsm if _sig(pw, names.index(r["label"]), gi, "mann_whitney_holm")
              and r["best_fitness_mean"] > gp["best_fitness_mean"]]
        lo = [r["label"] for r in fsm if _sig(pw, names.index(r["label"]), gi, "mann_whitney_holm")
              and r["best_fitness_mean"] < gp["best_fitness_mean"]]
        txt += (f"; GP (mean {gp['best_fitness_mean']:.1f}) is significantly below "
                + (", ".join(hi) if hi else "no FSM size")
                + " and significantly above " + (", ".join(lo) if lo else "no FSM size"))
    return txt + "."


def _sig(pw: dict, i: int, j: int, test: str = "fisher_holm") -> bool:
    p = pw[test][i][j]
    return p is not None and p < pw["level"]


def files(result: dict) -> dict[str, str]:
    """The study's output files: `summary.json` (the whole result) and `report.md`."""
    return {"summary.json": dumps(result, indent=1), "report.md": report_markdown(result)}


def write_outputs(result: dict, out: Path, db: Path | None = None) -> None:
    """summary.json and report.md, both or neither (`evorobo.files.write_texts`)."""
    from evorobo.studies.driver import write_files

    write_files(out, files(result), db)
