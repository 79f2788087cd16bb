"""The RK4 kernel of the pursuit arena (`integrator = "rk4"`): the first kernel built, kept as
the reference of the step study (1 ms) and of `evorobo bench pursuit`.

Classic RK4 on (x, y, theta, v, w) of each body with the torques held, impacts resolved after
every step, Eq. 1 by the trapezoid rule on the step grid. The model (sensor geometry, target
process, random keys) is the one of kernel.py and model.py, and so is the code of what does not
depend on the integrator (lane set-up, trace rows, random inputs: lane.py's inline helpers); only
the integration differs. Its hash is computed in full for every draw and every recognition error is
drawn, as before.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numba import njit

from evorobo.tasks.pursuit.kernel import (
    STOP_ACTION,
    _weight,
    resolve_contacts,
    sensor_axes,
    sensor_on,
)
from evorobo.tasks.pursuit.lane import (
    flush_speeds,
    heading_step,
    lane_params,
    lane_start,
    record_row,
    robot_torques,
    sensor_error,
    sensor_params,
    target_draw,
)
from evorobo.tasks.pursuit.model import (
    P_AXIS_RADIAL,
    P_CV,
    P_CW,
    P_DT,
    P_INERTIA,
    P_MASS,
    P_TARGET_TORQUE,
    P_VROBOT,
    P_WHEEL,
)

if TYPE_CHECKING:
    from typing import TypeVar

    _F = TypeVar("_F", float, np.ndarray)


def rk4_step(x: _F, y: _F, th: _F, v: _F, w: _F, force: _F, torque: _F, dt: float, m: float,
             inertia: float, cv: float, cw: float) -> tuple[_F, _F, _F, _F, _F]:
    """One classic RK4 step of Eq. 2 in body coordinates with the torques held, on floats or on
    NumPy arrays of lanes (the bench's NumPy twin runs it so); `_rk4` is its Numba build."""
    def rates(heading, speed, turn):  # the heading's direction and Eq. 2's accelerations
        return (np.cos(heading), np.sin(heading), (force - cv * speed) / m,
                (torque - cw * turn) / inertia)

    h2 = 0.5 * dt
    c1, s1, dv1, dw1 = rates(th, v, w)
    th2, v2, w2 = th + h2 * w, v + h2 * dv1, w + h2 * dw1
    c2, s2, dv2, dw2 = rates(th2, v2, w2)
    th3, v3, w3 = th + h2 * w2, v + h2 * dv2, w + h2 * dw2
    c3, s3, dv3, dw3 = rates(th3, v3, w3)
    th4, v4, w4 = th + dt * w3, v + dt * dv3, w + dt * dw3
    c4, s4, dv4, dw4 = rates(th4, v4, w4)
    x = x + dt / 6.0 * (v * c1 + 2.0 * (v2 * c2) + 2.0 * (v3 * c3) + v4 * c4)
    y = y + dt / 6.0 * (v * s1 + 2.0 * (v2 * s2) + 2.0 * (v3 * s3) + v4 * s4)
    th = th + dt / 6.0 * (w + 2.0 * w2 + 2.0 * w3 + w4)
    v = v + dt / 6.0 * (dv1 + 2.0 * dv2 + 2.0 * dv3 + dv4)
    w = w + dt / 6.0 * (dw1 + 2.0 * dw2 + 2.0 * dw3 + dw4)
    return x, y, th, v, w


_rk4 = njit(cache=True, inline="always")(rk4_step)


@njit(cache=True, inline="always")
def _substep(rx, ry, th, v, w, tx, ty, phi, tv, tw, vtx, vty, force, torque, tforce, ttorque,
             wheeled, dt, m, inertia, cv, cw, r, half, vt, flush):
    """One integration step of both bodies, then impacts and denormal flushing."""
    rx, ry, th, v, w = _rk4(rx, ry, th, v, w, force, torque, dt, m, inertia, cv, cw)
    if wheeled:
        tx, ty, phi, tv, tw = _rk4(tx, ty, phi, tv, tw, tforce, ttorque, dt, m, inertia, cv, cw)
    else:
        tx += vtx * dt
        ty += vty * dt
    dx = rx - tx
    dy = ry - ty
    if (dx * dx + dy * dy < 4.0 * r * r or abs(rx) > half or abs(ry) > half
            or abs(tx) > half or abs(ty) > half):
        rx, ry, tx, ty, phi2 = resolve_contacts(rx, ry, th, tx, ty, phi, r, half, not wheeled)
        if phi2 != phi:
            phi = phi2
            vtx = vt * math.cos(phi)
            vty = vt * math.sin(phi)
    v, w, tv, tw = flush_speeds(v, w, tv, tw, flush)
    return rx, ry, th, v, w, tx, ty, phi, tv, tw, vtx, vty


@njit(cache=True)
def _lane(table, morph, P, setup, seed, ind, trial, trace, rec):
    (r, vt, dd, half, sr, sample, nsd, nclip, turn_sd, w_in, nsub, flush, wheeled, hold,
     brake) = lane_params(P)
    dt = P[P_DT]
    m = P[P_MASS]
    inertia = P[P_INERTIA]
    rw = P[P_WHEEL]
    cv = P[P_CV]
    cw = P[P_CW]
    t0 = cv * P[P_VROBOT] * rw / 2.0
    tt0 = cv * vt * rw / 2.0
    pos_l, ax_l, pos_r, ax_r = sensor_axes(morph, P[P_AXIS_RADIAL] != 0.0)
    b_l, b_r = morph[1], morph[4]
    disc_r, lim2 = sensor_params(P)

    rx, ry, th, tx, ty, phi, n_samples = lane_start(setup)
    v = w = tv = tw = 0.0
    tforce = ttorque = vtx = vty = 0.0
    d = math.sqrt((rx - tx) * (rx - tx) + (ry - ty) * (ry - ty))
    f_prev = _weight(d, dd, w_in)
    d_prev = d
    acc_f = 0.0
    acc_d = 0.0
    h2 = 0.5 * dt
    for k in range(n_samples):
        e_l = sensor_error(seed, ind, trial, 2 * k, nsd, nclip)
        e_r = sensor_error(seed, ind, trial, 2 * k + 1, nsd, nclip)
        s_l = sensor_on(rx, ry, th, pos_l, ax_l, b_l, tx, ty, e_l, sr, disc_r, lim2)
        s_r = sensor_on(rx, ry, th, pos_r, ax_r, b_r, tx, ty, e_r, sr, disc_r, lim2)
        act = table[2 * s_l + s_r]
        if rec:
            record_row(trace[k], k * sample, rx, ry, th, v, tx, ty, s_l, s_r, act)
        q_l, q_r = robot_torques(P, act)
        force = t0 * (q_l + q_r) / rw
        torque = t0 * (q_r - q_l) * r / rw
        if brake and act == STOP_ACTION:  # STOP read as "brake": the robot stops at once
            v = 0.0
            w = 0.0
        if wheeled:
            if k % hold == 0:
                ta = P_TARGET_TORQUE + 2 * target_draw(seed, trial, k // hold)
                tforce = tt0 * (P[ta] + P[ta + 1]) / rw
                ttorque = tt0 * (P[ta + 1] - P[ta]) * r / rw
        else:
            phi += turn_sd * heading_step(seed, trial, k)
            vtx = vt * math.cos(phi)
            vty = vt * math.sin(phi)
        for _ in range(nsub):
            rx, ry, th, v, w, tx, ty, phi, tv, tw, vtx, vty = _substep(
                rx, ry, th, v, w, tx, ty, phi, tv, tw, vtx, vty, force, torque, tforce, ttorque,
                wheeled, dt, m, inertia, cv, cw, r, half, vt, flush)
            d = math.sqrt((rx - tx) * (rx - tx) + (ry - ty) * (ry - ty))
            f = _weight(d, dd, w_in)
            acc_f += h2 * (f_prev + f)
            acc_d += h2 * (d_prev + d)
            f_prev = f
            d_prev = d
    total = n_samples * sample
    return acc_f / total, acc_d / total
