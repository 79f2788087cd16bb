"""The symmetry study's tables as markdown (`tables_md`): Tables 2, 5, 6, 7, 8 and the Type I
share of an analysis result, each beside the chapter's values."""

from __future__ import annotations

from evorobo_studies.symmetry.presets import CHAPTER


def _pct(x) -> str:
    return "n/a" if x is None or x != x else f"{100 * x:.1f} %"


def _ci(ci) -> str:
    return "" if ci[0] != ci[0] else f" [{100 * ci[0]:.0f}, {100 * ci[1]:.0f}]"


def _selection(params) -> str:
    keep = round(100 * (1 - params.cull))
    return (f"the best {keep} % breed ({round(100 * params.cull)} % culled), elitism "
            f"{params.elitism}")


def tables_md(result, params) -> str:
    """The study's tables of an analysis `result` as markdown, each beside the chapter's values."""
    c = result["cases"]
    cases = [k for k in ("A", "B") if k in c]
    L = [f"Symmetry study: {params.runs} runs per case, population {params.population}, "
         f"{params.generations} generations, N = {params.trials} trials, dt = {params.dt_a} s (A), "
         f"{params.dt_b} s (B); "
         f"top {params.top_k} elites of each run's final generation; fitness re-measured on "
         f"{params.reeval_trials} fresh trials.",
         f"Readings ({params.variant}): {_selection(params)}, sensor axis {params.sensor_axis}, "
         f"target {params.target}, G-P noise {params.gp_mode} (sd {params.gp_sd:.3g} deg, "
         f"clipped to +-{params.gp_clip:g} deg), "
         + "".join(f"{k} {v:g}, " if isinstance(v, float) else f"{k} {v}, "
                   for k, v in params.model)  # the model readings off their defaults
         + "Type I/II "
         + ("on the states met in " f"{params.classify_trials} traced trials"
            if params.classify == "met" else "from the whole table") + ".", ""]
    L += ["Table 2: elite fitness (mean +- sd; lower is better)", "",
          "| case | best of each run | all elites | all elites as selected (own N trials) | "
          "chapter |", "|---|---|---|---|---|"]
    for k in cases:
        b, e = c[k]["fitness_best_per_run"], c[k]["fitness_elites"]
        sel = c[k]["fitness_elites_as_selected"]
        L.append(f"| {k} | {b[0]:.3f} +- {b[1]:.3f} (n={b[2]}) | {e[0]:.3f} +- {e[1]:.3f} "
                 f"(n={e[2]}) | {sel[0]:.3f} +- {sel[1]:.3f} | {CHAPTER['fitness'][k]} |")
    L += ["", "Types of the elites (95 % interval resampling runs)", "",
          "| case | Type I | Type II | other | chapter Type I | Type I bias abs(axis) [deg] "
          "(chapter: about 30) |", "|---|---|---|---|---|---|"]
    for k in cases:
        ch = CHAPTER["type_i"][k]
        bias = c[k]["type_i_bias"]
        btxt = "n/a" if bias[2] == 0 else f"{bias[0]:.0f} +- {bias[1]:.0f} (n={bias[2]})"
        L.append(f"| {k} | {_pct(c[k]['type_i'])}{_ci(c[k]['type_i_ci'])} | "
                 f"{_pct(c[k]['type_ii'])} | {_pct(c[k]['other'])} | "
                 f"{_pct(ch) if ch else 'not given'} | {btxt} |")
    L += ["", "Table 5: structural indices (mean +- sd, degrees; chapter: large sd, no clear "
          "structural symmetry)", "", "| case | abs(aL-aR) | abs(bL-bR) | abs(gL-gR) |",
          "|---|---|---|---|"]
    for k in cases:
        ind = c[k]["indices"]
        L.append(f"| {k} | " + " | ".join(f"{m:.1f} +- {s:.1f}" for m, s, _ in ind) + " |")
    L += ["", "Table 6: incidence of functional symmetry", "",
          "| case | all elites [run-resampled 95 %] | best of each run [Clopper-Pearson] | "
          "chapter |", "|---|---|---|---|"]
    for k in cases:
        L.append(f"| {k} | {_pct(c[k]['incidence'])}{_ci(c[k]['incidence_ci_runs'])} | "
                 f"{_pct(c[k]['incidence_best'])}{_ci(c[k]['incidence_best_cp'])} | "
                 f"{_pct(CHAPTER['incidence'][k])} |")
    L += ["", "Table 7 and Fig. 9: actual cross-point angle of the symmetric elites", "",
          "| case | mean abs(theta_cpa) +- sd | within 10 deg [CP 95 %] | chapter within 10 deg | "
          "corr(angle, fitness) | chapter corr |", "|---|---|---|---|---|---|"]
    for k in cases:
        t = c[k]["theta_cpa"]
        L.append(f"| {k} | {t[0]:.1f} +- {t[1]:.1f} (n={t[2]}) | "
                 f"{_pct(c[k]['within_10deg'])}{_ci(c[k]['within_10deg_cp'])} | "
                 f"{_pct(CHAPTER['within_10deg'][k])} | {c[k]['corr_theta_fitness']:.2f} | "
                 f"{CHAPTER['corr_theta_fitness'][k]} |")
    L += ["", "Table 8: incidence of functional symmetry against G-P noise "
          "(chapter: A falls with noise, B peaks at a small ratio)", "",
          "| case | " + " | ".join(f"{r} %" for r in params.noise) + " |",
          "|---|" + "---|" * len(params.noise)]
    for k in params.cases:
        d = result["noise"].get(k) or {}
        cells = []
        for r in params.noise:
            if r in d:
                cells.append(f"{_pct(d[r]['incidence'])}{_ci(d[r]['incidence_ci_runs'])} "
                             f"({d[r]['runs']} runs)")
            else:
                cells.append("not run")
        L.append(f"| {k} | " + " | ".join(cells) + " |")
    return "\n".join(L) + "\n"
