"""The tables and morphologies of the pursuit landscape
(`evorobo_studies.symmetry.landscape.analysis`): the 625 decision tables, their mirror classes,
the morphology parametrisations searched, and the chapter's arrangements (Type I's sensor axis,
Type II's cross point) as constraints."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from evorobo.errors import UserError
from evorobo.tasks.pursuit.model import (
    ACTIONS,
    MORPH_HIGH,
    MORPH_LOW,
    MOVE_B,
    MOVE_F,
    STOP,
    TURN_L,
    TURN_R,
)

STATES = ("00", "01", "10", "11")  # index 2L + R


MIRROR_ACTION = np.array([MOVE_F, TURN_R, TURN_L, MOVE_B, STOP])  # by action index
TYPE_I_TREE = "(if (not L) TURN_L MOVE_F)"  # the chapter's Table 3 (Case A)
TYPE_II_TREE = "(if L (if R TURN_L MOVE_F) (if (not R) TURN_R MOVE_B))"  # Table 4 (Case B)
CHAPTER_TREES = {"A": TYPE_I_TREE, "B": TYPE_II_TREE}
TYPE_I_AXIS = (-35.0, -25.0)  # deg: 30 +- 5 deg to the right of the heading
TYPE_II_THETA = 10.0  # deg: the actual cross point within this of the heading
CLASS_NAMES = {"I": "Type I", "II": "Type II (functionally symmetric)",
               "cross4": "four-action cross point, not symmetric", "other": "other"}


# -- tables ---------------------------------------------------------------------------------------
def all_tables() -> np.ndarray:
    """The 625 tables int8[625, 4] (entry 2L + R), in base-5 order."""
    idx = np.arange(625)
    return np.stack([(idx // 5 ** (3 - s)) % 5 for s in range(4)], axis=1).astype(np.int8)


def mirror_table(t) -> tuple[int, ...]:
    """The mirror image: L and R swapped and TURN_L <-> TURN_R (m(L, R) = mirror(t(R, L)))."""
    t = [int(a) for a in t]
    return tuple(int(MIRROR_ACTION[t[2 * (s & 1) + (s >> 1)]]) for s in range(4))


def mirror_morph(m) -> np.ndarray:
    """The mirror image of a morphology: the L and R genes swapped."""
    m = np.asarray(m, dtype=float)
    return np.concatenate([m[3:], m[:3]])


def sensors_of(t) -> str:
    """"L", "R", "LR" or "" (no sensor): the sensors whose bit changes the table's action."""
    t = [int(a) for a in t]
    uses_l = t[0] != t[2] or t[1] != t[3]
    uses_r = t[0] != t[1] or t[2] != t[3]
    return ("L" if uses_l else "") + ("R" if uses_r else "")


@dataclass(frozen=True)
class TableClass:
    """A class of tables with the same expected fitness: a table and its mirror image."""
    rep: tuple[int, ...]  # the table searched
    members: tuple[tuple[int, ...], ...]  # rep and its mirror (once when it is its own)
    sensors: str  # of the representative: "LR", "L" or ""


def table_classes() -> list[TableClass]:
    """The 625 tables merged by mirror symmetry: 335 classes. The representative of a class
    that uses one sensor uses L; otherwise it is the smaller table in base-5 order."""
    out, seen = [], set()
    for row in all_tables():
        t = tuple(int(a) for a in row)
        if t in seen:
            continue
        m = mirror_table(t)
        seen.update((t, m))
        pair = (t,) if m == t else (t, m)
        rep = min(pair, key=lambda x: (sensors_of(x) == "R", x))
        out.append(TableClass(rep, pair if rep == t else (m, t), sensors_of(rep)))
    return out


def table_json(t) -> dict[str, str]:
    """A table as {state: action name}."""
    return {k: ACTIONS[int(a)] for k, a in zip(STATES, t)}


