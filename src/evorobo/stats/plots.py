"""Figures of batch statistics (matplotlib, Agg backend): success rates with interval bars,
Koza's P(M,i) and I(M,i,z) curves, and best-fitness histograms with a fitted beta density."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from evorobo.stats import beta_model, effort

if TYPE_CHECKING:
    from typing import TypeVar

    from matplotlib.axes import Axes
    from matplotlib.figure import Figure
    from numpy.typing import ArrayLike

    _P = TypeVar("_P", str, Path)


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def success_rates(ax: Axes, x: ArrayLike, rate: ArrayLike, lo: ArrayLike, hi: ArrayLike,
                  label: str | None = None, **kw: Any) -> None:
    """Points with asymmetric interval bars."""
    rate, lo, hi = (np.asarray(v, dtype=np.float64) for v in (rate, lo, hi))
    ax.errorbar(x, rate, yerr=[rate - lo, hi - rate], fmt="o", capsize=3, label=label, **kw)
    ax.set_ylim(-0.03, 1.03)
    ax.set_ylabel("success rate")


def curves(ax_p: Axes, ax_i: Axes, first_success: ArrayLike, n_generations: int,
           population: int, label: str, z: float = 0.99) -> None:
    """P(M, i) on ``ax_p`` and I(M, i, z) on ``ax_i`` (log scale; P = 0 points omitted).

    Called once per structure on the same pair of axes: the P axis is refitted to all the
    curves drawn so far (0 up to the highest P, not a symmetric band around a flat zero line),
    and while no curve on ``ax_i`` has a finite effort the panel says so in words instead of
    showing empty log axes."""
    p = effort.success_curve(first_success, n_generations)
    gens = np.arange(n_generations)
    (line,) = ax_p.plot(gens, p, label=label)
    i = effort.effort_curve(p, population, z)
    ok = np.isfinite(i)
    if ok.any():
        ax_i.plot(gens[ok], i[ok], color=line.get_color(), label=label)
        e = effort.effort_from_curve(p, population, z)
        ax_i.plot([e.generation], [e.effort], "o", color=line.get_color(), ms=4)
    ax_p.set_xlabel("generation i")
    ax_p.set_ylabel("P(M, i)")
    ax_i.set_xlabel("generation i")
    ax_i.set_ylabel(f"I(M, i, z={z})")
    ax_i.set_yscale("log")
    _fit_probability_axis(ax_p)
    _say_when_empty(ax_i, "no run succeeded by any generation:\nI(M, i, z) is infinite")


def _fit_probability_axis(ax) -> None:
    top = max((float(np.nanmax(ln.get_ydata())) for ln in ax.get_lines()
               if len(ln.get_ydata()) and np.isfinite(ln.get_ydata()).any()), default=0.0)
    top = 1.0 if top <= 0 else min(1.0, top)
    ax.set_ylim(-0.03 * top, 1.06 * top)


def _say_when_empty(ax, sentence: str) -> None:
    """Put `sentence` in an axes that has no line, and take it away once one is drawn."""
    note = getattr(ax, "_evorobo_empty_note", None)
    if ax.get_lines():
        if note is not None:
            note.remove()
            ax._evorobo_empty_note = None
            ax.tick_params(left=True, labelleft=True, bottom=True, labelbottom=True,
                           which="both")
            ax.relim()
            ax.autoscale()
        return
    if note is None:
        ax._evorobo_empty_note = ax.text(0.5, 0.5, sentence, transform=ax.transAxes,
                                         ha="center", va="center", fontsize=9, color="#555")
        ax.tick_params(left=False, labelleft=False, bottom=False, labelbottom=False,
                       which="both")


def beta_histogram(ax: Axes, x: ArrayLike, fit: beta_model.BetaFit, title: str,
                   bins: int = 45) -> None:
    """Normalised best fitness as a density histogram with the fitted beta density over it."""
    x = np.asarray(x, dtype=np.float64)
    ax.hist(x, bins=bins, range=(0, 1), density=True, alpha=0.5, color="C0")
    if fit.method != "degenerate":
        grid = np.linspace(0.001, 0.999, 400)
        if fit.squeezed:  # the density is of the squeezed values: map it back to x
            n = fit.n
            y = beta_model.squeeze_values(grid, n)
            dens = fit.pdf(y) * (n - 1) / n
        else:
            dens = fit.pdf(grid)
        ax.plot(grid, dens, color="C3", lw=1.5)
        title += f"\nBeta({fit.a:.2g}, {fit.b:.2g}) {fit.method}"
    else:
        title += "\n(all equal: no fit)"
    ax.set_title(title, fontsize=8)
    ax.set_xlim(0, 1)
    ax.set_xlabel("best fitness, normalised to [0, 1]", fontsize=7)
    ax.set_ylabel("density", fontsize=7)
    ax.tick_params(labelsize=7)


def save(fig: Figure, path: Path) -> Path:
    """Write a matplotlib figure to `path` (its folder made) and close it; returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    _plt().close(fig)
    return path


def save_png(fig: Figure, path: _P) -> _P:
    """Lay a figure out (`tight_layout`), write it as a PNG at 110 dpi and close it; returns
    `path` as given. The study figures' one way to save."""
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    _plt().close(fig)
    return path


def figure(*args: Any, **kw: Any) -> tuple[Figure, Any]:
    """`plt.subplots` with the constrained layout (matplotlib imported on first use)."""
    kw.setdefault("layout", "constrained")
    return _plt().subplots(*args, **kw)
