"""Analysis definitions of the symmetry chapter, on one individual (table + morphology).

Body frame: robot centre at the origin, heading along +x, left is +y, angles counter-clockwise.
Sensor L sits at angle +alpha_L on the 0.04 m circle with its visual axis at alpha_L + gamma_L
from the heading (`sensor_axis="radial"`, the default: gamma is measured from the radial
direction at the mounting point) or at gamma_L (`"heading"`); sensor R is mirrored (-alpha_R,
-alpha_R - gamma_R or -gamma_R); each sees a wedge of full width beta from its position. The
state-action space is the action chosen when the target is at each point (no recognition error).

- Structural indices: |aL - aR|, |bL - bR|, |gL - gR| (degrees).
- Cross points C_p: intersections of an edge ray of L's wedge with an edge ray of R's (at most 4),
  kept when at least `near` (default 0.12 m: the target's centre cannot come closer) and at most
  `reach` (default sqrt(2) H, the largest distance in the arena) from the robot's centre.
  theta_cp: signed angle between the heading and the line from the centre to C_p (degrees).
- Around a cross point, four probe points at C +- eps u and C +- eps u_perp (u the unit vector
  from the centre to C, u_perp its left normal) give the actions in front of, behind, left and
  right of C. A cross point is *symmetric* when they are MOVE_F, MOVE_B, TURN_L, TURN_R.
- Actual cross point C_pa: among the cross points whose probes show at least 3 distinct actions
  (the action regions meet there, it is not just one sensor's edge), the symmetric one if any,
  else the one nearest the heading; theta_cpa is its angle.
- Type I: the table depends on one sensor only and uses two actions (a sensor with beta = 0 is
  never ON). Type II: functionally symmetric (it has a symmetric actual cross point). Other: the
  rest.
- The sensor readings of the arena (`sensing(arena)`, keyword arguments of the functions below;
  none at the defaults): under disc detection (`disc`, the target's radius) a sensor's ON region
  for the target's centre is its wedge widened by the disc, whose edges are the edge rays moved
  outward by `disc` (the cross points are theirs); under a range limit (`sensor_range`) nothing
  is ON beyond it, and no cross point lies beyond it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from evorobo.tasks.pursuit.model import MOVE_B, MOVE_F, TURN_L, TURN_R

SENSOR_RADIUS = 0.04
DEFAULT_REACH = math.sqrt(2.0) * 4.0
DEFAULT_NEAR = 0.12


def sensor_geometry(morph_deg, sensor_radius: float = SENSOR_RADIUS,
                    sensor_axis: str = "radial"):
    """[(position xy, axis angle rad, width rad)] for L and R in the body frame."""
    a_l, b_l, g_l, a_r, b_r, g_r = np.radians(np.asarray(morph_deg, dtype=float))
    if sensor_axis == "radial":
        g_l, g_r = a_l + g_l, a_r + g_r
    elif sensor_axis != "heading":
        raise ValueError(f"sensor_axis must be 'radial' or 'heading', got {sensor_axis!r}")
    out = []
    for pos, axis, width in ((a_l, g_l, b_l), (-a_r, -g_r, b_r)):
        out.append((np.array([sensor_radius * math.cos(pos), sensor_radius * math.sin(pos)]),
                    float(axis), float(width)))
    return out


def sensing(arena) -> dict:
    """The arena's sensor readings as keyword arguments of this module's functions: {} at the
    defaults (the target's centre, no range), else `disc` and `sensor_range`."""
    out = {}
    if getattr(arena, "sensor_detect", "centre") == "disc":
        out["disc"] = float(arena.radius)
    if getattr(arena, "sensor_range", None) is not None:
        out["sensor_range"] = float(arena.sensor_range)
    return out


def sensor_states(morph_deg, x, y, sensor_radius: float = SENSOR_RADIUS,
                  sensor_axis: str = "radial", disc: float = 0.0,
                  sensor_range: float | None = None):
    """(L, R) booleans for a target at body-frame points x, y (arrays): its centre in a wedge,
    or its disc of radius `disc` overlapping it (the kernel's `sensor_on`), within
    `sensor_range` of the sensor if one is given."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    states = []
    for p, axis, width in sensor_geometry(morph_deg, sensor_radius, sensor_axis):
        a = np.arctan2(y - p[1], x - p[0]) - axis
        a = a - 2 * math.pi * np.floor((a + math.pi) / (2 * math.pi))
        if disc <= 0 and sensor_range is None:
            states.append(np.abs(a) < 0.5 * width)
            continue
        d = np.hypot(x - p[0], y - p[1])
        half = 0.5 * width
        if disc > 0:
            half = half + np.arcsin(np.minimum(disc / np.maximum(d, 1e-300), 1.0))
        on = (np.abs(a) < half) | (d <= disc)
        if sensor_range is not None:
            on &= d - disc <= sensor_range
        states.append(on & (width > 0))
    return states[0], states[1]


def action_at(table, morph_deg, x, y, sensor_radius: float = SENSOR_RADIUS,
              sensor_axis: str = "radial", disc: float = 0.0,
              sensor_range: float | None = None):
    """The action the robot takes with the target at each point (x, y) of the body frame (no
    recognition error)."""
    s_l, s_r = sensor_states(morph_deg, x, y, sensor_radius, sensor_axis, disc, sensor_range)
    return np.asarray(table)[2 * s_l.astype(int) + s_r.astype(int)]


def structural_indices(morph_deg) -> tuple[float, float, float]:
    """The structural indices |aL - aR|, |bL - bR|, |gL - gR| (degrees)."""
    m = np.asarray(morph_deg, dtype=float)
    return abs(m[0] - m[3]), abs(m[1] - m[4]), abs(m[2] - m[5])


def _ray_cross(p, a, q, b):
    """Intersection of rays p + s (cos a, sin a) and q + t (cos b, sin b), s, t > 0; or None."""
    d1 = np.array([math.cos(a), math.sin(a)])
    d2 = np.array([math.cos(b), math.sin(b)])
    den = d1[0] * (-d2[1]) - d1[1] * (-d2[0])
    if abs(den) < 1e-12:
        return None
    r = q - p
    s = (r[0] * (-d2[1]) - r[1] * (-d2[0])) / den
    t = (d1[0] * r[1] - d1[1] * r[0]) / den
    if s <= 1e-12 or t <= 1e-12:
        return None
    return p + s * d1


@dataclass
class CrossPoint:
    """Where an edge ray of L's wedge meets one of R's: its place, its angle from the heading and
    the actions around it."""
    x: float
    y: float
    theta_deg: float  # signed angle from the heading
    probes: tuple[int, int, int, int]  # actions in front, behind, left, right of the point

    @property
    def distinct(self) -> int:
        return len(set(self.probes))

    @property
    def symmetric(self) -> bool:
        return self.probes == (MOVE_F, MOVE_B, TURN_L, TURN_R)


def _edge_start(p, edge, side, disc):
    """Where an edge ray starts: the apex, moved outward by `disc` (side -1: the right edge,
    +1: the left one)."""
    if disc <= 0:
        return p
    return p + disc * side * np.array([-math.sin(edge), math.cos(edge)])


def cross_points(table, morph_deg, reach: float = DEFAULT_REACH, near: float = DEFAULT_NEAR,
                 sensor_radius: float = SENSOR_RADIUS, sensor_axis: str = "radial",
                 disc: float = 0.0, sensor_range: float | None = None) -> list[CrossPoint]:
    """The cross points of the two sensors' wedge edges (moved outward by `disc`) between
    `near` and `reach` from the robot (and within the range, if any)."""
    (p, ga, wa), (q, gb, wb) = sensor_geometry(morph_deg, sensor_radius, sensor_axis)
    if wa <= 0 or wb <= 0:
        return []
    if sensor_range is not None:
        reach = min(reach, sensor_range + disc + sensor_radius)
    out = []
    for ea, sa in ((ga - wa / 2, -1), (ga + wa / 2, 1)):
        for eb, sb in ((gb - wb / 2, -1), (gb + wb / 2, 1)):
            c = _ray_cross(_edge_start(p, ea, sa, disc), ea, _edge_start(q, eb, sb, disc), eb)
            if c is None:
                continue
            dist = float(np.hypot(*c))
            if dist > reach or dist < near:
                continue
            u = c / dist
            perp = np.array([-u[1], u[0]])
            eps = 1e-4 * max(dist, 0.05)
            pts = np.array([c + eps * u, c - eps * u, c + eps * perp, c - eps * perp])
            probes = tuple(int(a) for a in action_at(table, morph_deg, pts[:, 0], pts[:, 1],
                                                      sensor_radius, sensor_axis, disc,
                                                      sensor_range))
            out.append(CrossPoint(float(c[0]), float(c[1]),
                                  math.degrees(math.atan2(c[1], c[0])), probes))
    return out


def effective_table(table, morph_deg) -> np.ndarray:
    """The table as the robot can use it: a sensor with zero width is never ON."""
    t = np.asarray(table, dtype=np.int64).copy()
    m = np.asarray(morph_deg, dtype=float)
    if m[1] <= 0:  # L never on: states 1x behave like 0x (never reached)
        t[2], t[3] = t[0], t[1]
    if m[4] <= 0:
        t[1], t[3] = t[0], t[2]
    return t


def sensors_used(table) -> tuple[bool, bool]:
    """Whether the table's action depends on L, and on R."""
    t = np.asarray(table)
    uses_l = t[0] != t[2] or t[1] != t[3]
    uses_r = t[0] != t[1] or t[2] != t[3]
    return bool(uses_l), bool(uses_r)


@dataclass
class Analysis:
    """One robot analysed: its type on the whole table, the structural indices, the cross points,
    the one it uses and whether it is functionally symmetric."""
    kind: str  # "I", "II" or "other"
    indices: tuple[float, float, float]
    cross: list[CrossPoint]
    actual: CrossPoint | None
    symmetric: bool

    @property
    def theta_cpa(self) -> float | None:
        return None if self.actual is None else self.actual.theta_deg


def analyse(table, morph_deg, reach: float = DEFAULT_REACH, near: float = DEFAULT_NEAR,
            sensor_axis: str = "radial", **sensing) -> Analysis:
    """The chapter's analysis of one robot (table and morphology): type, indices, cross points,
    theta_cpa and functional symmetry (the module's docstring has the definitions; `sensing`:
    the arena's sensor readings, `sensing(arena)`)."""
    t = effective_table(table, morph_deg)
    uses_l, uses_r = sensors_used(t)
    cps = cross_points(t, morph_deg, reach, near, sensor_axis=sensor_axis, **sensing)
    cand = [c for c in cps if c.distinct >= 3]
    sym = [c for c in cand if c.symmetric]
    pool = sym or cand
    actual = min(pool, key=lambda c: abs(c.theta_deg)) if pool else None
    if uses_l != uses_r and len(set(t.tolist())) == 2:
        kind = "I"
    elif sym:
        kind = "II"
    else:
        kind = "other"
    return Analysis(kind, structural_indices(morph_deg), cps, actual, bool(sym))
