"""Type I / Type II on the states a robot actually meets (docs/symmetry-study.md,
"Type I and Type II on the states the robot meets").

`analysis.analyse` classifies an individual from its whole 4-entry table. The chapter classifies
what the robot does: Type I "divides the state space into two regions and assigns two actions"
(the robot "has two visual sensors, but actually uses only one"); Type II assigns MOVE_F, MOVE_B,
TURN_L and TURN_R around the actual cross point. A table entry the robot never reaches (a sensor
that never sees the target where the robot keeps it) does not count. Here the met states are
measured from traces:

1. `trials` traced trials (`sim.trace`, the arena's own model, recognition error included, no
   G-P noise; seed `seed`, trial t of that seed) give, at every sensor sample, the sensor state
   (L, R) as read and the target's position in the robot's body frame.
2. Occupancy: the share of samples in each state 00, 01, 10, 11 (L then R). A state is *met* when
   its share is at least `min_share` (default 1 % of the samples).
3. Regions: the met states grouped by the action the table assigns them. The sensors used are
   those whose bit changes the action between two met states that differ in that bit only.
4. Type I: the met states carry exactly two actions and the action is a function of one sensor's
   bit over the met states (L alone or R alone).
5. The met annulus: the distances from the robot's centre at which the target was met (the
   `quantile` .. 1 - `quantile` range of the sampled distances, default 1 %..99 %). The actual
   cross point C_pa: among the cross points of `analysis.cross_points` that lie in the met annulus
   and whose four sectors show at least 3 distinct actions, the functionally symmetric one nearest
   the heading, else the one nearest the heading. Type II: all four states are met and C_pa is
   functionally symmetric (MOVE_F in front, MOVE_B behind, TURN_L left, TURN_R right of it).
6. Other: the rest (one action only, three or four regions without symmetry, ...).
7. Type I is scored twice, by structure and by behaviour (docs/symmetry-study.md, "Causes
   judged against the model"): by *structure* it is Type I above (one sensor used, two actions);
   by *behaviour* it is *forward* when the states in which its used sensor sees the target all
   take MOVE_F and the target then lies ahead of the robot (body-frame x > 0) in at least half
   of those samples: the chapter's "MOVE_F is arranged in the right front of the robot". Every
   other Type I is *backward* (in practice MOVE_B on a target seen behind or to one side). The
   side the target is seen on is `seen_bearing_deg` (the median bearing of the target in those
   samples, positive to the left); a mirror image is seen on the other side and counts alike,
   as the landscape's mirror classes do.

`structure(c)` names the five structures of the census (`census.py`): "I-forward",
"I-backward", "II", "cross4" (an actual cross point with four distinct actions around it, not
symmetric) and "other".

`evorobo pursuit classify` prints this for one robot; the symmetry study classifies every elite
this way unless its `classify` reading is "table" (the whole-table reading of `analysis`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from evorobo.tasks.pursuit.model import ACTIONS, MOVE_F, Arena
from evorobo_studies.symmetry.analysis.robot import (
    DEFAULT_NEAR,
    DEFAULT_REACH,
    CrossPoint,
    cross_points,
    sensing,
    sensor_geometry,
    structural_indices,
)

STATES = ("00", "01", "10", "11")  # index 2L + R, the table's order
MIN_SHARE = 0.01
QUANTILE = 0.01
TRIALS = 5
SEED = 10**9 + 9


@dataclass
class Classification:
    """A robot's type on the states it meets: the occupancy of each sensor state, the regions of
    one action, the sensors used, and its cross points."""
    kind: str  # "I", "II" or "other"
    occupancy: list[float]  # share of samples per state 00, 01, 10, 11
    met: list[int]  # met states (indices 2L + R)
    regions: list[dict]  # [{"action": name, "states": ["10", ...], "share": x}]
    sensors_used: tuple[str, ...]
    annulus: tuple[float, float]  # met target distances, m
    cross: list[CrossPoint] = field(default_factory=list)  # all geometric cross points
    actual: CrossPoint | None = None
    symmetric: bool = False
    samples: int = 0
    indices: tuple[float, float, float] = (0.0, 0.0, 0.0)
    bias_deg: float | None = None  # Type I: the used sensor's visual axis from the heading
    forward: bool | None = None  # Type I by behaviour: MOVE_F toward a target seen ahead
    seen_bearing_deg: float | None = None  # Type I: the target's median bearing when seen

    @property
    def theta_cpa(self) -> float | None:
        return None if self.actual is None else self.actual.theta_deg

    def to_json(self) -> dict:
        def cp(c):
            return {"x": c.x, "y": c.y, "theta_deg": c.theta_deg,
                    "distance": float(np.hypot(c.x, c.y)),
                    "probes": [ACTIONS[a] for a in c.probes], "symmetric": c.symmetric}

        return {"type": self.kind, "sensors_used": list(self.sensors_used),
                "occupancy": {s: self.occupancy[i] for i, s in enumerate(STATES)},
                "met_states": [STATES[i] for i in self.met], "regions": self.regions,
                "annulus_m": list(self.annulus), "theta_cpa": self.theta_cpa,
                "actual_cross_point": None if self.actual is None else cp(self.actual),
                "cross_points": [cp(c) for c in self.cross],
                "functionally_symmetric": self.symmetric, "samples": self.samples,
                "structural_indices": list(self.indices), "type_i_bias_deg": self.bias_deg,
                "type_i_forward": self.forward, "type_i_seen_bearing_deg": self.seen_bearing_deg,
                "structure": structure(self)}


STRUCTURES = ("I-forward", "I-backward", "II", "cross4", "other")


def structure(c: Classification) -> str:
    """The census's five structures (module docstring, 7)."""
    if c.kind == "I":
        return "I-forward" if c.forward else "I-backward"
    if c.kind == "II":
        return "II"
    if c.actual is not None and c.actual.distinct == 4:
        return "cross4"
    return "other"


