"""The rest-pose shape of a modular body, in lattice units: its trunk and limbs, its symmetry,
the limbs perpendicular to an axis, and the rear support (`support_at`, `rear_support`). What
each measure means is in `evorobo_studies.modular.analysis.descriptors`."""

from __future__ import annotations

import numpy as np

from evorobo.tasks.modular.body import Body


def neighbours(body: Body) -> list[list[int]]:
    """Each module's neighbours in the module tree (parent and children)."""
    adj: list[list[int]] = [[] for _ in range(body.n_modules)]
    for i in range(1, body.n_modules):
        p = int(body.parent[i])
        adj[i].append(p)
        adj[p].append(i)
    return adj


def _farthest(adj, start: int) -> tuple[int, list[int]]:
    prev = {start: -1}
    order = [start]
    for u in order:  # BFS; neighbours in index order, so ties go to low indices
        for v in sorted(adj[u]):
            if v not in prev:
                prev[v] = u
                order.append(v)
    dist = {start: 0}
    for u in order[1:]:
        dist[u] = dist[prev[u]] + 1
    far = max(order, key=lambda u: (dist[u], -u))
    path = [far]
    while prev[path[-1]] != -1:
        path.append(prev[path[-1]])
    return far, path


def trunk(body: Body) -> list[int]:
    """The longest path of the module tree (ties: lowest module indices), as module indices."""
    adj = neighbours(body)
    a, _ = _farthest(adj, 0)
    _, path = _farthest(adj, a)
    return path


def limbs(body: Body) -> list[tuple[int, list[int]]]:
    """[(trunk module it hangs on, [modules of the limb])]."""
    adj = neighbours(body)
    on_trunk = set(trunk(body))
    seen: set[int] = set()
    out = []
    for t in sorted(on_trunk):
        for v in sorted(adj[t]):
            if v in on_trunk or v in seen:
                continue
            comp, stack = [], [v]
            seen.add(v)
            while stack:
                u = stack.pop()
                comp.append(u)
                for w in adj[u]:
                    if w not in on_trunk and w not in seen:
                        seen.add(w)
                        stack.append(w)
            out.append((t, sorted(comp)))
    return out


def symmetry_index(body: Body) -> tuple[float, str]:
    """(share, plane): the largest share of modules that a reflection through the body's
    centre plane maps onto modules, and that plane's normal (x, y or z)."""
    cells = body.cells
    best, plane = 0.0, "x"
    occupied = {tuple(c) for c in (2 * cells).tolist()}
    if body.n_modules == 1:
        return 1.0, "x"
    for a, name in enumerate("xyz"):
        if cells[:, a].min() == cells[:, a].max():
            continue  # reflecting a flat body through its own layer is the identity
        c2 = int(cells[:, a].min() + cells[:, a].max())  # twice the centre coordinate
        refl = 2 * cells.copy()
        refl[:, a] = 2 * c2 - refl[:, a]
        share = sum(tuple(r) in occupied for r in refl.tolist()) / len(cells)
        if share > best + 1e-12:
            best, plane = share, name
    return float(best), plane


def perpendicular_legs(body: Body, axis: np.ndarray) -> tuple[int, float, float]:
    """(limbs at least 60 degrees off `axis`, farthest limb module from the axis through the
    rest-pose centre, farthest along it), in lattice units."""
    centre = body.cells.mean(axis=0)
    legs, perp_ext, ax_ext = 0, 0.0, 0.0
    for attach, comp in limbs(body):
        rel = body.cells[comp] - centre
        along = rel @ axis
        perp = np.linalg.norm(rel - np.outer(along, axis), axis=1)
        perp_ext = max(perp_ext, float(perp.max()))
        ax_ext = max(ax_ext, float(np.abs(along).max()))
        d = body.cells[comp] - body.cells[attach]
        tip = d[np.argmax(np.linalg.norm(d, axis=1))].astype(float)
        cos = abs(tip @ axis) / np.linalg.norm(tip)
        legs += int(cos <= 0.5)
    return legs, perp_ext, ax_ext


