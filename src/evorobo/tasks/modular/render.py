"""Pictures and GIFs of a robot: MuJoCo offscreen rendering, or matplotlib boxes as a fallback.

MuJoCo picks its GL back end when it is first imported, so the MuJoCo renderer runs in a child
process with ``MUJOCO_GL=egl`` (``python -m evorobo.tasks.modular.render``). Where that fails (no
EGL), the same frames are drawn with matplotlib's 3-D axes as shaded boxes. The GIF is written
with pillow.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from collections.abc import Iterable, Sequence

    from evorobo.tasks.modular.body import Body, ModuleSpec
    from evorobo.tasks.modular.sim import Episode
    from evorobo.tasks.modular.task import TaskConfig

FPS = 10
SIZE = (480, 360)  # width, height (the report shows them at this size)


def poses(body: Body, spec: ModuleSpec, episode: Episode,
          fps: int = FPS) -> tuple[np.ndarray, np.ndarray]:
    """Module centres and orientations at `fps` frames per second over the episode."""
    from evorobo.tasks.modular.sim import applied, prepare, step_loop

    model, data, _, ctrl = prepare(body, spec, episode)
    xfrc = applied(model, body, episode)
    every = max(int(round(1.0 / (fps * episode.timestep))), 1)
    ids = [model.body(f"m{i}").id for i in range(body.n_modules)]
    xpos, xmat = [data.xpos[ids].copy()], [data.xmat[ids].copy()]
    for k in range(episode.nstep):
        step_loop(model, data, ctrl, xfrc, k)
        if (k + 1) % every == 0:
            xpos.append(data.xpos[ids].copy())
            xmat.append(data.xmat[ids].copy())
    return np.array(xpos), np.array(xmat).reshape(len(xmat), -1, 3, 3)


def _mujoco_frames(body, spec, episode, fps, size, azimuth):
    import mujoco

    from evorobo.tasks.modular.sim import applied, prepare, step_loop

    model, data, _, ctrl = prepare(body, spec, episode)
    xfrc = applied(model, body, episode)
    renderer = mujoco.Renderer(model, height=size[1], width=size[0])
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.distance = 0.35 + 0.06 * body.n_modules
    cam.azimuth, cam.elevation = azimuth, -25.0
    every = max(int(round(1.0 / (fps * episode.timestep))), 1)
    frames = []

    def shot():
        cam.lookat[:] = data.sensordata[:3]
        renderer.update_scene(data, camera=cam)
        frames.append(renderer.render().copy())

    shot()
    for k in range(episode.nstep):
        step_loop(model, data, ctrl, xfrc, k)
        if (k + 1) % every == 0:
            shot()
    renderer.close()
    return frames


def _box_faces(centre, rot, h):
    corners = np.array([[x, y, z] for x in (-h, h) for y in (-h, h) for z in (-h, h)])
    pts = centre + corners @ rot.T
    quads = [(0, 1, 3, 2), (4, 5, 7, 6), (0, 1, 5, 4), (2, 3, 7, 6), (0, 2, 6, 4), (1, 3, 7, 5)]
    return [pts[list(q)] for q in quads]


def _matplotlib_frames(body, spec, episode, fps, size, azimuth):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    xpos, xmat = poses(body, spec, episode, fps)
    h = spec.size / 2 - spec.shrink
    frames = []
    for f in range(len(xpos)):
        fig = plt.figure(figsize=(size[0] / 80, size[1] / 80), dpi=80)
        ax = fig.add_subplot(projection="3d")
        faces, colours = [], []
        for i in range(body.n_modules):
            quads = _box_faces(xpos[f, i], xmat[f, i], h)
            faces.extend(quads)
            colours.extend(["#3372d9" if i == 0 else "#d98c33"] * 6)
        ax.add_collection3d(Poly3DCollection(faces, facecolors=colours, edgecolors="k",
                                             linewidths=0.3))
        c = xpos[f].mean(axis=0)
        r = 0.04 + 0.015 * body.n_modules
        ax.set_xlim(c[0] - r, c[0] + r)
        ax.set_ylim(c[1] - r, c[1] + r)
        ax.set_zlim(0, 2 * r)
        ax.view_init(elev=25, azim=azimuth)
        ax.set_axis_off()
        fig.canvas.draw()
        frames.append(np.asarray(fig.canvas.buffer_rgba())[..., :3].copy())
        plt.close(fig)
    return frames


def bodies_figure(bodies: Sequence[Body], titles: Sequence[str], spec: ModuleSpec,
                  path: Path) -> None:
    """Rest poses of several bodies side by side (root blue, hinge cubes orange, rigid grey)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    n = max(len(bodies), 1)
    ncol = min(n, 4)  # at most 4 a row: each picture stays about 480 px wide
    nrow = -(-n // ncol)
    fig = plt.figure(figsize=(4.4 * ncol, 4.4 * nrow))
    h = 0.5 - spec.shrink / spec.size
    for k, (body, title) in enumerate(zip(bodies, titles)):
        ax = fig.add_subplot(nrow, ncol, k + 1, projection="3d")
        faces, colours = [], []
        for i in range(body.n_modules):
            colour = "#3372d9" if i == 0 else ("#d98c33" if body.axis[i] >= 0 else "#999999")
            faces.extend(_box_faces(body.cells[i].astype(float), np.eye(3), h))
            colours.extend([colour] * 6)
        ax.add_collection3d(Poly3DCollection(faces, facecolors=colours, edgecolors="k",
                                             linewidths=0.4))
        lo, hi = body.cells.min(axis=0) - 0.5, body.cells.max(axis=0) + 0.5
        c, r = (lo + hi) / 2, max(hi - lo) / 2
        ax.set_xlim(c[0] - r, c[0] + r)
        ax.set_ylim(c[1] - r, c[1] + r)
        ax.set_zlim(c[2] - r, c[2] + r)
        for axis in (ax.xaxis, ax.yaxis, ax.zaxis):  # whole cells, few enough not to overlap
            axis.set_major_locator(MaxNLocator(nbins=4, integer=True))
        ax.tick_params(labelsize=8, pad=1)
        ax.set_xlabel("x (front), cells", fontsize=9)
        ax.set_ylabel("y, cells", fontsize=9)
        ax.set_zlabel("z, cells", fontsize=9)
        ax.set_title(title, fontsize=10)
        ax.view_init(elev=20, azim=-60)
        ax.set_box_aspect((1, 1, 1), zoom=0.85)  # room for the z label beside the next one
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_media(frames: Iterable[np.ndarray], png: Path | None, gif: Path | None,
                fps: int = FPS) -> None:
    """Write rendered frames as a still (the middle frame) and an animated GIF."""
    from PIL import Image

    images = [Image.fromarray(f) for f in frames]
    if png is not None:
        images[len(images) // 2 if len(images) > 1 else 0].save(png)
    if gif is not None:
        images[0].save(gif, save_all=True, append_images=images[1:], duration=int(1000 / fps),
                       loop=0, optimize=True)


def render(body: Body, task: TaskConfig, png: Path | None, gif: Path | None, fps: int = FPS,
           size: tuple[int, int] = SIZE, backend: str = "auto") -> str:
    """Picture (mid-episode frame) and GIF of one episode; returns the renderer used."""
    azimuth = 100.0 if task.arena == "stairs" else 135.0
    if backend in ("auto", "mujoco"):
        cmd = [sys.executable, "-m", "evorobo.tasks.modular.render"]
        job = {"body": body.to_json(), "task": _task_json(task), "png": str(png or ""),
               "gif": str(gif or ""), "fps": fps, "size": list(size), "azimuth": azimuth}
        env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
        try:
            res = subprocess.run(cmd, input=json.dumps(job), text=True, env=env, timeout=600,
                                 capture_output=True)
            if res.returncode == 0:
                return "mujoco"
        except (OSError, subprocess.TimeoutExpired):
            pass
        if backend == "mujoco":
            raise RuntimeError("MuJoCo offscreen rendering failed")
    frames = _matplotlib_frames(body, task.spec, task.episode, fps, size, azimuth)
    write_media(frames, png, gif, fps)
    return "matplotlib"


def _task_json(task) -> dict:
    import dataclasses

    return dataclasses.asdict(task)


def _child() -> int:
    job = json.loads(sys.stdin.read())
    from evorobo.tasks.modular.body import Body
    from evorobo.tasks.modular.task import TaskConfig

    task = TaskConfig(**job["task"])
    body = Body.from_json(job["body"])
    frames = _mujoco_frames(body, task.spec, task.episode, job["fps"], tuple(job["size"]),
                            job["azimuth"])
    write_media(frames, Path(job["png"]) if job["png"] else None,
                Path(job["gif"]) if job["gif"] else None, job["fps"])
    return 0


if __name__ == "__main__":
    raise SystemExit(_child())
