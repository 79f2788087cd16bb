"""Episodes: one body with its controller in the arena, and the task's fitness.

`run_episode` steps the model with MuJoCo's `rollout` (the whole time loop in C) and reads the
sensors at every step: the centre of mass, then every module's centre and orientation;
`run_episode_loop` is the plain Python `mj_step` loop, kept as the reference (both give the same
numbers bit for bit, see the tests) and as the "bare MuJoCo" baseline of `evorobo bench modular`.

Fitness. Both tasks measure only the final part of the episode, so that falling into place, or
falling over once, is not locomotion:

- plane: horizontal distance between the centre of mass at the start of the measuring window
  and at the end. The window is the last `measure_share` (default 2/3) of the time after
  settling: t = 4..10 s of a 10 s episode with 1 s settling. A body that topples over at the
  start and lies still scores about 0; rocking in place scores about 0 (net, not path, length).
- stairs: ``steps + progress_weight * max(0, progress)``. `steps` is the *climbing level*
  ``k + f``, the smallest value over the last `hold` seconds (sampled every 0.1 s), where k is
  the highest step whose tread (or a higher one) has *every* module centre above it, and f the
  share of modules already above step k+1 (0 on the top step). A module counts as above step j
  when its centre's x lies over tread j (the steps are solid, so it is then standing on tread j
  or higher; a module over the floor in front of the flight is at level 0 however high it is).
  So a tower that topples forward across the steps keeps its base on the floor (k = 0) and
  scores f < 1, "no more than the first step". A sample in which the body is in the air (no
  module centre within `contact_gap` = 4.5 cm of the surface under it; a resting cube's centre
  is 2.35-4.1 cm above it) scores 0, so a robot thrown up scores only what the tread under it
  gives once it has landed and stays there for the whole last second. `progress` is the
  forward (+x) motion of the centre of mass over the measuring window, with a small weight
  (0.5 per metre by default): it pulls robots towards the first step and separates robots on
  the same step.
The highest COM rise (`height`) and the height of the tread under the whole body (`tread`,
k * rise at the end) are kept as diagnostics. An episode that goes numerically unstable (NaN)
scores 0 and is flagged.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import mujoco
import numpy as np
from mujoco import rollout

from evorobo.tasks.modular.body import Body, ModuleSpec
from evorobo.tasks.modular.control import PeriodicController
from evorobo.tasks.modular.mjcf import Stairs, compile_model

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from evorobo.tasks.modular.pushes import Push

STATE_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS
CTRL_SPEC = int(mujoco.mjtState.mjSTATE_CTRL)
SAMPLE = 0.1  # s between the samples of the climbing level


@dataclass(frozen=True)
class Episode:
    """task: 'plane' or 'stairs'; duration and settle in seconds; timestep of the integrator;
    measure_share: the final share of the post-settling time over which motion is measured;
    hold: stairs, the final seconds over which the climbing level must hold; progress_weight:
    stairs, fitness per metre of forward COM motion in the window; contact_gap: stairs, a body
    is standing (not in the air) while some module centre is at most this far (m) above the
    surface under it. shift and push: a world
    offset of the body's placement and an initial velocity of the root (hand-built test cases,
    and shift for the robust fitness's start poses; zero in every other experiment); yaw: the
    start pose turned about the vertical (rad, `mjcf.placement`). push_every, push_impulse,
    push_seed, push_stream: random horizontal impulses during the episode (`pushes`; none
    while push_every or push_impulse is 0)."""

    task: str = "plane"
    duration: float = 10.0
    settle: float = 1.0
    timestep: float = 0.002
    measure_share: float = 2.0 / 3.0
    hold: float = 1.0
    progress_weight: float = 0.5
    contact_gap: float = 0.045
    stairs: Stairs = Stairs()
    shift: tuple[float, float, float] = (0.0, 0.0, 0.0)
    push: tuple[float, float, float] = (0.0, 0.0, 0.0)
    yaw: float = 0.0
    push_every: float = 0.0
    push_impulse: float = 0.0
    push_seed: int = 0
    push_stream: int = 0

    @property
    def pushes(self) -> tuple[Push, ...]:
        """The drawn pushes (`evorobo.tasks.modular.pushes.draw`), () when off."""
        from evorobo.tasks.modular.pushes import draw

        return draw(self.push_every, self.push_impulse, self.push_seed, self.push_stream,
                    self.settle, self.duration)

    @property
    def nstep(self) -> int:
        return int(round(self.duration / self.timestep))

    @property
    def settle_steps(self) -> int:
        return int(round(self.settle / self.timestep))

    @property
    def window_start(self) -> int:
        """Row of the COM trajectory where the measuring window starts."""
        s = max(self.settle_steps - 1, 0)
        return s + int(round((self.nstep - 1 - s) * (1.0 - self.measure_share)))


@dataclass
class Outcome:
    """What an episode gives: the fitness and the measures it is made of."""
    fitness: float
    distance: float  # horizontal COM displacement over the measuring window (m)
    progress: float  # COM displacement along +x over the measuring window (m)
    height: float  # highest COM rise above the settled COM (m)
    tread: float  # stairs: height of the tread every module stands over at the end (m)
    unstable: bool
    com: np.ndarray | None = None  # (nstep, 3) when asked for
    steps: float = 0.0  # stairs: climbing level k + f (see the module docstring)
    worst: float | None = None  # robust fitness: the worst cell's fitness (`robust`)
    cells: tuple[float, ...] | None = None  # robust fitness: every cell's, in cell order


def prepare(body: Body, spec: ModuleSpec,
            episode: Episode) -> tuple[mujoco.MjModel, mujoco.MjData, np.ndarray, np.ndarray]:
    """Compiled model, fresh data, initial state and the control sequence of one episode."""
    model = compile_model(body, spec, episode.stairs if episode.task == "stairs" else None,
                          episode.timestep, episode.shift, episode.yaw)
    data = mujoco.MjData(model)
    if any(episode.push):
        data.qvel[:3] = episode.push
    mujoco.mj_forward(model, data)
    state = np.empty(mujoco.mj_stateSize(model, STATE_SPEC))
    mujoco.mj_getState(model, data, state, STATE_SPEC)
    ctrl = PeriodicController(body, spec.joint_range, spec.max_speed).control_sequence(
        episode.nstep, episode.timestep, episode.settle_steps)
    return model, data, state, ctrl


def applied(model: mujoco.MjModel, body: Body, episode: Episode) -> np.ndarray | None:
    """The pushes' `xfrc_applied` rows (nstep, 6 nbody), or None when the episode has none."""
    pushes = episode.pushes
    if not pushes:
        return None
    from evorobo.tasks.modular.pushes import forces

    return forces(model, body.n_modules, pushes, episode.nstep, episode.timestep)


