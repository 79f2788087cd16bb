"""The pieces of a pursuit lane that do not depend on the integrator, shared by the exact
kernel (`kernel.py`) and the RK4 kernel (`rk4.py`): the packed parameters a lane reads, a
trial's start, a trace row, the robot's torques, the random inputs (recognition errors, the
target's actions and heading steps; keys in kernel.py's docstring) and the denormal flush.
All are inlined into the kernels' lanes (measured: no slower than the copies they replace)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from numba import njit

from evorobo.tasks.pursuit.draws import (
    STREAM_SENSOR,
    STREAM_TARGET,
    key_hash,
    normal,
    target_action,
    uniform,
)
from evorobo.tasks.pursuit.model import (
    P_D,
    P_DISC_R,
    P_FLUSH,
    P_H,
    P_NOISE_CLIP,
    P_NOISE_SD,
    P_NSUB,
    P_RADIUS,
    P_RANGE2,
    P_SAMPLE,
    P_SENSOR_R,
    P_STOP_BRAKE,
    P_TARGET_HOLD,
    P_TARGET_TORQUE,
    P_TARGET_WHEELED,
    P_TORQUE,
    P_TURN_SD,
    P_VTARGET,
    P_WEIGHT_IN,
)

if TYPE_CHECKING:
    import numpy as np


@njit(cache=True, inline="always")
def robot_torques(P: np.ndarray, act: int) -> tuple[float, float]:
    """The robot's (left, right) wheel torques of an action in units of T0: the arena's motor
    readings, from the packed parameters (model.Arena.torques)."""
    return P[P_TORQUE + 2 * act], P[P_TORQUE + 2 * act + 1]


@njit(cache=True, inline="always")
def robot_inputs(P: np.ndarray, act: int, vmax: float, r: float) -> tuple[float, float]:
    """Terminal speed and turn rate of a robot action: its torques from the packed parameters
    (the arena's motor readings), in units of c_v vmax R_t / 2."""
    q_l, q_r = robot_torques(P, act)
    return vmax * 0.5 * (q_l + q_r), vmax * 0.5 * (q_r - q_l) / r


@njit(cache=True, inline="always")
def target_inputs(P: np.ndarray, act: int, vmax: float, r: float) -> tuple[float, float]:
    """Terminal speed and turn rate of a random target action: its torques from the packed
    parameters (model.Arena.target_torques), in units of c_v vmax R_t / 2."""
    q_l, q_r = P[P_TARGET_TORQUE + 2 * act], P[P_TARGET_TORQUE + 2 * act + 1]
    return vmax * 0.5 * (q_l + q_r), vmax * 0.5 * (q_r - q_l) / r


@njit(cache=True, inline="always")
def sensor_params(P: np.ndarray) -> tuple[float, float]:
    """(radius of the detected disc, 0 for the centre; squared limit on the distance from a
    sensor to the target's centre, inf when unbounded)."""
    return P[P_DISC_R], P[P_RANGE2]


@njit(cache=True, inline="always")
def lane_params(P: np.ndarray) -> tuple[float, float, float, float, float, float, float, float,
                                        float, float, int, float, bool, int, bool]:
    """The lane constants both kernels read from the packed parameters: (radius, target speed,
    D, half side less the radius, sensor radius, sensor period, recognition error sd and clip,
    heading-walk turn sd, Eq. 1's inside weight, steps per period, flush threshold, two-wheeled
    target, target hold, STOP brakes)."""
    r = P[P_RADIUS]
    return (r, P[P_VTARGET], P[P_D], 0.5 * P[P_H] - r, P[P_SENSOR_R], P[P_SAMPLE], P[P_NOISE_SD],
            P[P_NOISE_CLIP], P[P_TURN_SD], P[P_WEIGHT_IN], int(P[P_NSUB]), P[P_FLUSH],
            P[P_TARGET_WHEELED] != 0.0, int(P[P_TARGET_HOLD]), P[P_STOP_BRAKE] != 0.0)


@njit(cache=True, inline="always")
def lane_start(setup: np.ndarray) -> tuple[float, float, float, float, float, float, int]:
    """A trial's start (robot x, y, heading, target x, y, heading) and its number of samples."""
    return setup[0], setup[1], setup[2], setup[3], setup[4], setup[5], int(setup[6])


@njit(cache=True, inline="always")
def record_row(row: np.ndarray, t: float, rx: float, ry: float, th: float, v: float, tx: float,
               ty: float, s_l: int, s_r: int, act: int) -> None:
    """One trace row (columns TRACE_COLS)."""
    row[0] = t
    row[1], row[2], row[3], row[4] = rx, ry, th, v
    row[5], row[6] = tx, ty
    row[7], row[8], row[9] = s_l, s_r, act


@njit(cache=True, inline="always")
def sensor_error(seed: int | np.uint64, key: int, trial: int, ctr: int, nsd: float,
                 nclip: float) -> float:
    """The recognition error of sensor reading `ctr` (2 * sample + sensor), clipped."""
    return min(max(nsd * normal(key_hash(seed, STREAM_SENSOR, key, trial, ctr)), -nclip), nclip)


@njit(cache=True, inline="always")
def target_draw(seed: int | np.uint64, trial: int, block: int) -> int:
    """The two-wheeled target's random action for a block of `hold` samples."""
    return target_action(uniform(key_hash(seed, STREAM_TARGET, trial, block, 1)))


@njit(cache=True, inline="always")
def heading_step(seed: int | np.uint64, trial: int, k: int) -> float:
    """The heading-walk target's standard normal heading step at sample k."""
    return normal(key_hash(seed, STREAM_TARGET, trial, k, 0))


@njit(cache=True, inline="always")
def flush_speeds(v: float, w: float, tv: float, tw: float,
                 flush: float) -> tuple[float, float, float, float]:
    """Speeds and turn rates below `flush` set to 0 (no subnormal floats)."""
    if abs(v) < flush:
        v = 0.0
    if abs(w) < flush:
        w = 0.0
    if abs(tv) < flush:
        tv = 0.0
    if abs(tw) < flush:
        tw = 0.0
    return v, w, tv, tw
