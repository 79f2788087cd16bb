"""The pursuit arena as a Gymnasium environment (optional extra: `pip install evorobo[gym]`).

    import gymnasium
    import evorobo.tasks.pursuit.gym_env  # registers "evorobo/Pursuit-v0"
    env = gymnasium.make("evorobo/Pursuit-v0", case="B", morph=(25, 47, 20, 18, 7, -6),
                         render_mode="rgb_array")

or, without the import, `gymnasium.make("evorobo.tasks.pursuit.gym_env:evorobo/Pursuit-v0",
...)` (Gymnasium imports the module named before the colon). Gymnasium 1.x no longer loads
environment plugins from package entry points, so registration happens on import.

One step is one sensor period (0.1 s) with the chosen action held (`Discrete(5)`: MOVE_F,
TURN_L, TURN_R, MOVE_B, STOP). Observation: the two sensor bits (L, R) of the robot's morphology
(fixed per environment, degrees), `MultiBinary(2)`; with `full_state=True` a bounded `Box` of
the two bits followed by the state (robot x, y, heading, speed, turn rate, target x, y, heading,
speed, turn rate; angles wrapped to [-pi, pi], speeds within the arena's limits). Other keyword
arguments go to `Arena` (e.g. `sensor_axis`, `target`); the env always uses the exact integrator
(kernel.py), so its episodes equal the kernel's trials. Reward: minus the period's share of
Eq. 1, so an episode's return is minus that trial's fitness.

An episode lasts T seconds, drawn like the evolution's trials: `reset(seed=s)` starts trial 0 of
seed s's trial set (the constructor's `seed` when reset has none), each later `reset()` the next
trial. The time limit ends an episode as truncation (`truncated=True`, `terminated=False`):
nothing in the task ends it earlier. `render_mode="rgb_array"` draws the arena as the report's
replay does: walls, the robot with its heading and sensor cones (orange when the sensor sees the
target), the target with its distance-D circle, and the recent trails.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from evorobo.errors import UserError

if TYPE_CHECKING:
    from collections.abc import Sequence

    from evorobo.tasks.pursuit.model import Arena

try:
    import gymnasium as gym
    from gymnasium import spaces
except ModuleNotFoundError:  # the extra is not installed
    gym = None

ENV_ID = "evorobo/Pursuit-v0"
RENDER_SIZE = 400  # pixels, square
TRAIL = 150  # samples of trail drawn behind each body (15 s), as the report's player


def _base():
    if gym is None:
        raise UserError("the Gymnasium environment needs the gym extra: pip install "
                        "'evorobo[gym]'")
    return gym.Env


SEED_MAX = 2**64 - 1  # the kernels' counter-based random numbers take a uint64 key


def _seed(seed, where: str) -> int:
    """A seed the kernels can key their random numbers with: an integer in 0..2**64-1."""
    import numbers

    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral):
        raise UserError(f"{where}: expected an integer seed, got {seed!r}")
    if not 0 <= int(seed) <= SEED_MAX:
        raise UserError(f"{where}: must be in 0..{SEED_MAX}, got {seed}")
    return int(seed)


def _morph(morph):
    from evorobo.tasks.pursuit.model import check_morph

    if isinstance(morph, str):
        from evorobo.tasks.pursuit.genome import parse_morph

        morph = parse_morph(morph)
    return check_morph(morph)


class PursuitEnv(_base() if gym is not None else object):
    """The pursuit arena as a Gymnasium environment: the two sensor bits (or the full state) in,
    one of the five actions out; the reward is minus the period's share of Eq. 1."""
    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(self, case: str = "A", morph: Sequence[float] = (30, 20, -10, 30, 20, 10),
                 dt: float = 0.05, full_state: bool = False, seed: int = 0,
                 render_mode: str | None = None, **arena: Any) -> None:
        _base()
        from evorobo.tasks.pursuit.model import Arena

        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise UserError(f"render_mode: unknown value {render_mode!r} (choose rgb_array)")
        self.render_mode = render_mode
        self.arena = Arena(str(case).upper(), dt=dt, integrator="exact", **arena)
        self.P = self.arena.pack()
        self.morph_deg = _morph(morph)
        self.morph = np.radians(self.morph_deg)
        self.full_state = bool(full_state)
        self.action_space = spaces.Discrete(5)
        if self.full_state:
            a = self.arena
            h = a.side / 2
            vr, vt, r = a.v_robot, a.v_target, a.radius
            hi = np.array([1, 1, h, h, np.pi, vr, vr / r, h, h, np.pi, vt, vt / r], np.float64)
            lo = -hi
            lo[:2] = 0.0
            self.observation_space = spaces.Box(lo, hi, dtype=np.float64)
        else:
            self.observation_space = spaces.MultiBinary(2)
        self._seed = _seed(seed, "seed")
        self._episode = -1
        self.state = np.zeros(10)
        self.n_samples = 0
        self.k = 0
        self._bits = (0, 0)
        self._trail: list[tuple[float, float, float, float]] = []

    # -- observation ---------------------------------------------------------------------------
    def _obs(self):
        from evorobo.tasks.pursuit import kernel

        s_l, s_r = kernel.sense(self.state, self.morph, self.P, np.uint64(self._seed), 0,
                                self._episode, self.k)
        self._bits = (int(s_l), int(s_r))
        bits = np.array(self._bits, dtype=np.int8)
        if not self.full_state:
            return bits
        s = self.state.copy()
        for i in (2, 7):  # headings accumulate turns: wrapped for the observation
            s[i] = math.remainder(s[i], 2 * math.pi)
        obs = np.concatenate([bits.astype(np.float64), s])
        space = self.observation_space
        return np.clip(obs, space.low, space.high)

    # -- the API -------------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None,
              options: dict | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        from evorobo.tasks.pursuit import sim

        if seed is not None:
            seed = _seed(seed, "reset(seed=...)")
        super().reset(seed=seed)
        if seed is not None:
            self._seed, self._episode = seed, -1
        self._episode += 1
        st = sim.setups(self.arena, self._seed, self._episode + 1)[self._episode]
        self.state[:] = 0.0
        self.state[0:3] = st[0:3]
        self.state[5:8] = st[3:6]
        self.n_samples = int(st[6])
        self.k = 0
        self._trail = [self._positions()]
        return self._obs(), {"seconds": self.n_samples * self.arena.sample,
                             "trial": self._episode, "seed": self._seed}

    def step(self, action: int) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        from evorobo.tasks.pursuit import kernel

        if self.n_samples == 0:
            raise UserError("step before reset: call reset() first")
        # What the action space holds, no more: not 2.7 (truncated to 2), True or "1"
        if isinstance(action, bool | np.bool_) or not self.action_space.contains(action):
            raise UserError("action must be an integer 0..4 (MOVE_F, TURN_L, TURN_R, MOVE_B, "
                            f"STOP) in the action space, got {action!r}")
        a = int(action)
        if self.k >= self.n_samples:
            raise UserError("the episode is over: call reset()")
        f, d = kernel.advance(self.state, a, self.P, np.uint64(self._seed), self._episode, self.k)
        self.k += 1
        self._trail.append(self._positions())
        del self._trail[:-TRAIL - 1]
        total = self.n_samples * self.arena.sample
        truncated = self.k >= self.n_samples  # the trial's time is up: a time limit
        return (self._obs(), float(-f / total), False, truncated,
                {"mean_distance_part": float(d / total)})

    def _positions(self):
        s = self.state
        return (float(s[0]), float(s[1]), float(s[5]), float(s[6]))

    def render(self) -> np.ndarray | None:
        if self.render_mode != "rgb_array":
            return None
        return draw_arena(self.arena, self.state, self.morph, self._bits, self._trail)