def limb_tips(body: Body) -> list[tuple[int, int]]:
    """(attachment, tip) of each limb: the trunk module it hangs on and its module farthest
    from that one in the rest pose (the line `perpendicular_legs` measures)."""
    out = []
    for attach, comp in limbs(body):
        d = body.cells[comp] - body.cells[attach]
        out.append((attach, comp[int(np.argmax(np.linalg.norm(d, axis=1)))]))
    return out


def lattice_degree(body: Body) -> np.ndarray:
    """Occupied face-neighbour cells of each module (joined or merely touching)."""
    occupied = {tuple(c) for c in body.cells.tolist()}
    steps = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]
    return np.array([sum((c[0] + d[0], c[1] + d[1], c[2] + d[2]) in occupied for d in steps)
                     for c in body.cells.tolist()], dtype=np.int64)


def _straight(pos: np.ndarray, size: float) -> bool:
    """All module centres within a quarter module of one line (a straight chain)."""
    if len(pos) < 3:
        return True
    c = pos - pos.mean(axis=0)
    _, _, vt = np.linalg.svd(c, full_matrices=False)
    off = c - np.outer(c @ vt[0], vt[0])
    return bool(np.linalg.norm(off, axis=1).max() < size / 4)


def support_at(body: Body, pos: np.ndarray, size: float = 1.0,
               adj: list[list[int]] | None = None) -> tuple[list[int], str]:
    """The rear support read from module centres `pos` (n, 3), in the units of `size`: lattice
    cells with size 1 (the rest pose, `rear_support`) or world positions with the module size
    (one sample of an episode). Bodies face +x. From a free chain tip among the rearmost modules
    (its x within half a module of the lowest; the lowest such tip; free: no module but its
    chain neighbour within 1.2 modules) the chain is followed towards the body while it does
    not branch, touches only its chain neighbours and stays behind the modules' centroid. Shape
    over those modules and the one they hang on: flat (z spread under half a module), hook
    (z and x spreads both at least half a module), else post. A straight body (every centre
    within a quarter module of one line) and a body that is all chain have none."""
    adj = neighbours(body) if adj is None else adj
    n = body.n_modules
    if n < 3 or _straight(pos, size):
        return [], "none"
    x = pos[:, 0]
    com_x = x.mean()
    near = np.linalg.norm(pos[:, None, :] - pos[None, :, :], axis=-1) < 1.2 * size
    np.fill_diagonal(near, False)

    def free(i: int) -> bool:  # touches no module but its tree neighbours
        return set(np.flatnonzero(near[i]).tolist()) <= set(adj[i])

    rear = x.min()
    tips = [i for i in range(1, n) if len(adj[i]) == 1 and free(i) and x[i] <= rear + size / 2
            and x[i] < com_x]
    if not tips:  # no free chain tip among the rearmost modules
        return [], "none"
    start = min(tips, key=lambda i: (pos[i, 2], i))
    chain = [start]
    u = adj[start][0]
    while u != 0 and len(adj[u]) == 2 and free(u) and x[u] < com_x:
        chain.append(u)
        u = next(v for v in adj[u] if v != chain[-2])
    if len(chain) >= n - 1:  # the whole body is the chain: no support
        return [], "none"
    pts = pos[chain + [u]]
    zr, xr = np.ptp(pts[:, 2]), np.ptp(pts[:, 0])
    if zr < size / 2:
        shape = "flat"
    elif xr >= size / 2:
        shape = "hook"
    else:
        shape = "post"
    return chain, shape


def rear_support(body: Body) -> tuple[list[int], str]:
    """(support modules from the tip inwards, shape) in the rest pose: `support_at` on the
    lattice cells (a tip touches no other occupied cell, chain modules only their two
    neighbours; see the module docstring)."""
    return support_at(body, body.cells.astype(np.float64), 1.0)
