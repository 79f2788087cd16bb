"""Numba kernels for typed GP trees over a whole population (prefix arrays, padded 2-D).

A population is `code int16[n, W]` plus `length int32[n]`; row i holds one tree in
`code[i, :length[i]]`, the rest is padding that is never read. Every operator respects types and
the hard limits `max_depth` (edges from root to deepest leaf, terminal = 0) and `max_size`
(nodes).

Generation never fails: `pmin[p, d]`, the smallest tree rooted at primitive p within depth d, is
precomputed (`gp_tables`), and a primitive is only chosen when the open slots can still be
completed within both limits.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from evorobo.genomes.rand import below, reseed, uniform

_U = np.uint64  # an index that cannot be negative: Numba then adds no wraparound to it

# Operators per offspring (see `evorobo.genomes.space.draw_ops`).
OP_COPY, OP_CROSS, OP_MUTATE = 0, 1, 2


@njit(cache=True)
def generate(out: np.ndarray, pos: int, t: int, d: int, budget: int, full: bool, min_fun: int,
             st: np.ndarray, arity: np.ndarray, argt: np.ndarray, pmin: np.ndarray,
             tmin: np.ndarray, by_type: np.ndarray, n_by_type: np.ndarray, slot_t: np.ndarray,
             slot_d: np.ndarray) -> int:
    """Write a random tree of type `t`, depth <= d and size <= budget at out[pos:]; return the
    end position. `full`: functions until the depth runs out (Koza's full); else grow: functions
    above depth `min_fun`, then uniform over the primitives that still fit (as DEAP's genGrow).
    Where no function fits, a terminal. Caller guarantees tmin[t, d] <= budget."""
    sp = 0
    slot_t[0] = t
    slot_d[0] = d
    sp = 1
    reserved = tmin[t, d]  # minimal nodes still owed to the open slots (including this one)
    start = pos
    while sp > 0:
        sp -= 1
        ty = slot_t[sp]
        dd = slot_d[sp]
        reserved -= tmin[ty, dd]
        avail = budget - (pos - start) - reserved
        n_ok = 0
        n_fun = 0
        for k in range(n_by_type[ty]):
            p = by_type[ty, k]
            if pmin[p, dd] <= avail:
                n_ok += 1
                if arity[p] > 0:
                    n_fun += 1
        use_fun = (full or d - dd < min_fun) and n_fun > 0
        m = n_fun if use_fun else n_ok
        j = below(st, m)
        chosen = -1
        for k in range(n_by_type[ty]):
            p = by_type[ty, k]
            if pmin[p, dd] <= avail and (arity[p] > 0 or not use_fun):
                if j == 0:
                    chosen = p
                    break
                j -= 1
        out[pos] = chosen
        pos += 1
        a = arity[chosen]
        for k in range(a - 1, -1, -1):
            slot_t[sp] = argt[chosen, k]
            slot_d[sp] = dd - 1
            reserved += tmin[argt[chosen, k], dd - 1]
            sp += 1
    return pos


@njit(cache=True)
def init_population(n: int, seed: int, root: int, min_depth: int, max_depth: int, max_size: int,
                    arity: np.ndarray, argt: np.ndarray, pmin: np.ndarray, tmin: np.ndarray,
                    by_type: np.ndarray, n_by_type: np.ndarray, minh_root: int, out: np.ndarray,
                    length: np.ndarray, random_depths: bool) -> None:
    """Ramped half-and-half: individual i gets depth min_depth + i % ramp, full when
    (i // ramp) is even, grow otherwise (Koza's even split); grow trees have functions above
    min_depth, so none is a lone terminal when min_depth > 0. `random_depths`: each tree draws
    its depth uniformly from the ramp and full or grow with probability 1/2 (DEAP's
    genHalfAndHalf), from its own stream before the tree."""
    ramp = max_depth - min_depth + 1
    slot_t = np.empty(max_size + 64, np.int64)
    slot_d = np.empty(max_size + 64, np.int64)
    st = np.empty(1, np.uint64)
    for i in range(n):
        reseed(st, seed, i)
        if random_depths:
            d = min_depth + below(st, ramp)
            full = below(st, 2) == 0
        else:
            d = min_depth + i % ramp
            full = (i // ramp) % 2 == 0
        if d < minh_root:
            d = minh_root
        # a full tree may not fit max_size; the budget then cuts branches short (still valid)
        length[i] = generate(out[i], 0, root, d, max_size, full, min_depth, st, arity, argt,
                             pmin, tmin, by_type, n_by_type, slot_t, slot_d)


@njit(cache=True)
def prefix_walk(code: np.ndarray, lo: int, hi: int, arity: np.ndarray, depth: np.ndarray,
                rem: np.ndarray, one_tree: bool) -> tuple[int, int, int]:
    """Walk code[lo:hi] in prefix order with node lo at depth 0: depth[i - lo] = the depth of
    node i. `one_tree`: stop where the subtree rooted at lo ends. Returns (end, height, open):
    one past the last node walked, the deepest depth met, and the depth the next node would
    have. `rem` (>= the depth) is scratch: the arguments each open function still owes.

    The one walk of every kernel here (depths, subtree ends and heights, a node's depth, the
    S-expression's parentheses). Its loop must stay in one function: through a small helper
    called per node (inlined or not) the same output took 2.7x as long."""
    sp = 0
    h = 0
    i = lo
    while i < hi:
        depth[_U(i - lo)] = sp
        if sp > h:
            h = sp
        a = arity[_U(code[_U(i)])]
        i += 1
        if a > 0:
            rem[_U(sp)] = a
            sp += 1
        else:
            while sp > 0:
                rem[_U(sp - 1)] -= 1
                if rem[_U(sp - 1)] > 0:
                    break
                sp -= 1
            if sp == 0 and one_tree:
                return i, h, 0
    return i, h, sp


@njit(cache=True)
def node_depths(code: np.ndarray, n: int, arity: np.ndarray, depth: np.ndarray,
                rem: np.ndarray) -> int:
    """depth[i] = depth of node i (root 0); returns the tree depth."""
    return prefix_walk(code, 0, n, arity, depth, rem, False)[1]


@njit(cache=True)
def subtree_ends(code: np.ndarray, n: int, arity: np.ndarray, end: np.ndarray,
                 stack: np.ndarray) -> None:
    """end[i] = one past the subtree rooted at i."""
    sp = 0
    for i in range(n - 1, -1, -1):
        a = arity[code[i]]
        if a == 0:
            end[i] = i + 1
        else:
            sp -= a
            end[i] = end[stack[sp]]
        stack[sp] = i
        sp += 1


@njit(cache=True)
def _pick(code, n, arity, ret, want, internal_prob, st):
    """A node of return type `want` (-1: any): internal with probability internal_prob when the
    tree has one, else a leaf; uniform within the class. -1 if none has the type.

    Up to 16 uniform draws are tried first (rejection sampling is uniform within the class and
    O(1) in the usual case); if they all miss, an exact count-and-scan decides."""
    internal = uniform(st) < internal_prob
    for _ in range(16):
        i = below(st, n)
        op = _U(code[_U(i)])
        if (want < 0 or ret[op] == want) and (arity[op] > 0) == internal:
            return i
    n_int = 0
    n_leaf = 0
    for i in range(n):
        op = code[i]
        if want < 0 or ret[op] == want:
            if arity[op] > 0:
                n_int += 1
            else:
                n_leaf += 1
    if n_int + n_leaf == 0:
        return -1
    if internal and n_int == 0:
        internal = False
    elif not internal and n_leaf == 0:
        internal = True
    j = below(st, n_int if internal else n_leaf)
    for i in range(n):
        op = code[i]
        if (want < 0 or ret[op] == want) and (arity[op] > 0) == internal:
            if j == 0:
                return i
            j -= 1
    return -1


@njit(cache=True)
def _pick_deap(a, na, b, nb, arity, ret, internal_prob, c1, c2, st):
    """DEAP's `cxOnePointLeafBiased` point rule: (p1, p2), or (-1, -1) when nothing is crossed.

    Nothing is crossed when either tree is a single node (no draw is made then). Otherwise each
    tree draws its kind on its own, internal with probability internal_prob (DEAP: a terminal
    when random() < termpb = 1 - internal_prob), and lists its nodes of that kind below the
    root (index >= 1: the root is never a point); a return type both lists hold is drawn
    uniformly among those they share (DEAP's `random.choice` over the common types), then a node
    of it uniformly in each tree. No common type (in particular a list that is empty): nothing
    is crossed. No fallback to the other kind. `c1`, `c2` (int64[types]) are scratch."""
    if na < 2 or nb < 2:
        return -1, -1
    int1 = uniform(st) < internal_prob
    int2 = uniform(st) < internal_prob
    c1[:] = 0
    c2[:] = 0
    for i in range(1, na):
        op = a[_U(i)]
        if (arity[op] > 0) == int1:
            c1[ret[op]] += 1
    for i in range(1, nb):
        op = b[_U(i)]
        if (arity[op] > 0) == int2:
            c2[ret[op]] += 1
    n_common = 0
    for t in range(c1.shape[0]):
        if c1[t] > 0 and c2[t] > 0:
            n_common += 1
    if n_common == 0:
        return -1, -1
    j = below(st, n_common)
    want = -1
    for t in range(c1.shape[0]):
        if c1[t] > 0 and c2[t] > 0:
            if j == 0:
                want = t
                break
            j -= 1
    p1 = _nth(a, na, arity, ret, want, int1, below(st, c1[want]))
    p2 = _nth(b, nb, arity, ret, want, int2, below(st, c2[want]))
    return p1, p2


@njit(cache=True)
def _nth(code, n, arity, ret, want, internal, j):
    """The j-th node (0-based, index >= 1) of return type `want` and the given kind."""
    for i in range(1, n):
        op = code[_U(i)]
        if ret[op] == want and (arity[op] > 0) == internal:
            if j == 0:
                return i
            j -= 1
    return -1


@njit(cache=True)
def _subtree(code, p, arity, depth, rem):
    """(end, height) of the subtree rooted at p, scanning only that subtree."""
    end, h, _ = prefix_walk(code, p, code.shape[0], arity, depth, rem, True)
    return end, h


@njit(cache=True)
def _depth_at(code, p, arity, depth, rem):
    """Depth of node p (root 0), scanning code[:p]."""
    return prefix_walk(code, 0, p, arity, depth, rem, False)[2]


@njit(cache=True)
def splice(dst: np.ndarray, a: np.ndarray, na: int, lo: int, hi: int, b: np.ndarray, blo: int,
           bhi: int) -> int:
    """dst = a[:lo] + b[blo:bhi] + a[hi:na]; returns the new length. (Loops: Numba's slice
    copies made a Koza generation's variation 117 us instead of 81.)"""
    for k in range(lo):
        dst[_U(k)] = a[_U(k)]
    d = lo - blo
    for k in range(blo, bhi):
        dst[_U(k + d)] = b[_U(k)]
    d = lo + bhi - blo - hi
    for k in range(hi, na):
        dst[_U(k + d)] = a[_U(k)]
    return na + d


@njit(cache=True)
def _equal(a, lo, hi, b, blo, bhi):
    if hi - lo != bhi - blo:
        return False
    for k in range(hi - lo):
        if a[_U(lo + k)] != b[_U(blo + k)]:
            return False
    return True


@njit(cache=True)
def _copy(dst, a, na):
    for k in range(na):
        dst[_U(k)] = a[_U(k)]
    return na


@njit(cache=True)
def _unmarked(row, p, e):
    """No marked node in row[p:e] (a subtree none of whose leaves the evaluation ran)."""
    for k in range(p, e):
        if row[_U(k)]:
            return False
    return True


@njit(cache=True)
def _keep_marks(dst, marks, a, na, p, e, m):
    """The marks of a child that is parent a with a[p:e] replaced by m nodes: a's marks
    outside, none on the new nodes."""
    row = marks[_U(a)]
    for k in range(p):
        dst[_U(k)] = row[_U(k)]
    for k in range(p, p + m):
        dst[_U(k)] = 0
    for k in range(e, na):
        dst[_U(k - e + p + m)] = row[_U(k)]


@njit(cache=True)
def vary_population(code: np.ndarray, length: np.ndarray, idx: np.ndarray, ops: np.ndarray,
                    seed: int, max_depth: int, max_size: int, internal_prob: float, mut_depth: int,
                    point_share: float, tries: int, deap_points: bool, arity: np.ndarray,
                    ret: np.ndarray, argt: np.ndarray, pmin: np.ndarray, tmin: np.ndarray,
                    by_type: np.ndarray, n_by_type: np.ndarray, alt: np.ndarray, n_alt: np.ndarray,
                    minh: np.ndarray, out: np.ndarray, out_len: np.ndarray, same: np.ndarray,
                    marks: np.ndarray, out_marks: np.ndarray, inherit: np.ndarray) -> None:
    """Offspring i from parent idx[i] (a row of code) by ops[i]: copy, mutation (subtree or
    point), or subtree crossover with its mate (pairs 2k, 2k+1 both marked OP_CROSS). A
    crossover child that would break a limit after `tries` draws is replaced by its parent
    (Koza; DEAP's staticLimit draws either parent). same[i] is set when child i is certainly
    identical to its parent (a copy, a refused crossover, a swap of equal subtrees).

    The crossover points: Koza's rule (`_pick`: any node, the root included, internal with
    probability internal_prob, the other kind where a tree has none of the drawn one), or, with
    `deap_points`, DEAP's `cxOnePointLeafBiased` (`_pick_deap`: never the root, no fallback; a
    draw with nothing to cross leaves both children copies of their parents, whatever `tries`).

    `marks` (uint8[parents, W], or no rows: none known) says which leaves of each parent its
    score depended on (an evaluator's by-product, e.g. the leaves an ant ran). A child whose
    changed subtree holds no marked leaf scores as its parent: inherit[i] is set for it, and
    out_marks[i] gets its marks (its parent's, none on the new nodes; a copy's are its
    parent's). Other children's out_marks rows are left unwritten: their evaluation gives
    them."""
    have = marks.shape[0] > 0
    n = idx.shape[0]
    W = max_size + 1
    dA = np.empty(W, np.int64)  # node depths (a mutation's); the crossover's walks write here too
    eA = np.empty(W, np.int64)
    scratch = np.empty(W, np.int64)
    slot_t = np.empty(W + 64, np.int64)
    slot_d = np.empty(W + 64, np.int64)
    c1 = np.zeros(by_type.shape[0], np.int64)  # per-type counts (DEAP's rule)
    c2 = np.zeros(by_type.shape[0], np.int64)
    i = 0
    st = np.empty(1, np.uint64)
    while i < n:
        reseed(st, seed, i)
        op = ops[i]
        a = code[idx[i]]
        na = length[idx[i]]
        if op == OP_CROSS and i + 1 < n and ops[i + 1] == OP_CROSS:
            b = code[idx[i + 1]]
            nb = length[idx[i + 1]]
            done1 = False
            done2 = False
            for attempt in range(tries):
                if deap_points:
                    p1, p2 = _pick_deap(a, na, b, nb, arity, ret, internal_prob, c1, c2, st)
                    if p1 < 0:
                        break  # DEAP crosses nothing: both children are copies
                else:
                    p1 = _pick(a, na, arity, ret, -1, internal_prob, st)
                    p2 = _pick(b, nb, arity, ret, ret[a[p1]], internal_prob, st)
                    if p2 < 0:
                        continue
                e1, h1 = _subtree(a, p1, arity, dA, scratch)
                e2, h2 = _subtree(b, p2, arity, dA, scratch)
                # A child's depth is max(depth outside the swapped subtree, depth at the point +
                # height of the new subtree); the first is <= its parent's depth <= max_depth,
                # and so is the second when the new subtree is no taller than the old one (the
                # depth at the point is then not needed: a scan saved, the same answer).
                ok1 = (na - (e1 - p1) + (e2 - p2) <= max_size and
                       (h2 <= h1 or _depth_at(a, p1, arity, dA, scratch) + h2 <= max_depth))
                ok2 = (nb - (e2 - p2) + (e1 - p1) <= max_size and
                       (h1 <= h2 or _depth_at(b, p2, arity, dA, scratch) + h1 <= max_depth))
                last = attempt == tries - 1
                if (ok1 and ok2) or last:
                    equal = _equal(a, p1, e1, b, p2, e2)
                    if ok1:
                        out_len[i] = splice(out[i], a, na, p1, e1, b, p2, e2)
                        done1 = True
                        same[i] = equal
                        if have and equal:
                            _copy(out_marks[i], marks[idx[i]], na)
                        elif have and _unmarked(marks[idx[i]], p1, e1):
                            inherit[i] = True
                            _keep_marks(out_marks[i], marks, idx[i], na, p1, e1, e2 - p2)
                    if ok2:
                        out_len[i + 1] = splice(out[i + 1], b, nb, p2, e2, a, p1, e1)
                        done2 = True
                        same[i + 1] = equal
                        if have and equal:
                            _copy(out_marks[i + 1], marks[idx[i + 1]], nb)
                        elif have and _unmarked(marks[idx[i + 1]], p2, e2):
                            inherit[i + 1] = True
                            _keep_marks(out_marks[i + 1], marks, idx[i + 1], nb, p2, e2,
                                        e1 - p1)
                    break
            if not done1:
                out_len[i] = _copy(out[i], a, na)
                same[i] = True
                if have:
                    _copy(out_marks[i], marks[idx[i]], na)
            if not done2:
                out_len[i + 1] = _copy(out[i + 1], b, nb)
                same[i + 1] = True
                if have:
                    _copy(out_marks[i + 1], marks[idx[i + 1]], nb)
            i += 2
            continue
        if op == OP_COPY or (op == OP_CROSS):  # an unpaired crossover is a copy
            out_len[i] = _copy(out[i], a, na)
            same[i] = True
            if have:
                _copy(out_marks[i], marks[idx[i]], na)
        elif uniform(st) < point_share:
            out_len[i] = _copy(out[i], a, na)
            p = below(st, na)
            q = a[p]
            if n_alt[q] > 0:
                out[i, p] = alt[q, below(st, n_alt[q])]
                e = p + 1 if arity[q] == 0 else _subtree(a, p, arity, dA, scratch)[0]
                if have and _unmarked(marks[idx[i]], p, e):
                    inherit[i] = True
                    _copy(out_marks[i], marks[idx[i]], na)
            else:
                same[i] = True
                if have:
                    _copy(out_marks[i], marks[idx[i]], na)
        else:
            node_depths(a, na, arity, dA, scratch)
            subtree_ends(a, na, arity, eA, scratch)
            p = below(st, na)
            e = eA[p]
            t = ret[a[p]]
            room = max_depth - dA[p]
            d = min(room, max(mut_depth, minh[t]))
            budget = max_size - (na - (e - p))
            while tmin[t, d] > budget and d < room:
                d += 1
            # the new subtree goes after the prefix, then the suffix is appended
            dst = out[i]
            for k in range(p):
                dst[k] = a[k]
            pos = generate(dst, p, t, d, budget, False, 0, st, arity, argt, pmin, tmin, by_type,
                           n_by_type, slot_t, slot_d)
            m = pos - p
            for k in range(e, na):
                dst[pos] = a[k]
                pos += 1
            out_len[i] = pos
            if have and _unmarked(marks[idx[i]], p, e):
                inherit[i] = True
                _keep_marks(out_marks[i], marks, idx[i], na, p, e, m)
        i += 1


@njit(cache=True)
def compact(out: np.ndarray, out_len: np.ndarray, same: np.ndarray,
            out_marks: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The rows of `out` cut to their lengths, zero padded to the longest (int16[n, w]), and
    likewise `out_marks` (rows not `same` (identical or inheriting) zeroed: an evaluation gives
    them their marks)."""
    n = out.shape[0]
    w = 1
    for i in range(n):
        w = max(w, out_len[i])
    code = np.empty((n, w), out.dtype)
    for i in range(n):
        dst, src = code[_U(i)], out[_U(i)]
        m = out_len[i]
        for k in range(m):
            dst[_U(k)] = src[_U(k)]
        for k in range(m, w):
            dst[_U(k)] = 0
    have = out_marks.shape[0] > 0
    marks = np.empty((n if have else 0, w), np.uint8)
    if have:
        for i in range(n):
            dst, src = marks[_U(i)], out_marks[_U(i)]
            m = out_len[i] if same[i] else 0
            for k in range(m):
                dst[_U(k)] = src[_U(k)]
            for k in range(m, w):
                dst[_U(k)] = 0
    return code, marks


@njit(cache=True)
def batch_depths(code: np.ndarray, length: np.ndarray, arity: np.ndarray) -> np.ndarray:
    """The depth of each tree of a padded batch (int64[n])."""
    n = code.shape[0]
    out = np.empty(n, np.int64)
    W = code.shape[1] + 1
    d = np.empty(W, np.int64)
    rem = np.empty(W, np.int64)
    for i in range(n):
        out[i] = node_depths(code[i], length[i], arity, d, rem)
    return out


@njit(cache=True)
def render(code: np.ndarray, n: int, arity: np.ndarray, name_bytes: np.ndarray,
           name_off: np.ndarray, buf: np.ndarray) -> int:
    """The S-expression of `code[:n]` as bytes in buf (same text as PrimitiveSet.to_text);
    returns the byte length. buf must hold sum of name lengths + 3 * n bytes."""
    depth = np.empty(n + 1, np.int64)
    node_depths(code, n, arity, depth, np.empty(n + 1, np.int64))
    depth[n] = 0
    k = 0
    for i in range(n):
        op = code[i]
        if i > 0:
            buf[k] = 32  # space
            k += 1
        a = arity[op]
        if a > 0:
            buf[k] = 40  # (
            k += 1
        for j in range(name_off[op], name_off[op + 1]):
            buf[k] = name_bytes[j]
            k += 1
        if a == 0:  # a leaf closes the functions it completes: as many as the depth drops
            for _ in range(depth[i] - depth[i + 1]):
                buf[k] = 41  # )
                k += 1
    return k
