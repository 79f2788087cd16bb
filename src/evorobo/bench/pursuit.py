"""`evorobo bench pursuit`: the exact kernel beside the RK4 kernel, and the RK4 kernel beside a
NumPy twin vectorised over lanes.

Per case: robot-seconds per second of the exact kernel (`evorobo.tasks.pursuit.kernel`, at its
chosen step) and of the RK4 kernel (`evorobo.tasks.pursuit.rk4`, the first kernel built, at the
case's chosen step: A 0.05 s, B 0.02 s), timed side by side (interleaved repeats, medians) on a
study-sized generation (300 random genomes x 5 trials, T drawn in [20, 90] s), and the accuracy of
each against RK4 at 1 ms (the step study's criterion: mean relative fitness error over 100 random
genomes x 4 trials).

The NumPy twin implements the RK4 kernel's model step for step with whole-array operations, the
same counter-based hash in uint64 numpy arithmetic, and the same order of floating-point
operations (its RK4 step is the kernel's own `rk4.rk4_step`, run on arrays of lanes), so the two
agree to rounding; the benchmark checks 1e-9 before it reports a speed.
"""

from __future__ import annotations

import math
import time
from typing import TYPE_CHECKING, Any

import numba
import numpy as np

from evorobo.tasks.pursuit import accuracy, lane_loops, sim
from evorobo.tasks.pursuit.lane_loops import RK4
from evorobo.tasks.pursuit.model import (
    MORPH_HIGH,
    MORPH_LOW,
    P_DISC_R,
    P_RANGE2,
    TARGET_ACTION_CDF,
    Arena,
)
from evorobo.tasks.pursuit.rk4 import rk4_step

if TYPE_CHECKING:
    from collections.abc import Iterable

    from numpy.typing import ArrayLike

RK4_DT = {"A": 0.05, "B": 0.02}  # the steps chosen for the RK4 kernel (the first kernel built)

_GOLD = np.uint64(0x9E3779B97F4A7C15)


def _mix(z):
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


def _hash(seed, stream, a, b, c):
    with np.errstate(over="ignore"):
        h = _mix(np.uint64(seed) ^ _GOLD)
        for x in (stream, a, b, c):
            h = _mix((h ^ np.asarray(x).astype(np.uint64)) + _GOLD)
    return h


def _normal(h):
    with np.errstate(over="ignore"):
        u1 = ((h >> np.uint64(11)).astype(np.float64) + 0.5) * (1.0 / 2.0**53)
        u2 = (_mix(h + _GOLD) >> np.uint64(11)).astype(np.float64) * (1.0 / 2.0**53)
    return np.sqrt(-2.0 * np.log(u1)) * np.cos(2.0 * math.pi * u2)


def _sensor(rx, ry, th, pos, axis, width, tx, ty, eps, sr, disc_r=0.0, lim2=math.inf):
    px = rx + sr * np.cos(th + pos)
    py = ry + sr * np.sin(th + pos)
    half = 0.5 * width
    seen = width > 0.0
    if disc_r > 0.0 or lim2 < math.inf:  # disc detection, a range limit (kernel.sensor_on)
        d2 = (tx - px) * (tx - px) + (ty - py) * (ty - py)
        seen = seen & (d2 <= lim2)
        if disc_r > 0.0:
            inside = d2 <= disc_r * disc_r
            half = half + np.arcsin(np.minimum(disc_r / np.sqrt(np.maximum(d2, 1e-300)), 1.0))
    a = np.arctan2(ty - py, tx - px) - (th + axis) + eps
    a = a - 2.0 * math.pi * np.floor((a + math.pi) / (2.0 * math.pi))
    on = seen & (np.abs(a) < half)
    if disc_r > 0.0:
        on = on | (seen & inside)
    return on.astype(np.int64)


