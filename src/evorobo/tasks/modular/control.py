"""Joint controllers and the servo's speed limit.

The default controller is open loop: each hinge follows a periodic target
``R * clip(offset + amplitude * sin(2 pi f t + phase), -1, 1)`` (R the joint range, f shared by
all joints), evolved together with the body. During the settling time the targets hold the
offsets, so the body comes to rest in its own posture before it starts to move.

Servo speed limit. A hobby servo turns its output at no more than its rated speed whatever it is
asked (a common rating: 60 degrees in 0.1 s at no load, i.e. 10.5 rad/s). The position servo is
modelled as MuJoCo's `<position>` actuator (a PD loop with a torque limit) whose set point moves
towards the commanded target at no more than `max_speed` rad/s: the commanded sequence is passed
through a rate limiter, ``s[k] = s[k-1] + clip(u[k] - s[k-1], -w dt, w dt)`` starting from the
rest pose (0). This is what MuJoCo's `intvelocity` actuator does (a set point integrated from a
bounded velocity), computed before the episode so that `rollout` still steps everything in C.
`max_speed = 0` turns the limit off. The joint itself follows the set point through the PD loop,
so under load it moves slower than the limit, and it can only exceed it briefly while catching up.

Because the targets do not depend on the state, the whole control sequence is computed before the
episode and handed to MuJoCo's rollout, which steps it in C. A controller with feedback (a CPG
coupled to joint angles, for instance) implements `control_sequence` differently or, if it
needs the state, `closed_loop = True` and `__call__(t, qpos, qvel) -> ctrl`; the episode runner
then steps it in Python.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np
from numba import njit

from evorobo.tasks.modular.body import Body

HOBBY_SERVO_SPEED = np.deg2rad(60.0) / 0.1  # rad/s: 60 degrees per 0.1 s


class Controller(Protocol):
    """What drives a body's joints: a sequence of servo targets (open loop), or targets computed
    from sensors as it runs (closed loop)."""
    closed_loop: bool

    def control_sequence(self, nstep: int, dt: float, settle_steps: int) -> np.ndarray: ...


@njit(cache=True)
def _slew(u, step, start):
    out = np.empty_like(u)
    for j in range(u.shape[1]):
        s = start
        for k in range(u.shape[0]):
            d = u[k, j] - s
            if d > step:
                d = step
            elif d < -step:
                d = -step
            s += d
            out[k, j] = s
    return out


def rate_limit(u: np.ndarray, max_speed: float, dt: float, start: float = 0.0) -> np.ndarray:
    """Targets u (nstep, nu) slewed at no more than `max_speed` rad/s (0: no limit)."""
    if max_speed <= 0 or u.size == 0:
        return u
    return _slew(np.ascontiguousarray(u, dtype=np.float64), float(max_speed * dt), float(start))


def sine_peak_speed(amplitude: float, frequency: float, joint_range_deg: float) -> float:
    """Peak speed (rad/s) of the target R * amplitude * sin(2 pi f t)."""
    return 2 * np.pi * frequency * amplitude * float(np.deg2rad(joint_range_deg))


def max_full_swing_frequency(max_speed: float, joint_range_deg: float) -> float:
    """The highest frequency at which a full-range sine (amplitude 1) stays within the limit."""
    return max_speed / (2 * np.pi * float(np.deg2rad(joint_range_deg)))


class PeriodicController:
    """Sine targets per actuated joint, in actuator order (= `body.joints`)."""

    closed_loop = False

    def __init__(self, body: Body, joint_range_deg: float, max_speed: float = 0.0):
        j = body.joints
        self.amplitude = body.amplitude[j]
        self.phase = body.phase[j]
        self.offset = body.offset[j]
        self.frequency = float(body.frequency)
        self.range = float(np.deg2rad(joint_range_deg))
        self.max_speed = float(max_speed)

    def targets(self, nstep: int, dt: float, settle_steps: int) -> np.ndarray:
        """The commanded targets before the servo's speed limit."""
        k = np.arange(nstep, dtype=np.float64)
        t = np.maximum(k - settle_steps, 0.0) * dt  # time since the end of settling
        moving = (k >= settle_steps)[:, None]
        wave = np.sin(2 * np.pi * self.frequency * t[:, None] + self.phase[None, :])
        u = self.offset[None, :] + np.where(moving, self.amplitude[None, :] * wave, 0.0)
        return self.range * np.clip(u, -1.0, 1.0)

    def control_sequence(self, nstep: int, dt: float, settle_steps: int) -> np.ndarray:
        return rate_limit(self.targets(nstep, dt, settle_steps), self.max_speed, dt)