def rollout_inputs(ctrl: np.ndarray, xfrc: np.ndarray | None) -> tuple[np.ndarray, int]:
    """(control rows, control_spec) of `rollout`: the servo targets, with the applied forces
    beside them when there are any."""
    if xfrc is None:
        return ctrl, CTRL_SPEC
    return np.hstack([ctrl, xfrc]), CTRL_SPEC | int(mujoco.mjtState.mjSTATE_XFRC_APPLIED)


def step_loop(model: mujoco.MjModel, data: mujoco.MjData, ctrl: np.ndarray,
              xfrc: np.ndarray | None, k: int) -> None:
    """Step k of an episode stepped in Python (`mj_step`), as `rollout` steps it."""
    data.ctrl[:] = ctrl[k]
    if xfrc is not None:
        data.xfrc_applied[:] = xfrc[k].reshape(-1, 6)
    mujoco.mj_step(model, data)


def tread_index(x: ArrayLike, y: ArrayLike, stairs: Stairs) -> np.ndarray:
    """Step number (0 floor, 1..count) of the tread under points (x, y)."""
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    end = stairs.start + (stairs.count - 1) * stairs.depth + stairs.top
    k = np.minimum(np.floor((x - stairs.start) / stairs.depth).astype(np.int64) + 1, stairs.count)
    on = (x >= stairs.start) & (x <= end) & (np.abs(y) <= stairs.width / 2)
    return np.where(on, k, 0)


def tread_height(x: float, stairs: Stairs, y: float = 0.0) -> float:
    """Height of the stair surface at (x, y) (the flight starts at `stairs.start`, along +x)."""
    return float(tread_index(x, y, stairs)) * stairs.rise


def climb_level(positions: np.ndarray, stairs: Stairs,
                contact_gap: float = np.inf) -> tuple[np.ndarray, np.ndarray]:
    """(level k + f, k) for module centres `positions` (..., n, 3); a body whose every module
    is more than `contact_gap` above the surface under it is in the air: level 0."""
    idx = tread_index(positions[..., 0], positions[..., 1], stairs)
    gap = positions[..., 2] - idx * stairs.rise
    grounded = gap.min(axis=-1) <= contact_gap
    k = np.where(grounded, idx.min(axis=-1), 0)
    above = (idx >= (k[..., None] + 1)).mean(axis=-1)
    f = np.where((k >= stairs.count) | ~grounded, 0.0, above)
    return k + f, k