def parse_table(text: str) -> tuple[int, ...]:
    """'00:TURN_R,01:TURN_L,10:MOVE_F,11:MOVE_B' or four action names in the order 00..11."""
    parts = [p.strip() for p in str(text).split(",") if p.strip()]
    keyed = {}
    for i, p in enumerate(parts):
        key, sep, name = p.partition(":")
        if not sep:
            key, name = (STATES[i] if i < 4 else "?"), p
        if key not in STATES or name.upper() not in ACTIONS:
            raise UserError(f"bad table {text!r}: expected 00:ACTION,01:ACTION,10:ACTION,"
                            f"11:ACTION with actions among {', '.join(ACTIONS)}")
        keyed[key] = ACTIONS.index(name.upper())
    if len(keyed) != 4 or len(parts) != 4:
        raise UserError(f"bad table {text!r}: needs one action for each of 00, 01, 10, 11")
    return tuple(keyed[s] for s in STATES)


# -- morphology parametrisations ------------------------------------------------------------------
SPAN = MORPH_HIGH - MORPH_LOW
R_OFF = np.array([0.0, 0.0, 0.0])  # sensor R switched off (beta 0 is never ON)


def morph_of(x, sensors: str) -> np.ndarray:
    """x in [0, 1]^d -> degrees: 6 genes (both sensors), 3 (L only; R off) or none."""
    x = np.clip(np.asarray(x, dtype=float), 0.0, 1.0)
    if sensors == "":
        return np.zeros(6)
    if len(sensors) == 1:
        return np.concatenate([MORPH_LOW[:3] + x * SPAN[:3], R_OFF])
    return MORPH_LOW + x * SPAN


def x_of(morph, sensors: str) -> np.ndarray:
    """The search coordinates in [0, 1] of a morphology (L's three genes alone when one sensor
    is used)."""
    m = np.asarray(morph, dtype=float)
    x = (m - MORPH_LOW) / SPAN
    return x[:3] if len(sensors) == 1 else x


def type_i_morph(x, sensor_axis: str) -> np.ndarray:
    """Type I constrained: sensor L's visual axis in TYPE_I_AXIS. x = (u, beta, axis) in
    [0, 1]^3; with the radial axis alpha in [0, axis + 90] and gamma = axis - alpha (so both
    stay in range), with the heading axis gamma = axis and alpha free."""
    u, b, a = np.clip(np.asarray(x, dtype=float), 0.0, 1.0)
    axis = TYPE_I_AXIS[0] + a * (TYPE_I_AXIS[1] - TYPE_I_AXIS[0])
    if sensor_axis == "radial":
        alpha = u * min(90.0, axis + 90.0)
        gamma = axis - alpha
    else:
        alpha, gamma = 90.0 * u, axis
    return np.array([alpha, 50.0 * b, gamma, *R_OFF])


def type_ii_feasible(table, morph, sensor_axis: str, **sensing) -> tuple[bool, float]:
    """(feasible, how far off): a functionally symmetric actual cross point within
    TYPE_II_THETA deg of the heading, from the sensor geometry (`sensing`: the arena's sensor
    readings, `robot.sensing(arena)`)."""
    from evorobo_studies.symmetry.analysis.robot import analyse

    res = analyse(table, morph, sensor_axis=sensor_axis, **sensing)
    if not res.symmetric or res.theta_cpa is None:
        return False, 2.0
    off = abs(res.theta_cpa)
    return off <= TYPE_II_THETA, (off - TYPE_II_THETA) / 90.0


def keeps_constraint(case: str, table, morph, sensor_axis: str, **sensing) -> bool:
    """The chapter's arrangement: in A the used sensor L's axis in TYPE_I_AXIS (R unused), in
    B an actual cross point within TYPE_II_THETA deg of the heading."""
    m = np.asarray(morph, dtype=float)
    if case == "A":
        axis = m[0] + m[2] if sensor_axis == "radial" else m[2]
        return bool(TYPE_I_AXIS[0] - 1e-9 <= axis <= TYPE_I_AXIS[1] + 1e-9)
    return type_ii_feasible(table, m, sensor_axis, **sensing)[0]
