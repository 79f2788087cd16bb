"""The tables the GP kernels (`gp_ops`) read, computed once per primitive set and depth limit:
arities and types, the smallest tree of each primitive and type within each depth (so that
generation never fails), the primitives of each type, and each primitive's same-signature
alternatives (point mutation)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from evorobo.genomes.gp import PrimitiveSet

BIG = 1 << 40  # "no tree fits": larger than any size limit


def tables(pset: PrimitiveSet, max_depth: int) -> tuple[np.ndarray, ...]:
    """Arrays the kernels need: arity, ret, arg_types, pmin[P, D+1], tmin[T, D+1], by_type[T, P],
    n_by_type[T], alt[P, P] (same-signature alternatives), n_alt[P]."""
    P, T = len(pset), len(pset.types)
    arity, ret, argt = pset.arity, pset.ret, pset.arg_types
    D = max_depth
    pmin = np.full((P, D + 1), BIG, np.int64)
    tmin = np.full((T, D + 1), BIG, np.int64)
    for d in range(D + 1):
        for p in range(P):
            a = int(arity[p])
            if a == 0:
                pmin[p, d] = 1
            elif d > 0:
                s = 1
                for k in range(a):
                    s += int(tmin[argt[p, k], d - 1])
                pmin[p, d] = min(s, BIG)
            t = ret[p]
            tmin[t, d] = min(tmin[t, d], pmin[p, d])
    by_type = np.full((T, P), -1, np.int64)
    n_by_type = np.zeros(T, np.int64)
    for p in range(P):
        t = ret[p]
        by_type[t, n_by_type[t]] = p
        n_by_type[t] += 1
    alt = np.full((P, P), -1, np.int64)
    n_alt = np.zeros(P, np.int64)
    for p in range(P):
        for q in range(P):
            if q != p and ret[q] == ret[p] and arity[q] == arity[p] and np.array_equal(
                argt[q, : arity[p]], argt[p, : arity[p]]
            ):
                alt[p, n_alt[p]] = q
                n_alt[p] += 1
    return arity, ret, argt, pmin, tmin, by_type, n_by_type, alt, n_alt