def score(sens: np.ndarray, episode: Episode, keep_com: bool = False) -> Outcome:
    """Fitness from the sensor rows (row k = after step k+1): COM in columns 0..2, then the
    module centres (3 each); a 3-column array is a COM trajectory alone (plane only)."""
    com = sens[:, :3]
    kept = com if keep_com else None
    if not np.all(np.isfinite(sens)):
        return Outcome(0.0, 0.0, 0.0, 0.0, 0.0, True, kept)
    s = max(episode.settle_steps - 1, 0)
    w, end = com[episode.window_start], com[-1]
    distance = float(np.hypot(end[0] - w[0], end[1] - w[1]))
    progress = float(end[0] - w[0])
    height = float(max(0.0, com[s:, 2].max() - com[s, 2]))
    if episode.task == "plane":
        return Outcome(distance, distance, progress, height, 0.0, False, kept)
    n = (sens.shape[1] - 3) // 7
    if n < 1:
        raise ValueError("stairs scoring needs the module positions")
    every = max(int(round(SAMPLE / episode.timestep)), 1)
    first = max(len(com) - 1 - int(round(episode.hold / episode.timestep)), s)
    rows = np.arange(len(com) - 1, first - 1, -every)
    pos = sens[rows, 3:3 + 3 * n].reshape(len(rows), n, 3)
    level, k = climb_level(pos, episode.stairs, episode.contact_gap)
    steps = float(level.min())
    tread = float(k.min()) * episode.stairs.rise
    fitness = steps + episode.progress_weight * max(0.0, progress)
    return Outcome(fitness, distance, progress, height, tread, False, kept, steps)


def run_episode(body: Body, spec: ModuleSpec, episode: Episode, keep_com: bool = False) -> Outcome:
    """One body's episode in MuJoCo (settling, then the measured window) and its `Outcome`."""
    model, data, state, ctrl = prepare(body, spec, episode)
    inputs, cspec = rollout_inputs(ctrl, applied(model, body, episode))
    _, sensordata = rollout.rollout(model, data, state, inputs[None], control_spec=cspec,
                                    nstep=episode.nstep)
    return score(sensordata[0], episode, keep_com)


def layout_key(model: mujoco.MjModel) -> tuple[int, ...]:
    """Every size of the model (its integer ``n*`` fields): models that agree on all of them
    share one mjData layout, which `rollout` (MuJoCo >= 4.2) demands of the models of one call
    that share an MjData. Stricter than the state, control and sensor widths alone: two bodies
    with those equal but, say, another number of geoms, batched together before 4.2 and are
    refused by it."""
    return tuple(v for name in dir(model) if name.startswith("n")
                 and isinstance(v := getattr(model, name), int))


def run_episodes(bodies: list[Body], spec: ModuleSpec, episode: Episode) -> list[Outcome]:
    """Several bodies in batched rollout calls, one model per body, grouped by `layout_key`
    (the models of one call share one MjData)."""
    return run_many([(b, spec, episode) for b in bodies])


def run_many(items: list[tuple[Body, ModuleSpec, Episode]]) -> list[Outcome]:
    """The episodes (body, spec, episode) in batched rollout calls: those of one length, one
    control width and one mjData layout (`layout_key`) in one call, each as `run_episode` would
    score it alone."""
    preps = [prepare(b, s, e) for b, s, e in items]
    inputs = [rollout_inputs(p[3], applied(p[0], b, e)) for p, (b, _, e) in zip(preps, items)]
    groups: dict[tuple, list[int]] = {}
    for i, (model, _, state, _) in enumerate(preps):
        key = (items[i][2].nstep, inputs[i][1], state.size, *layout_key(model))
        groups.setdefault(key, []).append(i)
    results: dict[int, Outcome] = {}
    for idx in groups.values():
        states = np.stack([preps[i][2] for i in idx])
        ctrls = np.stack([inputs[i][0] for i in idx])
        _, sens = rollout.rollout([preps[i][0] for i in idx], preps[idx[0]][1], states, ctrls,
                                  control_spec=inputs[idx[0]][1], nstep=items[idx[0]][2].nstep)
        for k, i in enumerate(idx):
            results[i] = score(sens[k], items[i][2])
    return [results[i] for i in range(len(items))]


def run_episode_loop(body: Body, spec: ModuleSpec, episode: Episode,
                     keep_com: bool = False) -> Outcome:
    """Reference: the same episode as a Python loop over mj_step."""
    model, data, _, ctrl = prepare(body, spec, episode)
    xfrc = applied(model, body, episode)
    sens = np.empty((episode.nstep, model.nsensordata))
    for k in range(episode.nstep):
        step_loop(model, data, ctrl, xfrc, k)
        sens[k] = data.sensordata
    return score(sens, episode, keep_com)
