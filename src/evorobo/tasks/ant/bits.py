"""The ant's bit-string FSM genome (`[genome] kind = "bits"`): Jefferson et al.'s (1991)
Genesys/Tracker encoding, decoded to the ant kernel's tables.

An ant is a finite-state machine of S states (32 in Tracker) with one input bit (food ahead) and
four actions of two bits each (move, right, left, no-op: "think"). Its genome is a bit string:
the start state (b bits, b = ceil(log2 S)), then for each state and input bit the next state (b
bits) and the action (2 bits), most significant bit first: 5 + 32 * 2 * 7 = 453 bits for S = 32.
A field value >= S (S not a power of two) wraps modulo S. The bits are held and varied by
`evorobo.genomes.bits_space.BitsSpace`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from evorobo.config import param
from evorobo.genomes.bits_space import (
    BitsSpace,
    bit_rate_param,
    cross_mutate_param,
    pack_bits,
)

# Actions in the order of the chapter's description of Tracker: move forward, turn right, turn
# left, think (no operation). Kernel codes: moves << 2 | turn (turn added to the heading).
ACTIONS = ("move", "right", "left", "noop")
ENCODE = np.array([4, 1, 3, 0], dtype=np.int32)
_ENCODE_T = (4, 1, 3, 0)


@dataclass(frozen=True)
class BitsFSMConfig:
    """`[genome] kind = "bits"` keys on the ant: machines of `states` states encoded as bit
    strings of `genome_bits(states)` bits (`evorobo.genomes.bits_space` varies them)."""

    states: int = param(32, min=1, max=65_536, help="FSM states (Tracker: 32, 453 bits)")
    bit_rate: float | None = bit_rate_param("1 / genome bits")
    cross_mutate: bool = cross_mutate_param()

    @property
    def bits(self) -> int:
        """Bits per genome."""
        return genome_bits(self.states)


def state_bits(states: int) -> int:
    """Bits of a state field: ceil(log2 states), at least 1."""
    return max(1, math.ceil(math.log2(states))) if states > 1 else 1


def genome_bits(states: int) -> int:
    """Bits per genome: start state plus (next state, action) per state and input bit."""
    b = state_bits(states)
    return b + states * 2 * (b + 2)


def space(cfg: BitsFSMConfig) -> BitsSpace:
    """The bit-string space of machines of `cfg.states` states."""
    return BitsSpace(cfg.bits, cfg.bit_rate, cfg.cross_mutate)


@njit(cache=True)
def _luts(states, b):
    """Lookup tables from a field's raw bits (bit k of the raw value is the field's k-th bit,
    most significant first) to the start state (b bits) and to the kernel entry (next state
    and action, b + 2 bits): each field is then one shift and one load."""
    start = np.empty(1 << b, np.int64)
    for raw in range(1 << b):
        v = 0
        for k in range(b):
            v = (v << 1) | ((raw >> k) & 1)
        start[raw] = v % states
    nb = b + 2
    entry = np.empty(1 << nb, np.int32)
    for raw in range(1 << nb):
        v = 0
        for k in range(nb):
            v = (v << 1) | ((raw >> k) & 1)
        entry[raw] = (((v >> 2) % states) << 3) | _ENCODE_T[v & 3]
    return start, entry


@njit(cache=True, inline="always")
def _raw(words, i, pos, nb):
    """The nb bits of genome i from bit `pos` on, bit `pos` lowest (nb <= 32)."""
    w = pos >> 6
    off = pos & 63
    v = words[i, w] >> np.uint64(off)
    if off + nb > 64:
        v |= words[i, w + 1] << np.uint64(64 - off)
    return int(v & np.uint64((1 << nb) - 1))


@njit(cache=True, inline="always")
def _decode_row(words, i, states, b, lut_start, lut_entry, tables, starts):
    starts[i] = lut_start[_raw(words, i, 0, b)]
    pos = b
    nb = b + 2
    for s in range(states):
        for inp in range(2):
            tables[i, s, inp] = lut_entry[_raw(words, i, pos, nb)]
            pos += nb


@njit(cache=True, parallel=True)
def decode_words(words: np.ndarray, states: int, tables: np.ndarray, starts: np.ndarray) -> None:
    """Packed genomes (uint64 words, `evorobo.genomes.bits_space.pack_bits`) -> kernel tables
    int32[n, S, 2] and start states: the start field, then per state and input the next state
    and the action."""
    b = state_bits_kernel(states)
    lut_start, lut_entry = _luts(states, b)
    for i in prange(words.shape[0]):
        _decode_row(words, i, states, b, lut_start, lut_entry, tables, starts)


@njit(cache=True)
def decode_words_serial(words: np.ndarray, states: int, tables: np.ndarray,
                        starts: np.ndarray) -> None:
    """`decode_words` on one thread: for a few genomes (a parallel launch costs more)."""
    b = state_bits_kernel(states)
    lut_start, lut_entry = _luts(states, b)
    for i in range(words.shape[0]):
        _decode_row(words, i, states, b, lut_start, lut_entry, tables, starts)


@njit(cache=True)
def state_bits_kernel(states: int) -> int:
    """`state_bits` in Numba."""
    b = 1
    while (1 << b) < states:
        b += 1
    return b


def decode(words: np.ndarray, states: int) -> tuple[np.ndarray, np.ndarray]:
    """(kernel tables int32[n, S, 2], start states int64[n]) of packed genomes."""
    words = np.ascontiguousarray(words, np.uint64)
    tables = np.empty((len(words), states, 2), np.int32)
    starts = np.empty(len(words), np.int64)
    (decode_words if len(words) >= 256 else decode_words_serial)(words, states, tables, starts)
    return tables, starts


def unpack(bits_row: np.ndarray, states: int) -> tuple[np.ndarray, np.ndarray, int]:
    """One genome (uint8 bits) as (action int8[S, 2] indexes of ACTIONS, next int32[S, 2],
    start)."""
    tables, starts = decode(pack_bits(np.asarray(bits_row)[None, :]), states)
    return machine(tables[0], int(starts[0]))


def machine(table: np.ndarray, start: int) -> tuple[np.ndarray, np.ndarray, int]:
    """A kernel table int32[S, 2] as (action indexes of ACTIONS, next states, start)."""
    code = table & 7
    inv = np.zeros(8, np.int8)
    inv[ENCODE] = np.arange(4, dtype=np.int8)
    return inv[code], (table >> 3).astype(np.int32), int(start)


def pack(action: np.ndarray, nxt: np.ndarray) -> np.ndarray:
    """Kernel tables of (action in ACTIONS order, next) arrays [..., S, 2]."""
    return (np.asarray(nxt, np.int32) << 3) | ENCODE[np.asarray(action, np.int64)]


def from_text(genome: str, states: int) -> tuple[np.ndarray, np.ndarray, int]:
    """A stored genome (a string of 0 and 1) as (action, next, start)."""
    bits = np.frombuffer(genome.encode(), np.uint8) - ord("0")
    return unpack(bits, states)


def table_text(action: np.ndarray, nxt: np.ndarray, start: int) -> str:
    """A machine for people: one line per state, `s: no food -> action next, food -> ...`."""
    lines = [f"start {start}"]
    for s in range(len(action)):
        lines.append(f"{s}: {ACTIONS[int(action[s, 0])]} -> {int(nxt[s, 0])} | "
                     f"{ACTIONS[int(action[s, 1])]} -> {int(nxt[s, 1])}")
    return "\n".join(lines)