def draw_arena(arena: Arena, state: np.ndarray, morph_rad: np.ndarray, bits: Sequence[int],
               trail: Sequence[tuple[float, ...]] = (), size: int = RENDER_SIZE) -> np.ndarray:
    """RGB uint8[size, size, 3] picture of the arena, drawn as the report's replay player."""
    from PIL import Image, ImageDraw

    from evorobo.tasks.pursuit.kernel import sensor_axes

    pad = 10
    side = arena.side
    s = (size - 2 * pad) / side

    def px(x, y):
        return size / 2 + x * s, size / 2 - y * s  # y up, counter-clockwise angles

    im = Image.new("RGB", (size, size), (255, 255, 255))
    d = ImageDraw.Draw(im, "RGBA")
    lo, hi = px(-side / 2, side / 2), px(side / 2, -side / 2)
    d.rectangle([lo, hi], fill=(247, 247, 242))
    rx, ry, th = float(state[0]), float(state[1]), float(state[2])
    tx, ty = float(state[5]), float(state[6])
    pos_l, ax_l, pos_r, ax_r = sensor_axes(np.asarray(morph_rad, dtype=np.float64),
                                           arena.sensor_axis == "radial")
    reach = 1.5 * side  # the sensors' range is unlimited: the cones run to the walls
    for pos, axis, width, on in ((pos_l, ax_l, morph_rad[1], bits[0]),
                                 (pos_r, ax_r, morph_rad[4], bits[1])):
        sx = rx + arena.sensor_radius * math.cos(th + pos)
        sy = ry + arena.sensor_radius * math.sin(th + pos)
        a0, a1 = th + axis - width / 2, th + axis + width / 2
        pts = [px(sx, sy)] + [px(sx + reach * math.cos(a0 + (a1 - a0) * k / 16),
                                 sy + reach * math.sin(a0 + (a1 - a0) * k / 16))
                              for k in range(17)]
        d.polygon(pts, fill=(255, 160, 0, 90) if on else (60, 120, 220, 31),
                  outline=(230, 120, 0, 230) if on else (60, 120, 220, 128))
    dd = arena.distance * s
    cx, cy = px(tx, ty)
    d.ellipse([cx - dd, cy - dd, cx + dd, cy + dd], outline=(44, 160, 44))
    if len(trail) > 1:
        d.line([px(p[2], p[3]) for p in trail], fill=(44, 160, 44, 128), width=1)
        d.line([px(p[0], p[1]) for p in trail], fill=(31, 119, 180, 128), width=1)
    rr = max(3.0, arena.radius * s)
    d.ellipse([cx - rr, cy - rr, cx + rr, cy + rr], fill=(44, 160, 44))
    bx, by = px(rx, ry)
    d.ellipse([bx - rr, by - rr, bx + rr, by + rr], fill=(31, 119, 180))
    hx, hy = px(rx + 2 * arena.radius * math.cos(th), ry + 2 * arena.radius * math.sin(th))
    d.line([bx, by, hx, hy], fill=(0, 0, 0), width=2)
    # the walls over everything (the cones are clipped to the arena by the frame)
    d.rectangle([0, 0, size, pad], fill=(255, 255, 255))
    d.rectangle([0, size - pad, size, size], fill=(255, 255, 255))
    d.rectangle([0, 0, pad, size], fill=(255, 255, 255))
    d.rectangle([size - pad, 0, size, size], fill=(255, 255, 255))
    d.rectangle([lo, hi], outline=(85, 85, 85), width=2)
    return np.asarray(im, dtype=np.uint8)


def register() -> None:
    """Register `evorobo/Pursuit-v0` with Gymnasium (done on import; calling again is a no-op)."""
    if gym is None or ENV_ID in gym.registry:
        return
    gym.register(id=ENV_ID, entry_point="evorobo.tasks.pursuit.gym_env:PursuitEnv")


register()
