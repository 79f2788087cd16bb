"""Operators of one's own: a selection, crossover or mutation named by a dotted path in the config.

    [evolution]
    selection = "mylab.ops:pick_best"      # or "mylab.ops.pick_best"
    crossover_op = "mylab.ops:swap_halves"
    mutation_op = "mylab.ops:nudge"

The function is imported and its signature checked when the config is resolved, so a path that
does not import or a function that cannot take the documented arguments is a one-line
`UserError` naming the key, before anything runs (and not a traceback in a worker). Workers
import it by the same path (like a task module: installed, on `PYTHONPATH`, or beside the
config). The signatures (`rng` is the run's `numpy.random.Generator`; use no other randomness):

- `selection(fitness, n, maximize, rng) -> indices`: n parent indices into `fitness`
  (float64[N], non-finite scores arrive as NaN);
- `crossover_op(a, b, rng) -> (child_a, child_b)`: two genomes from two parents;
- `mutation_op(genome, rng) -> genome`.

A genome is handed over in its stored JSON form (`[...]` numbers for a vector genome, given as
a float64 array; `{"tree": "(s-expression)"}` for GP; `{"states", "start", "action", "next"}`
for an FSM) and is returned in the same form; the genome space checks what comes back (bounds
are clipped, trees and machines parsed and checked against the genome's limits).
"""

from __future__ import annotations

import functools
import importlib
import inspect
import re
from typing import TYPE_CHECKING, Any

from evorobo.errors import UserError

if TYPE_CHECKING:
    from collections.abc import Callable

SIGNATURES = {
    "selection": ("fitness", "n", "maximize", "rng"),
    "crossover_op": ("a", "b", "rng"),
    "mutation_op": ("genome", "rng"),
}
_PATH = re.compile(r"[A-Za-z_]\w*(\.[A-Za-z_]\w*)*([:.][A-Za-z_]\w*)")


def is_path(value: str) -> bool:
    """Whether a config value names a function by a dotted path (a built-in name has no dot)."""
    return isinstance(value, str) and ("." in value or ":" in value)


def check(key: str, path: str) -> Callable[..., Any]:
    """The function `path` names, checked for the signature of `evolution.<key>`."""
    return _load(key, path)


@functools.cache
def _load(key: str, path: str):
    where = f"evolution.{key}"
    if not _PATH.fullmatch(path):
        raise UserError(f"{where}: expected a dotted path such as 'mylab.ops:{key}', found "
                        f"{path!r}")
    module, sep, attr = path.partition(":")
    if not sep:
        module, _, attr = path.rpartition(".")
    try:
        mod = importlib.import_module(module)
    except ModuleNotFoundError as exc:
        raise UserError(f"{where}: cannot import {module!r} for {path!r} ({exc})") from None
    except Exception as exc:  # the user's module raised while importing
        first = str(exc).splitlines()[0] if str(exc) else ""
        raise UserError(f"{where}: importing {module!r} failed: {type(exc).__name__}"
                        f"{': ' + first if first else ''}") from None
    fn = mod
    for part in attr.split("."):
        if not hasattr(fn, part):
            raise UserError(f"{where}: module {module!r} has no {part!r} (from {path!r})")
        fn = getattr(fn, part)
    if not callable(fn):
        raise UserError(f"{where}: {path!r} is not a function")
    want = SIGNATURES[key]
    try:
        sig = inspect.signature(fn)
    except (TypeError, ValueError):
        return fn  # a builtin without a signature: trust it
    try:
        sig.bind(*want)
    except TypeError:
        raise UserError(f"{where}: {path!r} takes ({', '.join(sig.parameters)}), but "
                        f"{key.removesuffix('_op')} functions are called as "
                        f"f({', '.join(want)})") from None
    return fn
