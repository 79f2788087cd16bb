"""Pictures of one individual: state-action space (chapter Figs. 6-8), trajectory, animation."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from evorobo.stats.plots import save_png
from evorobo.tasks.pursuit.model import ACTIONS, Arena
from evorobo_studies.symmetry.analysis import robot as an

COLOURS = {"MOVE_F": "#4daf4a", "TURN_L": "#377eb8", "TURN_R": "#e41a1c", "MOVE_B": "#984ea3",
           "STOP": "#bbbbbb"}


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def state_action_space(table, morph_deg, path, title: str = "", extent: float = 1.0,
                       ax=None, sensor_axis: str = "radial", **sensing) -> str | None:
    """Regions of the body frame coloured by the action taken with the target there
    (`sensing`: the arena's sensor readings, `robot.sensing(arena)`)."""
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Circle, Patch

    plt = _plt()
    own = ax is None
    if own:
        fig, ax = plt.subplots(figsize=(5.2, 5.2))
    n = 401
    xs = np.linspace(-extent * 0.5, extent * 1.5, n)
    ys = np.linspace(-extent, extent, n)
    gx, gy = np.meshgrid(xs, ys)
    eff = an.effective_table(table, morph_deg)
    act = an.action_at(eff, morph_deg, gx, gy, sensor_axis=sensor_axis, **sensing)
    cmap = ListedColormap([COLOURS[a] for a in ACTIONS])
    ax.imshow(act, origin="lower", extent=(xs[0], xs[-1], ys[0], ys[-1]), cmap=cmap, vmin=-0.5,
              vmax=4.5, alpha=0.55, interpolation="nearest")
    ax.add_patch(Circle((0, 0), 0.06, fc="white", ec="black", lw=1.2, zorder=3))
    ax.annotate("", xy=(0.1, 0), xytext=(0, 0), arrowprops={"arrowstyle": "->", "lw": 1.5},
                zorder=4)
    for (p, axis, width), name in zip(an.sensor_geometry(morph_deg, sensor_axis=sensor_axis),
                                      "LR"):
        ax.plot(*p, "ko", ms=4, zorder=5)
        ax.annotate(f"S{name}", p, textcoords="offset points", xytext=(4, 4), fontsize=8)
        for edge in (axis - width / 2, axis + width / 2):
            ax.plot([p[0], p[0] + 3 * extent * math.cos(edge)],
                    [p[1], p[1] + 3 * extent * math.sin(edge)], "k-", lw=0.7)
    res = an.analyse(table, morph_deg, sensor_axis=sensor_axis, **sensing)
    for c in res.cross:
        ax.plot(c.x, c.y, "x", color="black", ms=7, mew=1.5, zorder=6)
    if res.actual is not None:
        c = res.actual
        ax.plot(c.x, c.y, "o", mfc="none", mec="black", ms=12, mew=1.5, zorder=6)
        ax.plot([0, c.x * 3], [0, c.y * 3], "k--", lw=0.8)
        ax.annotate(f"C_pa, {c.theta_deg:.1f} deg", (c.x, c.y), textcoords="offset points",
                    xytext=(6, -12), fontsize=8)
    ax.set_xlim(xs[0], xs[-1])
    ax.set_ylim(ys[0], ys[-1])
    ax.set_aspect("equal")
    ax.set_xlabel("ahead [m]")
    ax.set_ylabel("left [m]")
    used = sorted(set(eff.tolist()))
    ax.legend(handles=[Patch(color=COLOURS[ACTIONS[a]], label=ACTIONS[a]) for a in used],
              loc="lower left", fontsize=7)
    ax.set_title((title + "\n" if title else "") + f"Type {res.kind}", fontsize=8)
    if own:
        return str(save_png(fig, path))
    return None


def trajectory(rows, arena: Arena, path, title: str = "") -> str:
    """The robot's and the target's paths of one traced trial in the arena, as a PNG at `path`."""
    from matplotlib.patches import Circle, Rectangle

    plt = _plt()
    fig, ax = plt.subplots(figsize=(5.2, 5.2))
    h = arena.side / 2
    ax.add_patch(Rectangle((-h, -h), 2 * h, 2 * h, fill=False, lw=1.5))
    ax.plot(rows[:, 5], rows[:, 6], "-", color="#e41a1c", lw=1, label="target")
    ax.plot(rows[:, 1], rows[:, 2], "-", color="#377eb8", lw=1, label="robot")
    ax.plot(rows[0, 1], rows[0, 2], "o", color="#377eb8")
    ax.plot(rows[0, 5], rows[0, 6], "o", color="#e41a1c")
    ax.add_patch(Circle((rows[-1, 5], rows[-1, 6]), arena.distance, fill=False, ls="--",
                        color="grey"))
    ax.set_xlim(-h - 0.1, h + 0.1)
    ax.set_ylim(-h - 0.1, h + 0.1)
    ax.set_aspect("equal")
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(title, fontsize=8)
    return str(save_png(fig, path))


def animation(rows, arena: Arena, path, every: int = 3, size: int = 320) -> str:
    """GIF of the chase (pillow): robot (blue, with heading and sensor state), target (red)."""
    from PIL import Image, ImageDraw

    h = arena.side / 2
    scale = (size - 20) / arena.side

    def px(x, y):
        return 10 + (x + h) * scale, 10 + (h - y) * scale

    frames = []
    rr = arena.radius * scale
    for k in range(0, len(rows), every):
        t, rx, ry, th, _, tx, ty, s_l, s_r, act = rows[k]
        im = Image.new("RGB", (size, size), "white")
        d = ImageDraw.Draw(im)
        d.rectangle([10, 10, size - 10, size - 10], outline="black", width=2)
        cx, cy = px(tx, ty)
        dd = arena.distance * scale
        d.ellipse([cx - dd, cy - dd, cx + dd, cy + dd], outline=(180, 180, 180))
        d.ellipse([cx - rr, cy - rr, cx + rr, cy + rr], fill=(228, 26, 28))
        bx, by = px(rx, ry)
        d.ellipse([bx - rr, by - rr, bx + rr, by + rr], fill=(55, 126, 184))
        hx, hy = px(rx + 0.12 * math.cos(th), ry + 0.12 * math.sin(th))
        d.line([bx, by, hx, hy], fill="black", width=2)
        d.text((14, 14), f"t={t:5.1f}s L={int(s_l)} R={int(s_r)} {ACTIONS[int(act)]}",
               fill="black")
        frames.append(im)
    frames[0].save(path, save_all=True, append_images=frames[1:], duration=100 * every // 2,
                   loop=0)
    return str(path)


def show_individual(table, morph_deg, arena: Arena, seed: int, prefix: str,
                    seconds: float = 30.0, title: str = "") -> list[str]:
    """`evorobo pursuit show`: the state-action space, a trajectory and an animation of one robot,
    files named after `prefix`."""
    from evorobo.tasks.pursuit import sim

    arena = arena.with_(t_min=seconds, t_max=seconds)
    f, d, rows = sim.trace(table, morph_deg, arena, seed)
    prefix = Path(prefix)
    if not prefix.parent.exists():
        from evorobo.errors import UserError

        raise UserError(f"--out: folder {str(prefix.parent)!r} does not exist")
    files = [state_action_space(table, morph_deg, f"{prefix}-space.png", title,
                                sensor_axis=arena.sensor_axis, **an.sensing(arena)),
             trajectory(rows, arena, f"{prefix}-trajectory.png",
                        f"{title}\ncase {arena.case}, F = {f:.3f}, mean distance {d:.2f} m"),
             animation(rows, arena, f"{prefix}-chase.gif")]
    return files
