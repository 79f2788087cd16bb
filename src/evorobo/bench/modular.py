"""`evorobo bench modular`: evorobo's episode path against a bare MuJoCo loop.

Both step the same model with the same control sequence for the same number of steps. The bare
loop is what one would write by hand: compile the MJCF once, then ``data.ctrl[:] = u[k];
mj_step`` in Python. evorobo's path is the evaluator (cache off): genome-free body -> MJCF ->
compile -> control sequence -> `mujoco.rollout` -> fitness. Timings are interleaved, repeated
and reported as medians of CPU time (the process's own seconds: other jobs on a shared
machine disturb it less than wall time); `overhead_vs_bare` = evorobo time / bare time - 1
(negative: faster). Also measured: one batched rollout call over several models against one
call per model, and the same episode with unshrunk collision boxes.
"""

from __future__ import annotations

import statistics
import time
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from evorobo.tasks.modular.body import Body, ModuleSpec
    from evorobo.tasks.modular.sim import Episode


def bench_body(n_modules: int = 8) -> Body:
    """A fixed body: a chain along x with legs, hinges everywhere (deterministic)."""
    from evorobo.tasks.modular.body import BodyBuilder, perpendicular_axes

    rng = np.random.default_rng(12345)
    b = BodyBuilder(n_modules)
    faces = [0, 2, 3, 0, 2, 3, 0, 4, 2, 3, 0, 2, 3, 0, 2, 3, 0, 2, 3, 0]
    last = 0
    for k in range(1, n_modules):
        f = faces[k - 1]
        idx = b.attach(last, f, perpendicular_axes(f)[k % 2], rng.uniform(0.3, 0.9),
                       rng.uniform(0, 2 * np.pi), rng.uniform(-0.2, 0.2))
        if f == 0 and idx >= 0:
            last = idx
    return b.build(1.2)


def run_bench(modules: int = 8, duration: float = 10.0, repeats: int = 5) -> dict:
    """`evorobo bench modular`: one modular-robot episode through evorobo's evaluator against a
    bare MuJoCo loop (medians of `repeats`), and where an episode's time goes."""
    import mujoco

    from evorobo.tasks.modular.body import ModuleSpec
    from evorobo.tasks.modular.control import PeriodicController
    from evorobo.tasks.modular.evaluator import ModularEvaluator
    from evorobo.tasks.modular.mjcf import model_xml
    from evorobo.tasks.modular.sim import Episode, run_episodes

    spec = ModuleSpec()
    ep = Episode(duration=duration)
    body = bench_body(modules)
    xml = model_xml(body, spec, None, ep.timestep)
    ctrl = PeriodicController(body, spec.joint_range).control_sequence(
        ep.nstep, ep.timestep, ep.settle_steps)
    evaluator = ModularEvaluator(lambda pop, i: pop[i], spec, ep, cache_size=0)

    def bare():
        m = mujoco.MjModel.from_xml_string(xml)
        d = mujoco.MjData(m)
        for k in range(ep.nstep):
            d.ctrl[:] = ctrl[k]
            mujoco.mj_step(m, d)
        return float(d.sensordata[0])

    def ours():
        return float(evaluator.evaluate_arrays([body])[0][0])

    bodies = [bench_body(modules) for _ in range(4)]

    def batched():
        run_episodes(bodies, spec, ep)

    def single():
        for b in bodies:
            evaluator.runner(b, spec, ep)

    unshrunk = ModuleSpec(shrink=0.0)

    def no_shrink():
        evaluator.runner(body, unshrunk, ep)

    t_bare, t_ours, t_batch, t_single, t_noshrink = [], [], [], [], []
    for _ in range(repeats):  # interleaved so that load from other processes hits both
        for fn, acc in ((bare, t_bare), (ours, t_ours), (batched, t_batch), (single, t_single),
                        (no_shrink, t_noshrink)):
            t0 = time.process_time()  # CPU time: the machine is shared, wall time is noisy
            fn()
            acc.append(time.process_time() - t0)
    mb, mo = statistics.median(t_bare), statistics.median(t_ours)
    m = mujoco.MjModel.from_xml_string(xml)
    return {
        "modules": body.n_modules,
        "joints": int(len(body.joints)),
        "timestep": ep.timestep,
        "episode_seconds": duration,
        "steps": ep.nstep,
        "repeats": repeats,
        "clock": "process CPU time",
        "sim_seconds_per_wall_second": duration / mo,
        "bare_sim_seconds_per_wall_second": duration / mb,
        "overhead_vs_bare": mo / mb - 1.0,
        "evorobo_episode_seconds_median": mo,
        "bare_episode_seconds_median": mb,
        "batched_rollout_vs_single_calls": statistics.median(t_batch) / statistics.median(
            t_single),
        "speedup_from_shrunk_boxes": statistics.median(t_noshrink) / mo,
        "model_nbody": int(m.nbody),
        "model_ngeom": int(m.ngeom),
        "mujoco": mujoco.__version__,
    }


# MuJoCo's stage timers that add up to (most of) a step; the rest of mjTIMER_STEP is "other"
# (the acceleration stage, sensors, the timers' own calls)
TIMED_STAGES = ("mjTIMER_POS_KINEMATICS", "mjTIMER_POS_INERTIA", "mjTIMER_COL_BROAD",
                "mjTIMER_COL_NARROW", "mjTIMER_POS_MAKE", "mjTIMER_POS_PROJECT",
                "mjTIMER_VELOCITY", "mjTIMER_ACTUATION", "mjTIMER_CONSTRAINT",
                "mjTIMER_ADVANCE")


