"""Compute time without Numba's compilation: a segment's (or a chunk's) wall and CPU seconds.

`numba_clock()` measures the wall and CPU seconds spent under Numba's compiler lock (compiling a
kernel, or loading it from the cache) while a block runs; `timed(fn, *args)` runs fn and
returns its wall and CPU seconds without them, and the compile seconds apart.
"""

from __future__ import annotations

import contextlib
import time
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from collections.abc import Callable, Iterator


class Clock:
    """Wall and CPU seconds spent under Numba's compiler lock (compiling or loading kernels)."""

    def __init__(self) -> None:
        self.wall = self.cpu = 0.0
        self._depth = 0
        self._t = self._c = 0.0

    def on_start(self, event: object) -> None:
        if self._depth == 0:
            self._t, self._c = time.perf_counter(), time.process_time()
        self._depth += 1

    def on_end(self, event: object) -> None:
        self._depth -= 1
        if self._depth == 0:
            self.wall += time.perf_counter() - self._t
            self.cpu += time.process_time() - self._c


@contextlib.contextmanager
def numba_clock() -> Iterator[Clock]:
    """A `Clock` running while the block runs (this process's Numba compilation)."""
    clock = Clock()
    try:
        from numba.core import event
    except ImportError:  # pragma: no cover - numba is a dependency
        yield clock
        return

    class _Listener(event.Listener):
        def on_start(self, ev):
            clock.on_start(ev)

        def on_end(self, ev):
            clock.on_end(ev)

    listener = _Listener()
    event.register("numba:compiler_lock", listener)
    try:
        yield clock
    finally:
        event.unregister("numba:compiler_lock", listener)


def timed(fn: Callable[..., Any], *args: Any) -> tuple[Any, float, float, float, float]:
    """(fn(*args), wall, cpu, numba wall, numba cpu), the compile time not in wall and cpu."""
    t0, c0 = time.perf_counter(), time.process_time()
    with numba_clock() as clock:
        out = fn(*args)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    return out, wall - clock.wall, cpu - clock.cpu, clock.wall, clock.cpu
