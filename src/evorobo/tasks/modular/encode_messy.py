"""Messy GA genes -> body.

Loci: module slots 1..max_modules-1 have `FIELDS` loci each (slot k's field f is locus
``(k-1)*7 + f``), plus one last locus for the shared frequency. Values in [0, 1) mean:
- present: v >= 0.5 adds the slot's module;
- parent: which of the modules built so far it hangs on (floor(v * built));
- face: which of the parent's six faces (floor(6 v)); an occupied cell skips the module;
- joint: rigid, or a hinge about one of the two lattice axes perpendicular to the face (floor(3 v));
- amplitude: v (fraction of the joint range); phase: 2 pi v; offset: offset_range * (2 v - 1);
- frequency: f_min + v (f_max - f_min).
Slots are built in order, so the body is a tree whatever the genes say. The template that fills
unnamed loci is a random vector drawn once from `template_seed` (fixed for the experiment).
"""

from __future__ import annotations

import numpy as np

from evorobo.tasks.modular.body import RIGID, Body, BodyBuilder, perpendicular_axes

FIELDS = ("present", "parent", "face", "joint", "amplitude", "phase", "offset")
NF = len(FIELDS)


def n_loci(max_modules: int) -> int:
    """The length of the messy genome's template for bodies of up to `max_modules` modules."""
    return NF * (max_modules - 1) + 1


def template(max_modules: int, seed: int) -> np.ndarray:
    """The messy GA's initial template: `n_loci` values drawn from `seed` alone."""
    rng = np.random.default_rng(np.random.SeedSequence([int(seed), 0x6D657373]))
    return rng.random(n_loci(max_modules))


def decode(v: np.ndarray, max_modules: int, offset_range: float = 0.5,
           freq_range: tuple[float, float] = (0.5, 2.5)) -> Body:
    """The body an expressed messy vector builds: module k added when its first gene says so, to
    the parent, face and joint its genes choose."""
    b = BodyBuilder(max_modules)
    for k in range(max_modules - 1):
        f = v[NF * k: NF * (k + 1)]
        if f[0] < 0.5 or b.full:
            continue
        parent = min(int(f[1] * len(b.cells)), len(b.cells) - 1)
        face = min(int(f[2] * 6), 5)
        j = min(int(f[3] * 3), 2)
        axis = RIGID if j == 0 else perpendicular_axes(face)[j - 1]
        b.attach(parent, face, axis, amplitude=f[4], phase=2 * np.pi * f[5],
                 offset=offset_range * (2 * f[6] - 1))
    lo, hi = freq_range
    return b.build(lo + v[-1] * (hi - lo))