def occupancy(table, morph_deg, arena: Arena, trials: int = TRIALS, seed: int = SEED):
    """(states int[n], body-frame target x, y float[n]) over `trials` traced trials."""
    from evorobo.tasks.pursuit import sim

    states, bx, by = [], [], []
    for t in range(trials):
        _, _, rows = sim.trace(table, morph_deg, arena, seed, trial=t, key=0)
        rx, ry, th, tx, ty = rows[:, 1], rows[:, 2], rows[:, 3], rows[:, 5], rows[:, 6]
        dx, dy = tx - rx, ty - ry
        c, s = np.cos(th), np.sin(th)
        bx.append(c * dx + s * dy)
        by.append(-s * dx + c * dy)
        states.append(2 * rows[:, 7].astype(int) + rows[:, 8].astype(int))
    return np.concatenate(states), np.concatenate(bx), np.concatenate(by)


def classify_states(table, morph_deg, states, bx, by, sensor_axis: str = "radial",
                    min_share: float = MIN_SHARE, quantile: float = QUANTILE,
                    reach: float = DEFAULT_REACH, near: float = DEFAULT_NEAR,
                    **sensing) -> Classification:
    """The classification of one individual from its sampled states and target positions
    (`sensing`: the arena's sensor readings for the cross points, `robot.sensing(arena)`)."""
    t = np.asarray(table, dtype=np.int64).reshape(4)
    states = np.asarray(states, dtype=np.int64)
    n = len(states)
    occ = (np.bincount(states, minlength=4) / max(n, 1)).tolist()
    met = [i for i in range(4) if n and occ[i] >= min_share]
    # regions: met states by action
    regions = []
    for a in dict.fromkeys(int(t[i]) for i in met):
        members = [i for i in met if t[i] == a]
        regions.append({"action": ACTIONS[a], "states": [STATES[i] for i in members],
                        "share": float(sum(occ[i] for i in members))})
    used = []
    for name, bit in (("L", 2), ("R", 1)):
        if any(t[i] != t[i ^ bit] for i in met if (i ^ bit) in met):
            used.append(name)

    def function_of(bit):  # the action over the met states depends on this bit only
        return all(t[i] == t[j] for i in met for j in met if (i & bit) == (j & bit))

    kind = "other"
    if len(regions) == 2 and (function_of(2) or function_of(1)):
        kind = "I"
        if not used:  # e.g. met states 00 and 11: the action follows either bit
            used = ["L"] if function_of(2) else ["R"]
    dist = np.hypot(bx, by)
    annulus = ((float(np.quantile(dist, quantile)), float(np.quantile(dist, 1 - quantile)))
               if n else (float("nan"), float("nan")))
    cps = cross_points(t, morph_deg, reach, near, sensor_axis=sensor_axis, **sensing)
    inside = [c for c in cps if annulus[0] <= float(np.hypot(c.x, c.y)) <= annulus[1]]
    cand = [c for c in inside if c.distinct >= 3]
    sym = [c for c in cand if c.symmetric] if len(met) == 4 else []
    pool = sym or cand
    actual = min(pool, key=lambda c: abs(c.theta_deg)) if pool else None
    if kind != "I" and sym:
        kind = "II"
    bias = forward = bearing = None
    if kind == "I":
        geo = sensor_geometry(morph_deg, sensor_axis=sensor_axis)
        bias = float(np.degrees(geo[0 if used[0] == "L" else 1][1]))
        forward, bearing = _behaviour(t, met, 2 if used[0] == "L" else 1, states, bx, by)
    return Classification(kind, occ, met, regions, tuple(used), annulus, cps, actual,
                          bool(sym), n, structural_indices(morph_deg), bias, forward, bearing)


def _behaviour(t, met, bit, states, bx, by) -> tuple[bool, float | None]:
    """A Type I's behaviour (module docstring, 7): (forward, the target's median bearing in
    degrees while the used sensor sees it)."""
    on = [i for i in met if i & bit]
    seen = np.isin(states, on)
    if not on or not seen.any():
        return False, None
    x, y = np.asarray(bx)[seen], np.asarray(by)[seen]
    bearing = float(np.degrees(np.median(np.arctan2(y, x))))
    ahead = float(np.mean(x > 0))
    return bool(all(int(t[i]) == MOVE_F for i in on) and ahead >= 0.5), bearing


def classify(table, morph_deg, arena: Arena, trials: int = TRIALS, seed: int = SEED,
             min_share: float = MIN_SHARE, quantile: float = QUANTILE) -> Classification:
    """Trace the robot in `arena` and classify it on the states it meets (module docstring)."""
    states, bx, by = occupancy(table, morph_deg, arena, trials, seed)
    return classify_states(table, morph_deg, states, bx, by, arena.sensor_axis, min_share,
                           quantile, **sensing(arena))
