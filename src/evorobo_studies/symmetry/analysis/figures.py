"""The symmetry study's figures: Figs. 9 and 10 and Table 8 drawn from an analysis result
(`result_figures`), and with the stored runs the fitness curves and the pictures of typical
elites (`figures`)."""

from __future__ import annotations

from pathlib import Path

from evorobo_studies.symmetry.presets import CHAPTER


def examples(per, params) -> dict:
    """A typical Type I elite of Case A and the best Type II elite of Case B (for the docs)."""
    out = {}
    for case, kind in (("A", "I"), ("B", "II"), ("A", "II"), ("B", "I")):
        rows = [r for r in per.get((case, 0)) or [] if r["kind"] == kind]
        if rows:
            r = min(rows, key=lambda r: r["fitness"])
            out[f"{case}-{kind}"] = {k: r[k] for k in ("text", "fitness", "theta_cpa", "morph",
                                                       "table")}
    return out


def result_figures(result: dict, out: Path) -> list[str]:
    """Figs. 9 and 10 and Table 8 as a figure, from an analysis result alone (`analyse`'s dict,
    or the stored full-study summary, evorobo_studies.symmetry.analysis.stored)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    files = []
    # Fig. 9: distribution of the actual cross-point angle of the symmetric elites
    fig, ax = plt.subplots(figsize=(5, 3.4))
    bins = np.arange(0, 95, 5.0)
    for case, colour in (("A", "#377eb8"), ("B", "#e41a1c")):
        c = result["cases"].get(case)
        if c and c["theta"]:
            w = np.full(len(c["theta"]), 100.0 / len(c["theta"]))
            ax.hist(np.minimum(c["theta"], 90), bins=bins, weights=w, alpha=0.6, color=colour,
                    label=f"case {case} (n={len(c['theta'])}; chapter <=10 deg: "
                          f"{CHAPTER['within_10deg'][case]:.0%})")
        if c and c.get("theta_other"):
            w = np.full(len(c["theta_other"]), 100.0 / len(c["theta_other"]))
            ax.hist(np.minimum(c["theta_other"], 90), bins=bins, weights=w, histtype="step",
                    linestyle="--", color=colour,
                    label=f"case {case}: not symmetric, with a C_pa (n={len(c['theta_other'])})")
    ax.set_xlabel("|actual cross-point angle| [deg]")
    ax.set_ylabel("share of the elites drawn [%]")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7)
    ax.set_title("Fig. 9: actual cross-point angle", fontsize=9)
    fig.tight_layout()
    files.append(_save(fig, out / "fig9_theta_cpa.png"))
    # Fig. 10: angle against fitness
    fig, axes = plt.subplots(1, 2, figsize=(8, 3.4), sharey=True)
    for ax, case in zip(axes, ("A", "B")):
        c = result["cases"].get(case)
        if c and c.get("theta_other"):
            ax.plot(c["theta_other"], c["fitness_other"], "o", ms=4, mfc="none", color="grey",
                    label="not symmetric, with a C_pa")
        if c and c["theta"]:
            ax.plot(c["theta"], c["fitness_sym"], "o", ms=3, label="functionally symmetric")
            ax.set_title(f"case {case}: r = {c['corr_theta_fitness']:.2f} "
                         f"(chapter {CHAPTER['corr_theta_fitness'][case]})", fontsize=9)
        else:
            ax.set_title(f"case {case}: no functionally symmetric elite", fontsize=9)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
        else:  # say why the panel is empty rather than leave blank axes
            ax.text(0.5, 0.5, "no elite with an\nactual cross point", ha="center",
                    va="center", transform=ax.transAxes, fontsize=9, color="grey")
        ax.set_xlabel("|theta_cpa| [deg]")
    axes[0].set_ylabel("fitness (re-measured)")
    fig.tight_layout()
    files.append(_save(fig, out / "fig10_theta_vs_fitness.png"))
    # Table 8 as a figure: incidence against noise
    fig, ax = plt.subplots(figsize=(5, 3.4))
    for case, colour in (("A", "#377eb8"), ("B", "#e41a1c")):
        d = result["noise"].get(case) or {}
        if d:
            xs = sorted(d)
            ys = [100 * d[x]["incidence"] for x in xs]
            lo = [100 * (d[x]["incidence"] - d[x]["incidence_ci_runs"][0]) for x in xs]
            hi = [100 * (d[x]["incidence_ci_runs"][1] - d[x]["incidence"]) for x in xs]
            ax.errorbar(xs, ys, yerr=[np.nan_to_num(lo), np.nan_to_num(hi)], marker="o",
                        capsize=3, color=colour, label=f"case {case}")
    ax.set_xlabel("G-P noise ratio [%]")
    ax.set_ylabel("incidence of functional symmetry [%]")
    ax.legend(fontsize=8)
    ax.set_title("Table 8: functional symmetry against G-P noise", fontsize=9)
    fig.tight_layout()
    files.append(_save(fig, out / "table8_noise.png"))
    return files


def figures(per, gens, specs, params, out: Path, result) -> list[str]:
    """Every figure of an analysis into `out`: `result_figures`, the fitness curves of `gens`
    and the pictures of typical elites of `per`; the files written."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    files = result_figures(result, out)
    # fitness curves
    fig, ax = plt.subplots(figsize=(5, 3.4))
    for s in specs:
        g = gens.get(s["name"])
        if g is None or g.empty or s["noise"] != 0:
            continue
        for col, ls in (("best", "-"), ("median", "--")):
            m = g.groupby("generation")[col].median().rolling(10, min_periods=1).mean()
            ax.plot(m.index, m.values, ls, label=f"case {s['case']}: {col} of generation")
    ax.set_xlabel("generation")
    ax.set_ylabel("fitness on that generation's trials\n(median of runs, 10-gen. mean)")
    ax.set_yscale("log")
    ax.legend(fontsize=8)
    fig.tight_layout()
    files.append(_save(fig, out / "fitness_curves.png"))
    # state-action spaces and a chase of typical elites
    from evorobo.tasks.pursuit import sim
    from evorobo.tasks.pursuit.model import Arena
    from evorobo_studies.symmetry.analysis import pictures

    for key, ex in examples(per, params).items():
        case, kind = key.split("-")
        stem = out / f"elite_{case}_type{kind}"
        model = (result.get("arenas") or {}).get(case)  # the stored config's model
        model = model if model is not None else Arena(case, dt=params.dt(case))
        pictures.state_action_space(ex["table"], ex["morph"], f"{stem}_space.png",
                                    f"case {case}: {ex['text'][:70]}",
                                    sensor_axis=model.sensor_axis)
        files.append(f"{stem}_space.png")
        arena = model.with_(t_min=40.0, t_max=40.0)
        f, d, rows = sim.trace(ex["table"], ex["morph"], arena, 5)
        files.append(pictures.trajectory(rows, arena, f"{stem}_trajectory.png",
                                         f"case {case}, Type {kind}: F = {f:.3f}"))
        if (case, kind) in (("B", "II"), ("A", "I")):
            files.append(pictures.animation(rows, arena, f"{stem}_chase.gif"))
    return [str(f) for f in files]


def _save(fig, path) -> str:
    import matplotlib.pyplot as plt

    fig.savefig(path, dpi=110)
    plt.close(fig)
    return str(path)