def _rollout_seconds(model, data, state, ctrl, nstep: int, repeats: int) -> float:
    import statistics

    from mujoco import rollout

    ts = []
    for _ in range(repeats):
        t0 = time.process_time()
        rollout.rollout(model, data, state, ctrl[None], nstep=nstep)
        ts.append(time.process_time() - t0)
    return statistics.median(ts)


def profile_body(body: Body, spec: ModuleSpec, episode: Episode, repeats: int = 5,
                 steps: tuple[float, ...] = (0.001, 0.002, 0.004, 0.005)) -> dict:
    """Where an episode's time goes: CPU microseconds per step of the whole episode in
    `rollout` as it is, with contacts off (`mjDSBL_CONTACT`: no collision detection, no
    contact constraints) and with the constraint solver off (`mjDSBL_CONSTRAINT`); contacts
    and solver iterations per step; the shares of MuJoCo's own stage timers (read through a
    Python clock callback, which itself costs time: shares of the timed stages, not absolute
    times); and the cost of the same episode at other time steps."""
    import dataclasses

    import mujoco

    from evorobo.tasks.modular.sim import prepare

    model, data, state, ctrl = prepare(body, spec, episode)
    n = episode.nstep
    out = {"modules": body.n_modules, "hinges": int(len(body.joints)), "task": episode.task,
           "timestep": episode.timestep, "steps": n, "ngeom": int(model.ngeom)}
    full = _rollout_seconds(model, data, state, ctrl, n, repeats)
    out["us_per_step"] = 1e6 * full / n
    for name, bit in (("no_contacts", mujoco.mjtDisableBit.mjDSBL_CONTACT),
                      ("no_constraints", mujoco.mjtDisableBit.mjDSBL_CONSTRAINT)):
        m2, d2, s2, c2 = prepare(body, spec, episode)
        m2.opt.disableflags |= int(bit)
        out[f"us_per_step_{name}"] = 1e6 * _rollout_seconds(m2, d2, s2, c2, n, repeats) / n
    out["contact_share"] = 1.0 - out["us_per_step_no_contacts"] / out["us_per_step"]
    d = mujoco.MjData(model)
    mujoco.mj_setState(model, d, state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    ncon, niter = np.empty(n), np.empty(n)
    mujoco.set_mjcb_time(time.process_time)  # CPU time: other jobs do not count
    try:
        for k in range(n):
            d.ctrl[:] = ctrl[k]
            mujoco.mj_step(model, d)
            ncon[k], niter[k] = d.ncon, d.solver_niter[0]
        timers = {t: float(d.timer[int(getattr(mujoco.mjtTimer, t))].duration)
                  for t in TIMED_STAGES + ("mjTIMER_STEP",)}
    finally:
        mujoco.set_mjcb_time(None)
    step = timers.pop("mjTIMER_STEP")
    shares = {t.removeprefix("mjTIMER_").lower(): v / step for t, v in timers.items()}
    shares["other"] = 1.0 - sum(shares.values())
    out["stage_shares"] = shares
    out["contacts_per_step"] = float(ncon.mean())
    out["solver_iterations_per_step"] = float(niter.mean())
    out["solver"] = {"solver": int(model.opt.solver), "cone": int(model.opt.cone),
                     "iterations": int(model.opt.iterations),
                     "integrator": int(model.opt.integrator)}
    out["by_timestep"] = {}
    for dt in steps:
        ep = dataclasses.replace(episode, timestep=dt)
        m3, d3, s3, c3 = prepare(body, spec, ep)
        sec = _rollout_seconds(m3, d3, s3, c3, ep.nstep, repeats)
        out["by_timestep"][str(dt)] = {"episode_ms": 1e3 * sec,
                                       "us_per_step": 1e6 * sec / ep.nstep}
    return out


def run_profile(repeats: int = 5) -> dict:
    """`profile_body` on the bench body (plane, 8 modules) and on a 12-module stairs body."""
    import mujoco

    from evorobo.tasks.modular import handbuilt
    from evorobo.tasks.modular.body import ModuleSpec
    from evorobo.tasks.modular.sim import Episode

    spec = ModuleSpec()
    rng = np.random.default_rng(7)
    (hook,) = handbuilt.by_name(["stairs-hook-long"])
    b = hook.body()
    j = b.joints
    stairs_body = type(b)(cells=b.cells, parent=b.parent, face=b.face, axis=b.axis,
                          amplitude=np.where(b.axis >= 0, 0.6, 0.0),
                          phase=np.where(b.axis >= 0, rng.uniform(0, 2 * np.pi, b.n_modules),
                                         0.0),
                          offset=np.zeros(b.n_modules), frequency=1.0)
    assert len(j) == len(stairs_body.joints)
    return {"plane_bench_body": profile_body(bench_body(8), spec, Episode(), repeats),
            "stairs_12_modules": profile_body(stairs_body, spec, Episode(task="stairs"),
                                              repeats),
            "clock": "process CPU time, medians", "repeats": repeats,
            "mujoco": mujoco.__version__}