def numpy_lanes(tables: np.ndarray, morphs_rad: np.ndarray, arena: Arena, setups: np.ndarray,
                seed: int | np.uint64, keys: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Lane i = (individual i // m, trial i % m); every trial must have the same length."""
    n, m = len(tables), len(setups)
    ind = np.repeat(np.arange(n), m)
    trial = np.tile(np.arange(m), n)
    key = np.asarray(keys)[ind]
    st = setups[trial]
    if np.any(st[:, 6] != st[0, 6]):
        raise ValueError("the NumPy twin needs trials of one length")
    mo = morphs_rad[ind]
    tab = tables[ind].astype(np.int64)
    dt, mass, inertia, r = arena.dt, arena.mass, arena.inertia, arena.radius
    cv = arena.c_v
    cw = cv * r * r
    rw = arena.wheel_radius
    vt, dd, half, sr = arena.v_target, arena.distance, arena.side / 2 - r, arena.sensor_radius
    nsd, nclip = math.radians(arena.sensor_sd_deg), math.radians(arena.sensor_clip_deg)
    w_in = arena.weight_inside
    t0 = cv * arena.v_robot * rw / 2.0
    nsub = round(arena.sample / dt)
    robot_q = arena.torques()  # the robot's motor readings
    target_q = arena.target_torques()
    P = arena.pack()
    disc_r, lim2 = float(P[P_DISC_R]), float(P[P_RANGE2])
    rx, ry, th, tx, ty, phi = (st[:, c].copy() for c in range(6))
    v = np.zeros(len(ind))
    w = np.zeros(len(ind))
    tv = np.zeros(len(ind))
    tw = np.zeros(len(ind))
    wheeled = arena.target == "two-wheeled"
    tt0 = cv * vt * rw / 2.0
    tforce = np.zeros(len(ind))
    ttorque = np.zeros(len(ind))
    if arena.sensor_axis == "radial":
        ax_l, ax_r = mo[:, 0] + mo[:, 2], -(mo[:, 3] + mo[:, 5])
    else:
        ax_l, ax_r = mo[:, 2], -mo[:, 5]

    def cost(d):
        return np.where(d < dd, w_in, 1.0) * ((d - dd) * (d - dd))

    d = np.sqrt((rx - tx) * (rx - tx) + (ry - ty) * (ry - ty))
    f_prev, d_prev = cost(d), d
    acc_f = np.zeros(len(ind))
    acc_d = np.zeros(len(ind))
    h2 = 0.5 * dt
    for k in range(int(st[0, 6])):
        e_l = np.clip(nsd * _normal(_hash(seed, 1, key, trial, 2 * k)), -nclip, nclip)
        e_r = np.clip(nsd * _normal(_hash(seed, 1, key, trial, 2 * k + 1)), -nclip, nclip)
        s_l = _sensor(rx, ry, th, mo[:, 0], ax_l, mo[:, 1], tx, ty, e_l, sr, disc_r, lim2)
        s_r = _sensor(rx, ry, th, -mo[:, 3], ax_r, mo[:, 4], tx, ty, e_r, sr, disc_r, lim2)
        act = tab[np.arange(len(ind)), 2 * s_l + s_r]
        q = robot_q[act]
        if arena.stop == "brake":
            v = np.where(act == 4, 0.0, v)
            w = np.where(act == 4, 0.0, w)
        force = t0 * (q[:, 0] + q[:, 1]) / rw
        torque = t0 * (q[:, 1] - q[:, 0]) * r / rw
        if wheeled:
            if k % arena.target_hold == 0:
                u = _uniform(_hash(seed, 2, trial, k // arena.target_hold, 1))
                q = target_q[np.searchsorted(TARGET_ACTION_CDF, u, side="right").clip(0, 4)]
                tforce = tt0 * (q[:, 0] + q[:, 1]) / rw
                ttorque = tt0 * (q[:, 1] - q[:, 0]) * r / rw
        else:
            phi = phi + arena.target_turn_sd * _normal(_hash(seed, 2, trial, k, 0))
            vtx, vty = vt * np.cos(phi), vt * np.sin(phi)
        for _ in range(nsub):
            rx, ry, th, v, w = rk4_step(rx, ry, th, v, w, force, torque, dt, mass, inertia, cv, cw)
            if wheeled:
                tx, ty, phi, tv, tw = rk4_step(tx, ty, phi, tv, tw, tforce, ttorque, dt, mass,
                                               inertia, cv, cw)
            else:
                tx = tx + vtx * dt
                ty = ty + vty * dt
            rx, ry, tx, ty, phi, turned = _contacts(rx, ry, th, tx, ty, phi, r, half,
                                                    not wheeled)
            if not wheeled and turned.any():
                vtx, vty = vt * np.cos(phi), vt * np.sin(phi)
            v = np.where(np.abs(v) < arena.flush, 0.0, v)
            w = np.where(np.abs(w) < arena.flush, 0.0, w)
            tv = np.where(np.abs(tv) < arena.flush, 0.0, tv)
            tw = np.where(np.abs(tw) < arena.flush, 0.0, tw)
            d = np.sqrt((rx - tx) * (rx - tx) + (ry - ty) * (ry - ty))
            f = cost(d)
            acc_f += h2 * (f_prev + f)
            acc_d += h2 * (d_prev + d)
            f_prev, d_prev = f, d
    total = st[0, 6] * arena.sample
    return (acc_f / total).reshape(n, m), (acc_d / total).reshape(n, m)


def _uniform(h):
    return (h >> np.uint64(11)).astype(np.float64) * (1.0 / 2.0**53)


def _contacts(rx, ry, th, tx, ty, phi, r, half, mirror=True):
    phi0 = phi.copy()
    for _ in range(2):
        dx, dy = rx - tx, ry - ty
        d2 = dx * dx + dy * dy
        hit = d2 < 4.0 * r * r
        if hit.any():
            d = np.sqrt(d2)
            ok = d > 1e-12
            sd = np.where(ok, d, 1.0)
            nx = np.where(ok, dx / sd, -np.cos(th))
            ny = np.where(ok, dy / sd, -np.sin(th))
            pen = np.where(hit, 2.0 * r - d, 0.0)
            rx, ry = rx + 0.5 * pen * nx, ry + 0.5 * pen * ny
            tx, ty = tx - 0.5 * pen * nx, ty - 0.5 * pen * ny
        rx = np.clip(rx, -half, half)
        ry = np.clip(ry, -half, half)
        out = np.abs(tx) > half
        tx = np.where(out, np.copysign(half, tx), tx)
        if mirror:
            phi = np.where(out & (np.cos(phi) * tx > 0.0), math.pi - phi, phi)
        out = np.abs(ty) > half
        ty = np.where(out, np.copysign(half, ty), ty)
        if mirror:
            phi = np.where(out & (np.sin(phi) * ty > 0.0), -phi, phi)
    dx, dy = rx - tx, ry - ty
    d2 = dx * dx + dy * dy
    hit = (d2 < 4.0 * r * r) & (d2 > 1e-24)
    if hit.any():
        d = np.where(hit, np.sqrt(d2), 1.0)
        pen = np.where(hit, 2.0 * r - d, 0.0)
        rx = np.where(hit, np.clip(rx + pen * dx / d, -half, half), rx)
        ry = np.where(hit, np.clip(ry + pen * dy / d, -half, half), ry)
    return rx, ry, tx, ty, phi, phi != phi0


def _compile(arena, seed):
    tables, morphs = accuracy.random_genomes(2, 0)
    sim.evaluate(tables, morphs, arena.with_(t_min=0.2, t_max=0.2), seed, 1)


def numpy_twin(lanes: int = 600, seconds: float = 20.0, dt: float = 0.05, repeats: int = 3,
               trials: int = 2, seed: int = 7, **model: Any) -> dict:
    """The RK4 kernel against its NumPy twin: same steps, same answers, speeds."""
    arena = Arena("A", dt=dt, t_min=seconds, t_max=seconds, init_half=1.5, integrator="rk4",
                  **model)
    n = max(1, lanes // trials)
    rng = np.random.default_rng(0)
    tables = rng.integers(0, 5, (n, 4)).astype(np.int8)
    morphs = np.radians(rng.uniform(MORPH_LOW, MORPH_HIGH, (n, 6)))
    st = sim.setups(arena, seed, trials)
    keys = np.arange(n, dtype=np.int64)
    P = arena.pack()
    steps = n * trials * int(st[0, 6]) * round(arena.sample / dt)
    lane_loops.evaluate_lanes(RK4, tables[:2], morphs[:2], P, st, np.uint64(seed), keys[:2])  # jit
    tk, tn = [], []
    for _ in range(repeats):  # interleaved so both see the same machine load
        t = time.perf_counter()
        fk, dk = lane_loops.evaluate_lanes(RK4, tables, morphs, P, st, np.uint64(seed), keys)
        tk.append(time.perf_counter() - t)
        t = time.perf_counter()
        fn, dn = numpy_lanes(tables, morphs, arena, st, seed, keys)
        tn.append(time.perf_counter() - t)
    err = float(max(np.abs(fk - fn).max(), np.abs(dk - dn).max()))
    mk, mn = float(np.median(tk)), float(np.median(tn))
    return {"lanes": n * trials, "seconds_per_lane": seconds, "dt": dt,
            "steps_per_lane": steps // (n * trials), "kernel_s": mk, "numpy_s": mn,
            "lane_steps_per_s": steps / mk, "numpy_lane_steps_per_s": steps / mn,
            "robot_seconds_per_s": n * trials * seconds / mk,
            "numpy_robot_seconds_per_s": n * trials * seconds / mn,
            "speedup_vs_numpy": mn / mk, "max_abs_diff": err, "agree_1e-9": err <= 1e-9}


def bench_case(case: str, dt: float = 0.05, rk4_dt: float | None = None, genomes: int = 300,
               trials: int = 5, accuracy_genomes: int = 100, accuracy_trials: int = 4,
               repeats: int = 3, seed: int = 7, **model: Any) -> dict:
    """One case of `evorobo bench pursuit`: robot-seconds per second of the exact kernel and the
    RK4 kernel (and its NumPy twin) on a study-sized generation, and their accuracy against RK4 at
    1 ms."""
    rk4_dt = RK4_DT[case] if rk4_dt is None else rk4_dt
    fast = Arena(case, dt=dt, integrator="exact", **model)
    slow = Arena(case, dt=rk4_dt, integrator="rk4", **model)
    # accuracy against RK4 at 1 ms (the step study's criterion and genomes)
    tab, mor = accuracy.random_genomes(accuracy_genomes, 2024)
    ref = accuracy.reference_fitness(case, tab, mor, 2024, accuracy_trials, **model)
    acc = {}
    for name, arena in (("exact", fast), ("rk4", slow)):
        f = sim.evaluate(tab, mor, arena, 2024, accuracy_trials)[0]
        acc[name] = {"dt": arena.dt, **accuracy.accuracy_row(f, ref),
                     "within_1_percent": bool(accuracy.accuracy_row(f, ref)["mean_rel"] < 0.01)}
    # speed: one study-sized generation, the two kernels interleaved
    tables, morphs = accuracy.random_genomes(genomes, seed)
    robot_seconds = genomes * float(sim.setups(fast, seed, trials)[:, 6].sum()) * fast.sample
    _compile(fast, seed)
    _compile(slow, seed)
    tf, ts = [], []
    for _ in range(repeats):
        t = time.perf_counter()
        sim.evaluate(tables, morphs, fast, seed, trials)
        tf.append(time.perf_counter() - t)
        t = time.perf_counter()
        sim.evaluate(tables, morphs, slow, seed, trials)
        ts.append(time.perf_counter() - t)
    mf, ms = float(np.median(tf)), float(np.median(ts))
    return {"case": case, "dt": dt, "rk4_dt": rk4_dt, "lanes": genomes * trials,
            "robot_seconds": robot_seconds, "exact_s": mf, "rk4_s": ms,
            "robot_seconds_per_s": robot_seconds / mf,
            "rk4_robot_seconds_per_s": robot_seconds / ms, "speedup_vs_rk4": ms / mf,
            "accuracy": {"reference": f"rk4 at {accuracy.REFERENCE_DT} s",
                         "genomes": accuracy_genomes, "trials": accuracy_trials, **acc}}


def run_bench(cases: Iterable[str] = ("A", "B"), dt: float = 0.05, rk4_dt: dict | None = None,
              genomes: int = 300,
              trials: int = 5, accuracy_genomes: int = 100, accuracy_trials: int = 4,
              lanes: int = 600, seconds: float = 20.0, repeats: int = 3, seed: int = 7,
              **model: Any) -> dict:
    """`evorobo bench pursuit`: `bench_case` for each case, with the threads and the model
    named."""
    rk4_dt = rk4_dt or {}
    out = {"threads": numba.get_num_threads(), "repeats": repeats,
           "sensor_axis": model.get("sensor_axis", "radial"),
           "target": model.get("target", "two-wheeled"), "cases": {}}
    for case in cases:
        out["cases"][case] = bench_case(case, dt, rk4_dt.get(case), genomes, trials,
                                        accuracy_genomes, accuracy_trials, repeats, seed,
                                        **model)
    twin = numpy_twin(lanes, seconds, rk4_dt.get("A", RK4_DT["A"]), repeats, seed=seed, **model)
    out["numpy"] = twin
    out["speedup_vs_numpy"] = twin["speedup_vs_numpy"]
    out["agree_1e-9"] = twin["agree_1e-9"]
    out["max_abs_diff"] = twin["max_abs_diff"]
    return out
