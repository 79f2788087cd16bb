"""Numba kernel: a whole population x trials of the pursuit arena in one parallel call.

One lane = one (individual, trial). `_lane` runs the whole trial (every sensor sample, every
sub-interval) as scalar code; `lane_loops.evaluate_lanes` is the `prange` loop. This module is the
"exact" integrator (model.py): between two sensor samples the torques are constant, so the speed
v, the turn rate w and the heading theta of each body have closed forms,

    v(t) = v_inf + (v0 - v_inf) exp(-t / tau_v),          tau_v = M / c_v
    w(t) = w_inf + (w0 - w_inf) exp(-t / tau_w),          tau_w = I / c_w
    theta(t) = theta0 + w_inf t + (w0 - w_inf) tau_w (1 - exp(-t / tau_w)),

and only the position needs quadrature: 2-point Gauss-Legendre on each interval. A sensor period
(0.1 s) is first flown as one interval; when the two bodies overlap at its end or at its
(Hermite) midpoint, the period is flown again in sub-intervals of dt (0.05 s by default) with the
impacts resolved after each by the projection of the RK4 kernel (`rk4.py`, the first kernel
built, kept as the reference).
A body beyond a wall is projected back at the end of its interval (the tangential motion is kept
either way, so walls need no sub-intervals). Eq. 1 is integrated by Simpson's rule on each
interval, the midpoint positions from the cubic Hermite interpolant of the end positions and
velocities.

All random numbers come from a counter-based hash (`draws`: splitmix64 chained over a key):

    sensor error:    (seed, 1, individual key, trial, 2 * sample + sensor)
    target heading:  (seed, 2, trial, sample, 0)   -- heading-walk target, shared by individuals
    target action:   (seed, 2, trial, block, 1)    -- two-wheeled target, block = sample // hold
    trial start:     (seed, 3, trial, draw, 0)     -- shared by every individual
    G-P noise:       (seed, 4, individual key, gene, 0)

so results never depend on threads, batch layout or worker count. The hash prefix of a lane is
computed once; a sensor's recognition error (clipped to +-3 deg) is only drawn when the target
lies within 3 deg of one of its edges, since elsewhere it cannot change the reading (the value of
a draw depends only on its key, so skipping one changes nothing else). Under disc detection or
a range limit (`model.Arena.sensor_detect`, `sensor_range`) a reading takes `_read_reach`: the
same skip, against the wedge widened by the disc's half-angle asin(r / distance).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from evorobo.tasks.pursuit.draws import (
    STREAM_SENSOR,
    key_last,
    key_prefix,
    normal,
)
from evorobo.tasks.pursuit.lane import (
    flush_speeds,
    heading_step,
    lane_params,
    lane_start,
    record_row,
    robot_inputs,
    sensor_error,
    sensor_params,
    target_draw,
    target_inputs,
)
from evorobo.tasks.pursuit.model import (
    P_AXIS_RADIAL,
    P_CV,
    P_CW,
    P_DT,
    P_INERTIA,
    P_MASS,
    P_NOISE_CLIP,
    P_NOISE_SD,
    P_SENSOR_R,
    P_VROBOT,
)

TWO_PI = 2.0 * math.pi
TRACE_COLS = ("time", "robot_x", "robot_y", "heading", "speed", "target_x", "target_y",
              "left", "right", "action")
STOP_ACTION = 4
_GL = 0.5 / math.sqrt(3.0)  # 2-point Gauss-Legendre nodes at (1/2 -+ _GL) dt, weights dt / 2
_EDGE_MARGIN = 1e-9  # rad: a reading this close to certain is computed with its error anyway


@njit(cache=True, inline="always")
def sensor_on(rx: float, ry: float, th: float, pos: float, axis: float, width: float,
              tx: float, ty: float, eps: float, sr: float, disc_r: float, lim2: float) -> int:
    """1 when the target's centre (disc_r 0) or its disc of radius disc_r overlaps the wedge of
    full width `width` whose apex is the sensor (at angle `pos` on the circle of radius sr) and
    whose axis is at `axis` from the heading, and the centre lies within sqrt(lim2) of the
    sensor; eps is the recognition error (it turns the bearing). A disc at distance d > disc_r
    overlaps the wedge when its bearing is within half the width plus asin(disc_r / d); a
    wedge of width 0 sees nothing."""
    if width <= 0.0:
        return 0
    px = rx + sr * math.cos(th + pos)
    py = ry + sr * math.sin(th + pos)
    half = 0.5 * width
    if disc_r > 0.0 or lim2 < math.inf:
        d2 = (tx - px) * (tx - px) + (ty - py) * (ty - py)
        if d2 > lim2:
            return 0
        if disc_r > 0.0:
            if d2 <= disc_r * disc_r:
                return 1
            half += math.asin(disc_r / math.sqrt(d2))
    a = math.atan2(ty - py, tx - px) - (th + axis) + eps
    a = a - TWO_PI * math.floor((a + math.pi) / TWO_PI)
    return 1 if abs(a) < half else 0


@njit(cache=True, inline="always")
def sensor_axes(morph: np.ndarray, radial: bool) -> tuple[float, float, float, float]:
    """Mounting angles and axis directions (from the heading) of L and R, radians."""
    a_l, g_l, a_r, g_r = morph[0], morph[2], morph[3], morph[5]
    if radial:
        return a_l, a_l + g_l, -a_r, -(a_r + g_r)
    return a_l, g_l, -a_r, -g_r


@njit(cache=True)
def sensor_thresholds(half_w: float, nclip: float) -> tuple[float, float]:
    """tan of the half-angles within which a reading is ON whatever its error (-1: none) and
    beyond which it is OFF whatever its error."""
    lo = half_w - nclip - _EDGE_MARGIN
    t_in = math.tan(lo) if lo > 0.0 else -1.0
    t_out = math.tan(min(half_w + nclip + _EDGE_MARGIN, 0.5 * math.pi - 1e-6))
    return t_in, t_out


@njit(cache=True, inline="always")
def _read(rx, ry, th, c, s, mx, my, ca, sa, t_in, t_out, pos, axis, width, tx, ty, nsd, nclip,
          hpref, ctr, sr, disc_r, lim2):
    """A sensor reading. The target is tested against the wedge widened and narrowed by the
    largest recognition error (no trigonometry); only in between is the error drawn and the
    reading computed as `sensor_on` does. Disc detection and a range limit: `_read_reach`."""
    dx = tx - (rx + (c * mx - s * my))
    dy = ty - (ry + (s * mx + c * my))
    ux = c * ca - s * sa  # the axis direction
    uy = s * ca + c * sa
    along = dx * ux + dy * uy
    across = abs(dx * uy - dy * ux)
    if disc_r > 0.0 or lim2 < math.inf:
        return _read_reach(rx, ry, th, dx, dy, along, across, pos, axis, width, tx, ty, nsd,
                           nclip, hpref, ctr, sr, disc_r, lim2)
    if along > 0.0 and across < t_in * along:
        return 1
    if along <= 0.0 or across > t_out * along:
        return 0
    e = min(max(nsd * normal(key_last(hpref, ctr)), -nclip), nclip)
    return sensor_on(rx, ry, th, pos, axis, width, tx, ty, e, sr, 0.0, math.inf)


_REL = 1e-9  # a squared distance this close (relative) to a limit is computed in full


@njit(cache=True, inline="always")
def _read_reach(rx, ry, th, dx, dy, along, across, pos, axis, width, tx, ty, nsd, nclip, hpref,
                ctr, sr, disc_r, lim2):
    """`_read` under disc detection or a range limit: beyond the range OFF; within it, the
    bearing (from the axis) against the wedge widened by the disc's half-angle, widened and
    narrowed by the largest recognition error; only near an edge or a limit is the error drawn
    and the reading computed as `sensor_on` does."""
    d2 = dx * dx + dy * dy
    if d2 > lim2 * (1.0 + _REL):
        return 0
    if d2 < lim2 * (1.0 - _REL):
        r2 = disc_r * disc_r
        if disc_r > 0.0 and d2 < r2 * (1.0 - _REL):
            return 1
        if disc_r == 0.0 or d2 > r2 * (1.0 + _REL):
            half = 0.5 * width
            if disc_r > 0.0:
                half += math.asin(disc_r / math.sqrt(d2))
            ang = math.atan2(across, along)  # the unsigned bearing from the axis
            if ang < half - nclip - _EDGE_MARGIN:
                return 1
            if ang > half + nclip + _EDGE_MARGIN:
                return 0
    e = min(max(nsd * normal(key_last(hpref, ctr)), -nclip), nclip)
    return sensor_on(rx, ry, th, pos, axis, width, tx, ty, e, sr, disc_r, lim2)


@njit(cache=True, inline="always")
def _sincos_small(x):
    """(cos x, sin x) for |x| <= 1 by Taylor polynomials (error < 1e-17), exact libm beyond."""
    if abs(x) > 1.0:
        return math.cos(x), math.sin(x)
    z = x * x
    sn = x * (1.0 + z * (-1.0 / 6 + z * (1.0 / 120 + z * (-1.0 / 5040 + z * (
        1.0 / 362880 + z * (-1.0 / 39916800 + z * (1.0 / 6227020800 + z * (
            -1.0 / 1307674368000 + z * (1.0 / 355687428096000)))))))))
    cs = 1.0 + z * (-0.5 + z * (1.0 / 24 + z * (-1.0 / 720 + z * (1.0 / 40320 + z * (
        -1.0 / 3628800 + z * (1.0 / 479001600 + z * (-1.0 / 87178291200 + z * (
            1.0 / 20922789888000 + z * (-1.0 / 6402373705728000)))))))))
    return cs, sn


@njit(cache=True, inline="always")
def _weight(d, dd, w_in):
    return (w_in if d < dd else 1.0) * ((d - dd) * (d - dd))


@njit(cache=True)
def resolve_contacts(rx: float, ry: float, th: float, tx: float, ty: float, phi: float,
                     r: float, half: float,
                     mirror: bool) -> tuple[float, float, float, float, float]:
    """Project overlapping bodies apart (robot-target: half each, equal masses); a heading-walk
    target (`mirror`) that reaches a wall has its heading mirrored. Speeds are left alone."""
    for _ in range(2):
        dx = rx - tx
        dy = ry - ty
        d2 = dx * dx + dy * dy
        mind = 2.0 * r
        if d2 < mind * mind:
            d = math.sqrt(d2)
            if d > 1e-12:
                nx, ny = dx / d, dy / d
            else:
                nx, ny = -math.cos(th), -math.sin(th)
            pen = mind - d
            rx += 0.5 * pen * nx
            ry += 0.5 * pen * ny
            tx -= 0.5 * pen * nx
            ty -= 0.5 * pen * ny
        rx = min(max(rx, -half), half)
        ry = min(max(ry, -half), half)
        if tx > half or tx < -half:
            tx = half if tx > half else -half
            if mirror and math.cos(phi) * tx > 0.0:
                phi = math.pi - phi
        if ty > half or ty < -half:
            ty = half if ty > half else -half
            if mirror and math.sin(phi) * ty > 0.0:
                phi = -phi
    # still overlapping: the target is held by a wall, so the robot takes the whole correction
    dx = rx - tx
    dy = ry - ty
    d2 = dx * dx + dy * dy
    if d2 < 4.0 * r * r and d2 > 1e-24:
        d = math.sqrt(d2)
        pen = 2.0 * r - d
        rx = min(max(rx + pen * dx / d, -half), half)
        ry = min(max(ry + pen * dy / d, -half), half)
    return rx, ry, tx, ty, phi


@njit(cache=True)
def flow_constants(P: np.ndarray, dt: float) -> np.ndarray:
    """(E_v at the two nodes and the end, E_w likewise, tau_w (1 - E_w) likewise, node times
    and dt) for the closed-form flow over one sub-interval of length dt."""
    tv = P[P_MASS] / P[P_CV]
    tw = P[P_INERTIA] / P[P_CW]
    c = np.empty(12)
    t1, t2 = dt * (0.5 - _GL), dt * (0.5 + _GL)
    c[0], c[1], c[2] = math.exp(-t1 / tv), math.exp(-t2 / tv), math.exp(-dt / tv)
    ew1, ew2, ewh = math.exp(-t1 / tw), math.exp(-t2 / tw), math.exp(-dt / tw)
    c[3], c[4], c[5] = ew1, ew2, ewh
    c[6], c[7], c[8] = tw * (1.0 - ew1), tw * (1.0 - ew2), tw * (1.0 - ewh)
    c[9], c[10], c[11] = t1, t2, dt
    return c


@njit(cache=True, inline="always")
def _flow(x, y, th, c, s, v, w, vinf, winf, C):
    """One sub-interval of constant torques: exact v, w, theta; 2-point Gauss-Legendre x, y.
    (c, s) = (cos th, sin th) in and out: the node and end directions are (c, s) rotated by
    their (small) heading changes."""
    dv = v - vinf
    dw = w - winf
    k1, q1 = _sincos_small(winf * C[9] + dw * C[6])
    k2, q2 = _sincos_small(winf * C[10] + dw * C[7])
    dh = winf * C[11] + dw * C[8]
    kh, qh = _sincos_small(dh)
    v1 = vinf + dv * C[0]
    v2 = vinf + dv * C[1]
    hw = 0.5 * C[11]
    x += hw * (v1 * (c * k1 - s * q1) + v2 * (c * k2 - s * q2))
    y += hw * (v1 * (s * k1 + c * q1) + v2 * (s * k2 + c * q2))
    return (x, y, th + dh, c * kh - s * qh, s * kh + c * qh, vinf + dv * C[2],
            winf + dw * C[5])


@njit(cache=True, inline="always")
def _steps(rx, ry, th, v, w, c, s, tx, ty, phi, tv, tw, tc, ts, vinf, winf, tvinf, twinf,
           wheeled, vt, nsub, C, r, half, dd, w_in, flush, probe):
    """nsub sub-intervals of both bodies with the inputs held; returns the new state, the
    integrals of Eq. 1's integrand and of the distance, and False when `probe` is set and the
    bodies touch at the end or at the (Hermite) midpoint of an interval (the state returned is
    then to be discarded)."""
    h = C[11]
    h8 = 0.125 * h
    acc_f = 0.0
    acc_d = 0.0
    d0 = math.sqrt((rx - tx) * (rx - tx) + (ry - ty) * (ry - ty))
    f0 = _weight(d0, dd, w_in)
    for _ in range(nsub):
        ux0, uy0 = v * c, v * s
        x0, y0 = rx, ry
        rx, ry, th, c, s, v, w = _flow(rx, ry, th, c, s, v, w, vinf, winf, C)
        qx0, qy0 = tx, ty
        if wheeled:
            sx0, sy0 = tv * tc, tv * ts
            tx, ty, phi, tc, ts, tv, tw = _flow(tx, ty, phi, tc, ts, tv, tw, tvinf, twinf, C)
            sx1, sy1 = tv * tc, tv * ts
        else:
            sx0, sy0 = vt * tc, vt * ts
            tx += sx0 * h
            ty += sy0 * h
            sx1, sy1 = sx0, sy0
        dx = rx - tx
        dy = ry - ty
        touch = dx * dx + dy * dy < 4.0 * r * r
        if touch or abs(rx) > half or abs(ry) > half or abs(tx) > half or abs(ty) > half:
            if probe and touch:
                return rx, ry, th, v, w, c, s, tx, ty, phi, tv, tw, tc, ts, 0.0, 0.0, False
            rx, ry, tx, ty, phi2 = resolve_contacts(rx, ry, th, tx, ty, phi, r, half,
                                                    not wheeled)
            if phi2 != phi:
                phi = phi2
                tc, ts = math.cos(phi), math.sin(phi)
        ux1, uy1 = v * c, v * s
        # Hermite midpoints of both bodies, then Simpson's rule on the sub-interval
        mx = 0.5 * (x0 + rx) + h8 * (ux0 - ux1)
        my = 0.5 * (y0 + ry) + h8 * (uy0 - uy1)
        nx = 0.5 * (qx0 + tx) + h8 * (sx0 - sx1)
        ny = 0.5 * (qy0 + ty) + h8 * (sy0 - sy1)
        dm = math.sqrt((mx - nx) * (mx - nx) + (my - ny) * (my - ny))
        if probe and dm < 2.0 * r:  # a graze within the interval
            return rx, ry, th, v, w, c, s, tx, ty, phi, tv, tw, tc, ts, 0.0, 0.0, False
        d1 = math.sqrt((rx - tx) * (rx - tx) + (ry - ty) * (ry - ty))
        f1 = _weight(d1, dd, w_in)
        acc_f += (h / 6.0) * (f0 + 4.0 * _weight(dm, dd, w_in) + f1)
        acc_d += (h / 6.0) * (d0 + 4.0 * dm + d1)
        f0 = f1
        d0 = d1
        v, w, tv, tw = flush_speeds(v, w, tv, tw, flush)
    return rx, ry, th, v, w, c, s, tx, ty, phi, tv, tw, tc, ts, acc_f, acc_d, True


@njit(cache=True, inline="always")
def _period(rx, ry, th, v, w, c, s, tx, ty, phi, tv, tw, tc, ts, vinf, winf, tvinf, twinf,
            wheeled, vt, nsub, C, Cc, r, half, dd, w_in, flush):
    """One sensor period of both bodies with the inputs held: one interval of the whole period
    (constants Cc) when the bodies do not touch at its end or its midpoint (walls are resolved
    at the end), else nsub sub-intervals of dt (constants C) with the impacts resolved after
    each. Returns the new state and the period's integrals of Eq. 1's integrand and of the
    distance."""
    if nsub > 1:
        out = _steps(rx, ry, th, v, w, c, s, tx, ty, phi, tv, tw, tc, ts, vinf, winf, tvinf,
                     twinf, wheeled, vt, 1, Cc, r, half, dd, w_in, flush, True)
        if out[16]:
            return out[:16]
    return _steps(rx, ry, th, v, w, c, s, tx, ty, phi, tv, tw, tc, ts, vinf, winf, tvinf, twinf,
                  wheeled, vt, nsub, C, r, half, dd, w_in, flush, False)[:16]


@njit(cache=True)
def _lane(table, morph, P, setup, seed, ind, trial, trace, rec):
    (r, vt, dd, half, sr, sample, nsd, nclip, turn_sd, w_in, nsub, flush, wheeled, hold,
     brake) = lane_params(P)
    vr = P[P_VROBOT]
    C = flow_constants(P, P[P_DT])
    Cc = flow_constants(P, sample)
    pos_l, ax_l, pos_r, ax_r = sensor_axes(morph, P[P_AXIS_RADIAL] != 0.0)
    b_l, b_r = morph[1], morph[4]
    mxl, myl = sr * math.cos(pos_l), sr * math.sin(pos_l)
    mxr, myr = sr * math.cos(pos_r), sr * math.sin(pos_r)
    cal, sal = math.cos(ax_l), math.sin(ax_l)
    car, sar = math.cos(ax_r), math.sin(ax_r)
    til, tol = sensor_thresholds(0.5 * b_l, nclip)
    tir, tor = sensor_thresholds(0.5 * b_r, nclip)
    hsens = key_prefix(seed, STREAM_SENSOR, ind, trial)
    disc_r, lim2 = sensor_params(P)

    rx, ry, th, tx, ty, phi, n_samples = lane_start(setup)
    v = w = tv = tw = 0.0
    c, s = math.cos(th), math.sin(th)
    tc, ts = math.cos(phi), math.sin(phi)
    tvinf = twinf = 0.0
    acc_f = 0.0
    acc_d = 0.0
    for k in range(n_samples):
        s_l = 0
        s_r = 0
        if b_l > 0.0:
            s_l = _read(rx, ry, th, c, s, mxl, myl, cal, sal, til, tol, pos_l, ax_l, b_l, tx,
                        ty, nsd, nclip, hsens, 2 * k, sr, disc_r, lim2)
        if b_r > 0.0:
            s_r = _read(rx, ry, th, c, s, mxr, myr, car, sar, tir, tor, pos_r, ax_r, b_r, tx,
                        ty, nsd, nclip, hsens, 2 * k + 1, sr, disc_r, lim2)
        act = table[2 * s_l + s_r]
        if rec:
            record_row(trace[k], k * sample, rx, ry, th, v, tx, ty, s_l, s_r, act)
        vinf, winf = robot_inputs(P, act, vr, r)
        if brake and act == STOP_ACTION:
            v = 0.0
            w = 0.0
        if wheeled:
            if k % hold == 0:
                tvinf, twinf = target_inputs(P, target_draw(seed, trial, k // hold), vt, r)
        else:
            phi += turn_sd * heading_step(seed, trial, k)
            tc, ts = math.cos(phi), math.sin(phi)
        (rx, ry, th, v, w, c, s, tx, ty, phi, tv, tw, tc, ts, f, d) = _period(
            rx, ry, th, v, w, c, s, tx, ty, phi, tv, tw, tc, ts, vinf, winf, tvinf, twinf,
            wheeled, vt, nsub, C, Cc, r, half, dd, w_in, flush)
        acc_f += f
        acc_d += d
    total = n_samples * sample
    return acc_f / total, acc_d / total


STATE_SIZE = 10  # (rx, ry, th, v, w, tx, ty, phi, target speed, target turn rate)


@njit(cache=True)
def advance(state: np.ndarray, act: int, P: np.ndarray, seed: int | np.uint64, trial: int,
            k: int) -> tuple[float, float]:
    """Sensor period k for step-wise users (the Gymnasium env): the same physics as `_lane`,
    the target's random input drawn as there. Returns the period's integrals of Eq. 1's
    integrand and of the distance."""
    (r, vt, dd, half, _, sample, _, _, turn_sd, w_in, nsub, flush, wheeled, hold,
     brake) = lane_params(P)
    C = flow_constants(P, P[P_DT])
    Cc = flow_constants(P, sample)
    rx, ry, th, v, w = state[0], state[1], state[2], state[3], state[4]
    tx, ty, phi, tv, tw = state[5], state[6], state[7], state[8], state[9]
    vinf, winf = robot_inputs(P, act, P[P_VROBOT], r)
    if brake and act == STOP_ACTION:
        v = w = 0.0
    if wheeled:
        tvinf, twinf = target_inputs(P, target_draw(seed, trial, k // hold), vt, r)
    else:
        tvinf = twinf = 0.0
        phi += turn_sd * heading_step(seed, trial, k)
    (rx, ry, th, v, w, c, s, tx, ty, phi, tv, tw, tc, ts, f, d) = _period(
        rx, ry, th, v, w, math.cos(th), math.sin(th), tx, ty, phi, tv, tw, math.cos(phi),
        math.sin(phi), vinf, winf, tvinf, twinf, wheeled, vt, nsub, C, Cc, r, half, dd, w_in,
        flush)
    state[0], state[1], state[2], state[3], state[4] = rx, ry, th, v, w
    state[5], state[6], state[7], state[8], state[9] = tx, ty, phi, tv, tw
    return f, d


@njit(cache=True)
def sense(state: np.ndarray, morph: np.ndarray, P: np.ndarray, seed: int | np.uint64, key: int,
          trial: int, k: int) -> tuple[int, int]:
    """The two sensor bits at sample k (with the recognition error of `_lane`)."""
    nsd = P[P_NOISE_SD]
    nclip = P[P_NOISE_CLIP]
    sr = P[P_SENSOR_R]
    disc_r, lim2 = sensor_params(P)
    pos_l, ax_l, pos_r, ax_r = sensor_axes(morph, P[P_AXIS_RADIAL] != 0.0)
    e_l = sensor_error(seed, key, trial, 2 * k, nsd, nclip)
    e_r = sensor_error(seed, key, trial, 2 * k + 1, nsd, nclip)
    s_l = sensor_on(state[0], state[1], state[2], pos_l, ax_l, morph[1], state[5], state[6], e_l,
                    sr, disc_r, lim2)
    s_r = sensor_on(state[0], state[1], state[2], pos_r, ax_r, morph[4], state[5], state[6], e_r,
                    sr, disc_r, lim2)
    return s_l, s_r
