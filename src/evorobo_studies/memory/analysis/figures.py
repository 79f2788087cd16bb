"""The memory study's figures: success rate and best fitness against states, Koza's curves
P(M, i) and I(M, i, z) per trail, and the fitness-beta model's histograms."""

from __future__ import annotations

from pathlib import Path

from evorobo_studies.memory.presets import MemoryParams


def figures(trails: list[dict], params: MemoryParams, out: Path) -> list[str]:
    """The study's figures into `out`; their paths."""
    import numpy as np

    from evorobo.stats import beta_model, plots

    files = []
    fig, axes = plots.figure(2, len(trails), figsize=(5.5 * len(trails), 7), squeeze=False)
    for ax, t in zip(axes[1], trails):
        _best_fitness_panel(ax, t)
    for ax, t in zip(axes[0], trails):
        fsm = [r for r in t["rows"] if r["states"] is not None]
        x = [r["states"] for r in fsm]
        plots.success_rates(ax, x, [r["success_rate"] for r in fsm],
                            [r["success_rate_ci"][0] for r in fsm],
                            [r["success_rate_ci"][1] for r in fsm], label="FSM")
        gp = next((r for r in t["rows"] if r["states"] is None), None)
        if gp is not None:
            ax.axhline(gp["success_rate"], color="C3", ls="--", label="GP")
            ax.axhspan(*gp["success_rate_ci"], color="C3", alpha=0.12)
        ax.set_xlabel("FSM states")
        ax.set_xticks(x)
        ax.set_title(f"{t['trail']} ({t['steps']} steps), {params.runs} runs each, "
                     f"{params.level:.0%} intervals", fontsize=9)
        ax.legend(fontsize=8)
    files.append(str(plots.save(fig, out / "success_vs_states.png")))

    for t in trails:
        fig, (ax_p, ax_i) = plots.figure(1, 2, figsize=(11, 4))
        n = len([r for r in t["rows"] if r["states"] is not None])
        for k, r in enumerate(t["rows"]):
            plots.curves(ax_p, ax_i, np.asarray(r["first_success"]), r["generation_indices"],
                         r["population"], r["label"], params.z)
            line = ax_p.get_lines()[-1]
            color = "black" if r["states"] is None else _cmap(k / max(1, n - 1))
            line.set_color(color)
            if r["states"] is None:
                line.set_linestyle("--")
            if r["successes"]:
                for ln in ax_i.get_lines()[-2:]:
                    ln.set_color(color)
                if r["states"] is None:
                    ax_i.get_lines()[-2].set_linestyle("--")
        ax_p.set_title(f"{t['trail']}: cumulative success P(M, i)", fontsize=9)
        ax_i.set_title(f"{t['trail']}: effort I(M, i, z); dots = minimum E", fontsize=9)
        ax_p.legend(fontsize=7, ncol=2)
        files.append(str(plots.save(fig, out / f"curves_{t['trail']}.png")))

        rows = t["rows"]
        ncol = 4
        nrow = -(-len(rows) // ncol)
        fig, axes = plots.figure(nrow, ncol, figsize=(12, 2.6 * nrow), squeeze=False)
        for ax, r in zip(axes.ravel(), rows):
            x = np.asarray(r["normalised"])
            k = r["kim"]
            fit = beta_model.BetaFit(k["a"], k["b"], k["method"], len(x), k["squeezed"])
            plots.beta_histogram(ax, x, fit, f"{r['label']}: {r['successes']}/{r['runs']} solved, "
                                 f"fitness-beta P = {k['probability']:.2g}")
        for ax in axes.ravel()[len(rows):]:
            ax.axis("off")
        fig.suptitle(f"{t['trail']}: best fitness / {t['food']} food, with fitted beta density",
                     fontsize=10)
        files.append(str(plots.save(fig, out / f"beta_{t['trail']}.png")))
    return files


def _best_fitness_panel(ax, t: dict) -> None:
    """Mean best fitness against states, with normal 95 % bars (it still ranks structures
    when no run succeeds)."""
    from evorobo.stats.intervals import mean_normal as mean_ci

    fsm = [r for r in t["rows"] if r["states"] is not None]
    m, h = zip(*(mean_ci(r["best"]) for r in fsm))
    ax.errorbar([r["states"] for r in fsm], m, yerr=h, fmt="s", capsize=3, label="FSM")
    gp = next((r for r in t["rows"] if r["states"] is None), None)
    if gp is not None:
        gm, gh = mean_ci(gp["best"])
        ax.axhline(gm, color="C3", ls="--", label="GP")
        ax.axhspan(gm - gh, gm + gh, color="C3", alpha=0.12)
    ax.axhline(t["food"], color="grey", lw=0.8, ls=":")
    ax.set_xlabel("FSM states")
    ax.set_xticks([r["states"] for r in fsm])
    ax.set_ylabel(f"best fitness (food of {t['food']}), mean")
    ax.legend(fontsize=8)


def _cmap(v: float):
    import matplotlib

    return matplotlib.colormaps["viridis"](0.9 * v)


