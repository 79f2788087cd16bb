"""Finite-state machine genomes (Mealy): a batch of padded tables varied in Numba.

A machine has `n_states` states (<= max_states); for each state and input symbol it has an
action and a next state; plus a start state. Population arrays: action int8[n, M, I],
next int32[n, M, I], start int32[n], n_states int32[n], padded to M = max_states with zeros.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import ArrayLike

from evorobo.config import param
from evorobo.errors import UserError
from evorobo.genomes.rand import below, draw_seed, reseed, uniform
from evorobo.genomes.space import OP_CROSS, OP_MUTATE, SpaceBase


@dataclass(frozen=True)
class FSMConfig:
    """`[genome] kind = "fsm"` keys. Mutation changes each table entry (action or next state)
    with probability `entry_rate` (at least one entry), the start state with `start_rate`, and
    with `grow` / `shrink` adds or removes one state (between 1 and max_states)."""

    states: int = param(10, min=1, max=100_000, help="states of the initial machines")
    max_states: int | None = param(None, min=1, max=100_000,
                                   help="upper bound when growing; None = states (fixed size)")
    entry_rate: float = param(0.02, min=0.0, max=1.0)
    start_rate: float = param(0.05, min=0.0, max=1.0)
    grow: float = param(0.0, min=0.0, max=1.0)
    shrink: float = param(0.0, min=0.0, max=1.0)

    def validate(self) -> None:
        if self.max_states is not None and self.max_states < self.states:
            raise UserError(f"genome.max_states: must be >= genome.states ({self.states}), "
                            f"found {self.max_states}")
        if self.grow + self.shrink > 1:
            raise UserError("genome.shrink: genome.grow + genome.shrink must be <= 1")


@dataclass
class FSMPop:
    """A population of finite-state machines: action and next-state tables padded to the largest
    machine, start state and size of each."""
    action: np.ndarray  # int8[n, M, I]
    next: np.ndarray  # int32[n, M, I]
    start: np.ndarray  # int32[n]
    n_states: np.ndarray  # int32[n]

    def __len__(self) -> int:
        return len(self.start)


@njit(cache=True)
def _init(seed: int, states: int, n_actions: int, action: np.ndarray, nxt: np.ndarray,
          start: np.ndarray, n_states: np.ndarray) -> None:
    n, _, n_in = action.shape
    st = np.empty(1, np.uint64)
    for i in range(n):
        reseed(st, seed, i)
        n_states[i] = states
        start[i] = 0
        for s in range(states):
            for b in range(n_in):
                action[i, s, b] = below(st, n_actions)
                nxt[i, s, b] = below(st, states)


@njit(cache=True)
def _mutate(i: int, st: np.ndarray, n_actions: int, max_states: int, entry_rate: float,
            start_rate: float, grow: float, shrink: float, action: np.ndarray, nxt: np.ndarray,
            start: np.ndarray, n_states: np.ndarray) -> None:
    n_in = action.shape[2]
    ns = n_states[i]
    changed = False
    for s in range(ns):
        for b in range(n_in):
            if uniform(st) < entry_rate:
                action[i, s, b] = below(st, n_actions)
                changed = True
            if uniform(st) < entry_rate:
                nxt[i, s, b] = below(st, ns)
                changed = True
    if not changed:  # a mutation always changes an entry (it may redraw the same value)
        s = below(st, ns)
        b = below(st, n_in)
        if uniform(st) < 0.5:
            action[i, s, b] = below(st, n_actions)
        else:
            nxt[i, s, b] = below(st, ns)
    if uniform(st) < start_rate:
        start[i] = below(st, ns)
    u = uniform(st)
    if u < grow and ns < max_states:
        for b in range(n_in):
            action[i, ns, b] = below(st, n_actions)
            nxt[i, ns, b] = below(st, ns + 1)
        # one transition now leads to the new state, so it is reachable from somewhere
        nxt[i, below(st, ns), below(st, n_in)] = ns
        n_states[i] = ns + 1
    elif grow <= u < grow + shrink and ns > 1:
        k = below(st, ns)
        for s in range(k, ns - 1):
            for b in range(n_in):
                action[i, s, b] = action[i, s + 1, b]
                nxt[i, s, b] = nxt[i, s + 1, b]
        for b in range(n_in):
            action[i, ns - 1, b] = 0
            nxt[i, ns - 1, b] = 0
        for s in range(ns - 1):
            for b in range(n_in):
                t = nxt[i, s, b]
                if t == k:
                    nxt[i, s, b] = below(st, ns - 1)
                elif t > k:
                    nxt[i, s, b] = t - 1
        if start[i] == k:
            start[i] = below(st, ns - 1)
        elif start[i] > k:
            start[i] -= 1
        n_states[i] = ns - 1


@njit(cache=True)
def _vary(ops: np.ndarray, seed: int, n_actions: int, max_states: int, entry_rate: float,
          start_rate: float, grow: float, shrink: float, action: np.ndarray, nxt: np.ndarray,
          start: np.ndarray, n_states: np.ndarray) -> None:
    """In place on copies of the parents: ops as in `evorobo.genomes.space.draw_ops`."""
    n = action.shape[0]
    n_in = action.shape[2]
    i = 0
    st = np.empty(1, np.uint64)
    while i < n:
        reseed(st, seed, i)
        if ops[i] == OP_CROSS and i + 1 < n and ops[i + 1] == OP_CROSS:
            # two-point crossover of state blocks [a, b) within the shorter machine
            m = min(n_states[i], n_states[i + 1])
            a = below(st, m + 1)
            b = below(st, m + 1)
            if a > b:
                a, b = b, a
            if a == b:  # an empty block swaps nothing: use one state
                a = below(st, m)
                b = a + 1
            for s in range(a, b):
                for c in range(n_in):
                    t = action[i, s, c]
                    action[i, s, c] = action[i + 1, s, c]
                    action[i + 1, s, c] = t
                    t2 = nxt[i, s, c]
                    nxt[i, s, c] = nxt[i + 1, s, c]
                    nxt[i + 1, s, c] = t2
            for j in (i, i + 1):  # references beyond a child's states wrap around
                for s in range(a, b):
                    for c in range(n_in):
                        nxt[j, s, c] = nxt[j, s, c] % n_states[j]
            i += 2
            continue
        if ops[i] == OP_MUTATE:
            _mutate(i, st, n_actions, max_states, entry_rate, start_rate, grow, shrink, action,
                    nxt, start, n_states)
        i += 1


class FSMSpace(SpaceBase):
    """Finite-state machines of `n_inputs` inputs and `n_actions` actions: initialisation,
    variation (Numba kernels), minimisation and text."""
    def __init__(self, n_inputs: int, n_actions: int, config: FSMConfig | None = None,
                 action_names: tuple[str, ...] | None = None):
        self.cfg = config or FSMConfig()
        self.n_inputs = n_inputs
        self.n_actions = n_actions
        self.max_states = self.cfg.max_states or self.cfg.states
        self.action_names = action_names

    def init_population(self, n: int, rng: np.random.Generator) -> FSMPop:
        m, k = self.max_states, self.n_inputs
        pop = FSMPop(np.zeros((n, m, k), np.int8), np.zeros((n, m, k), np.int32),
                     np.zeros(n, np.int32), np.zeros(n, np.int32))
        _init(draw_seed(rng), self.cfg.states, self.n_actions, pop.action, pop.next, pop.start,
              pop.n_states)
        return pop

    def vary_ops(self, parents: FSMPop, ops: np.ndarray, rng: np.random.Generator) -> FSMPop:
        c = self.cfg
        kid = FSMPop(parents.action.copy(), parents.next.copy(), parents.start.copy(),
                     parents.n_states.copy())
        _vary(np.asarray(ops, np.int8), draw_seed(rng), self.n_actions, self.max_states,
              c.entry_rate, c.start_rate, c.grow, c.shrink, kid.action, kid.next, kid.start,
              kid.n_states)
        return kid

    def take(self, pop: FSMPop, idx: np.ndarray) -> FSMPop:
        idx = np.asarray(idx, np.int64)
        return FSMPop(pop.action[idx], pop.next[idx], pop.start[idx], pop.n_states[idx])

    def size(self, pop: FSMPop) -> int:
        return len(pop.start)

    def sizes(self, pop: FSMPop) -> np.ndarray:
        return pop.n_states.astype(np.int64)

    def to_json(self, pop: FSMPop, i: int) -> object:
        s = int(pop.n_states[i])
        return {"states": s, "start": int(pop.start[i]),
                "action": pop.action[i, :s].astype(int).tolist(),
                "next": pop.next[i, :s].astype(int).tolist()}

    def from_json(self, obj: Any) -> FSMPop:
        try:
            names = self.action_names or ()
            rows = [[names.index(a) if isinstance(a, str) and a in names else a for a in row]
                    for row in obj["action"]]
            act = np.asarray(rows, np.int64)
            nxt = np.asarray(obj["next"], np.int64)
            start = int(obj.get("start", 0))
        except (KeyError, TypeError, ValueError):
            raise UserError("an FSM genome needs 'action' and 'next' tables") from None
        s = act.shape[0]
        if (act.shape != (s, self.n_inputs) or nxt.shape != act.shape or s > self.max_states
                or act.min() < 0 or act.max() >= self.n_actions or nxt.min() < 0
                or nxt.max() >= s or not 0 <= start < s):
            raise UserError("an FSM genome has a table of the wrong shape or values")
        pop = FSMPop(np.zeros((1, self.max_states, self.n_inputs), np.int8),
                     np.zeros((1, self.max_states, self.n_inputs), np.int32),
                     np.array([start], np.int32), np.array([s], np.int32))
        pop.action[0, :s] = act
        pop.next[0, :s] = nxt
        return pop

    def to_text(self, pop: FSMPop, i: int) -> str:
        s = int(pop.n_states[i])
        names = self.action_names
        rows = []
        for k in range(s):
            cells = []
            for b in range(self.n_inputs):
                a = int(pop.action[i, k, b])
                cells.append(f"{names[a] if names else a}->{int(pop.next[i, k, b])}")
            rows.append(f"{k}: " + " ".join(cells))
        return f"start {int(pop.start[i])}; " + "; ".join(rows)

    def to_arrays(self, pop: FSMPop) -> dict[str, np.ndarray]:
        return {"action": pop.action.copy(), "next": pop.next.copy(), "start": pop.start.copy(),
                "n_states": pop.n_states.copy()}

    def from_arrays(self, arrays: dict[str, np.ndarray]) -> FSMPop:
        return FSMPop(np.asarray(arrays["action"], np.int8), np.asarray(arrays["next"], np.int32),
                      np.asarray(arrays["start"], np.int32),
                      np.asarray(arrays["n_states"], np.int32))

    def concat(self, pops: list[FSMPop]) -> FSMPop:
        return FSMPop(*(np.concatenate([getattr(p, f) for p in pops])
                        for f in ("action", "next", "start", "n_states")))

    def check(self, pop: FSMPop) -> None:
        """Raise ValueError unless every machine is valid (tests)."""
        for i in range(len(pop)):
            s = int(pop.n_states[i])
            if not 1 <= s <= self.max_states or not 0 <= pop.start[i] < s:
                raise ValueError(f"machine {i}: bad state count or start")
            if pop.next[i, :s].min() < 0 or pop.next[i, :s].max() >= s:
                raise ValueError(f"machine {i}: next state out of range")
            if pop.action[i, :s].min() < 0 or pop.action[i, :s].max() >= self.n_actions:
                raise ValueError(f"machine {i}: action out of range")


# -- minimisation ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class Minimised:
    """A minimal Mealy machine equivalent to the input from its start state: `action` and `next`
    [k, I], start state 0, states numbered in breadth-first order from the start (a canonical
    form: equivalent machines give identical arrays). `reachable` counts the input's states
    reachable from its start; `classes[s]` is the new state of old state s (-1: unreachable)."""

    action: np.ndarray
    next: np.ndarray
    start: int
    states: int
    reachable: int
    classes: np.ndarray


def reachable_states(nxt: ArrayLike, start: int) -> np.ndarray:
    """Booleans: the states reachable from `start` (any input sequence)."""
    nxt = np.asarray(nxt)
    seen = np.zeros(nxt.shape[0], bool)
    todo = [int(start)]
    seen[start] = True
    while todo:
        s = todo.pop()
        for t in nxt[s]:
            if not seen[t]:
                seen[t] = True
                todo.append(int(t))
    return seen


def minimise(action: ArrayLike, nxt: ArrayLike, start: int = 0) -> Minimised:
    """Remove the states unreachable from `start`, then merge equivalent states (Moore's
    partition refinement, for Mealy machines: two states are equivalent when they give the same
    action for every input and their successors are equivalent for every input)."""
    action = np.asarray(action)
    nxt = np.asarray(nxt)
    if action.ndim != 2 or nxt.shape != action.shape or not 0 <= start < action.shape[0]:
        raise ValueError("need action and next tables of the same shape [states, inputs]")
    live = np.flatnonzero(reachable_states(nxt, start))
    # initial classes: by the action row; refine by (class, classes of the successors)
    # (a state's class: its action row at first, then a class number)
    cls: dict[Any, Any] = {s: tuple(action[s].tolist()) for s in live}
    while True:
        keys = {s: (cls[s],) + tuple(cls[int(t)] for t in nxt[s]) for s in live}
        ids: dict[tuple[Any, ...], int] = {}
        new: dict[Any, int] = {s: ids.setdefault(keys[s], len(ids)) for s in live}
        if len(ids) == len(set(cls.values())):
            cls = new
            break
        cls = new
    # renumber the classes breadth-first from the start's class
    order: dict[int, int] = {}
    rep: dict[int, int] = {}
    for s in live:
        rep.setdefault(cls[s], int(s))
    queue = [cls[int(start)]]
    order[queue[0]] = 0
    while queue:
        c = queue.pop(0)
        for t in nxt[rep[c]]:
            ct = cls[int(t)]
            if ct not in order:
                order[ct] = len(order)
                queue.append(ct)
    k = len(order)
    a = np.zeros((k, action.shape[1]), action.dtype)
    n = np.zeros((k, action.shape[1]), nxt.dtype)
    for c, i in order.items():
        a[i] = action[rep[c]]
        n[i] = [order[cls[int(t)]] for t in nxt[rep[c]]]
    classes = np.full(action.shape[0], -1, np.int64)
    for s in live:
        classes[s] = order[cls[s]]
    return Minimised(a, n, 0, k, len(live), classes)
