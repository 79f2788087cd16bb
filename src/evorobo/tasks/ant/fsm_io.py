"""Mealy finite-state machines for the ant: the table form, JSON form and random generation.

JSON form (one object per machine)::

    {"states": 2, "start": 0,
     "action": [["right", "move"], ["left", "move"]],
     "next":   [[1, 0], [0, 0]]}

Row ``s`` lists, for the food-ahead bit 0 (no food) then 1 (food), the action and the next state.
Actions are ``move``, ``left``, ``right`` (or 0, 1, 2). ``states`` and ``start`` are optional
(``start`` defaults to 0).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any

import numpy as np

from evorobo.errors import ParseError
from evorobo.tasks.ant.programs import ACTIONS, pack_tables


@dataclass(frozen=True)
class FSM:
    """One finite-state machine for the ant: action and next state per (state, food ahead), and the
    start state."""
    action: np.ndarray  # int8[S, 2]
    next: np.ndarray  # int32[S, 2]
    start: int = 0

    @property
    def states(self) -> int:
        return int(self.action.shape[0])

    def packed(self) -> np.ndarray:
        return pack_tables(self.action, self.next)

    def to_json(self) -> dict:
        return {
            "states": self.states,
            "start": int(self.start),
            "action": [[ACTIONS[int(a)] for a in row] for row in self.action],
            "next": [[int(x) for x in row] for row in self.next],
        }


def random_fsm(states: int, rng: np.random.Generator) -> FSM:
    """A machine of `states` states with every action and next state drawn uniformly."""
    if states < 1:
        raise ValueError("an FSM needs at least one state")
    return FSM(
        action=rng.integers(0, 3, size=(states, 2)).astype(np.int8),
        next=rng.integers(0, states, size=(states, 2)).astype(np.int32),
    )


def _action(v, where: str) -> int:
    if isinstance(v, bool):
        raise ParseError(f"{where}: expected an action (move, left, right), found {v!r}")
    if isinstance(v, int) and 0 <= v < 3:
        return v
    if isinstance(v, str) and v.strip().lower() in ACTIONS:
        return ACTIONS.index(v.strip().lower())
    raise ParseError(f"{where}: expected an action (move, left, right), found {v!r}")


def _no_duplicates(pairs):
    """A JSON object whose keys are all different (json keeps the last of two, silently)."""
    seen = set()
    for key, _ in pairs:
        if key in seen:
            raise ParseError(f"duplicate key {key!r} (each key once)")
        seen.add(key)
    return dict(pairs)


def fsm_from_json(obj: str | dict[str, Any]) -> FSM:
    """An `FSM` from its JSON (text or parsed); anything malformed is a one-line `ParseError`."""
    if isinstance(obj, str):
        try:
            obj = json.loads(obj, object_pairs_hook=_no_duplicates)
        except json.JSONDecodeError as exc:
            raise ParseError(f"not valid JSON ({exc.msg} at column {exc.colno})") from None
        except RecursionError:
            raise ParseError("not an FSM: JSON nested too deeply") from None
    if not isinstance(obj, dict):
        raise ParseError("an FSM must be a JSON object with keys 'action' and 'next'")
    unknown = set(obj) - {"states", "start", "action", "next"}
    if unknown:
        key = sorted(unknown)[0]
        raise ParseError(f"unknown key {key!r} (expected states, start, action, next)")
    for key in ("action", "next"):
        if key not in obj:
            raise ParseError(f"missing key {key!r}")
        if not isinstance(obj[key], list) or not obj[key]:
            raise ParseError(f"{key!r} must be a non-empty list of [no-food, food] pairs")
    n = len(obj["action"])
    if len(obj["next"]) != n:
        raise ParseError(f"'action' has {n} rows but 'next' has {len(obj['next'])}")
    states = obj.get("states", n)
    if isinstance(states, bool) or not isinstance(states, int):
        raise ParseError(f"'states' must be an integer, found {states!r}")
    if states != n:
        raise ParseError(f"'states' is {obj['states']!r} but the table has {n} rows")
    action = np.zeros((n, 2), np.int8)
    nxt = np.zeros((n, 2), np.int32)
    for s in range(n):
        for key in ("action", "next"):
            row = obj[key][s]
            if not isinstance(row, list) or len(row) != 2:
                raise ParseError(f"{key}[{s}] must be a pair [no-food, food], found {row!r}")
        for b in range(2):
            action[s, b] = _action(obj["action"][s][b], f"action[{s}][{b}]")
            v = obj["next"][s][b]
            if isinstance(v, bool) or not isinstance(v, int) or not 0 <= v < n:
                raise ParseError(f"next[{s}][{b}]: expected a state in 0..{n - 1}, found {v!r}")
            nxt[s, b] = v
    start = obj.get("start", 0)
    if isinstance(start, bool) or not isinstance(start, int) or not 0 <= start < n:
        raise ParseError(f"start: expected a state in 0..{n - 1}, found {start!r}")
    return FSM(action=action, next=nxt, start=start)


def stack_fsms(fsms: list[FSM]) -> tuple[np.ndarray, np.ndarray]:
    """Packed tables int32[B, S_max, 2] (padded with state 0 -> move) and starts int64[B]."""
    width = max((f.states for f in fsms), default=1)
    tables = np.zeros((len(fsms), width, 2), np.int32)
    for i, f in enumerate(fsms):
        tables[i, : f.states] = f.packed()
    return tables, np.array([f.start for f in fsms], dtype=np.int64)
