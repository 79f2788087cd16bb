"""Row gathers and scatters of padded 2-D populations (GP codes and their marks), in Numba: one
call instead of NumPy's fancy indexing on each array (a Koza generation takes the children to
score and keeps their marks once each; this is what those two steps cost in NumPy calls)."""

from __future__ import annotations

import numpy as np
from numba import njit

_U = np.uint64  # an index that cannot be negative: Numba then adds no wraparound to it


@njit(cache=True)
def take_rows(code: np.ndarray, length: np.ndarray, marks: np.ndarray,
              idx: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(code[idx, :w], length[idx], marks[idx, :w]), w the longest of the chosen trees (at
    least 1); `marks` with no rows: none (an empty result). An index out of range raises."""
    n = idx.shape[0]
    rows = code.shape[0]
    w = 1
    for i in range(n):
        r = idx[i]
        if r < 0 or r >= rows:
            raise IndexError("take: an index is out of range")
        w = max(w, length[_U(r)])
    out = np.empty((n, w), code.dtype)
    lens = np.empty(n, length.dtype)
    have = marks.shape[0] > 0
    out_marks = np.empty((n if have else 0, w), marks.dtype)
    for i in range(n):
        r = _U(idx[i])
        lens[_U(i)] = length[r]
        src, dst = code[r], out[_U(i)]
        for k in range(w):
            dst[_U(k)] = src[_U(k)]
        if have:
            src, dst = marks[r], out_marks[_U(i)]
            for k in range(w):
                dst[_U(k)] = src[_U(k)]
    return out, lens, out_marks


@njit(cache=True)
def put_rows(dst: np.ndarray, rows: np.ndarray, src: np.ndarray) -> None:
    """dst[rows[i]] = src[i], cut or zero padded to dst's width."""
    w = dst.shape[1]
    m = min(w, src.shape[1])
    for i in range(rows.shape[0]):
        r = rows[i]
        if r < 0 or r >= dst.shape[0]:
            raise IndexError("put_rows: a row is out of range")
        d, s = dst[_U(r)], src[_U(i)]
        for k in range(m):
            d[_U(k)] = s[_U(k)]
        for k in range(m, w):
            d[_U(k)] = 0
