"""What the batch runner shows while it runs: Rich progress bars on stderr (runs done,
generations with time left, the best fitness so far, successes), nothing with --quiet, and the
summary line once an experiment's runs are done."""

from __future__ import annotations

from pathlib import Path

from evorobo.options import status_console


def planned_generations(config: dict) -> int | None:
    """The generations a run of `config` is planned to last (None: not a number)."""
    try:
        return int(config["evolution"]["generations"])
    except (KeyError, TypeError, ValueError):
        return None


class Progress:
    """Rich progress bars (runs done, generations with time left); nothing when quiet."""

    def __init__(self, quiet: bool, name: str, n_runs: int, generations: int | None,
                 maximize: bool | None = None):
        self.quiet = quiet
        self.gens_per_run = generations
        self.maximize = maximize  # None: unknown, show the last best instead of the best
        self.successes = 0
        self.best = None
        if quiet:
            return
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        self.bar = Progress(  # descriptions as written: no markup, no :emoji: codes
            TextColumn("{task.description}", style="bold", markup=False), BarColumn(),
            MofNCompleteColumn(),
            TextColumn("{task.fields[info]}"), TimeElapsedColumn(), TimeRemainingColumn(),
            transient=False, console=status_console(),
        )
        from evorobo.display import shown

        self.runs = self.bar.add_task(f"{shown(name)} runs", total=n_runs, info="")
        self.gens = self.bar.add_task("generations", total=(n_runs * generations)
                                      if generations else None, info="")
        self.bar.start()

    def initial(self, done: int, gens_done: int, successes: int, lo: float | None,
                hi: float | None) -> None:
        self.successes = successes
        if self.maximize is not None:
            self.best = hi if self.maximize else lo
        if not self.quiet:
            self.bar.update(self.runs, completed=done)
            self.bar.update(self.gens, completed=gens_done)
            self._info()

    def generations(self, n: int, bests: list) -> None:
        if self.quiet:
            return
        self.bar.advance(self.gens, n)
        bests = [b for b in bests if b is not None and b == b]
        if not bests:
            return
        if self.maximize is None:
            self.bar.update(self.gens, info=f"last best {bests[-1]:.6g}")
            return
        cand = max(bests) if self.maximize else min(bests)
        if self.best is None or (cand > self.best if self.maximize else cand < self.best):
            self.best = cand
        self.bar.update(self.gens, info=f"best {self.best:.6g}")

    def run_done(self, gens_run: int, final: dict) -> None:
        if self.quiet:
            return
        if self.gens_per_run and gens_run < self.gens_per_run:  # stopped early at success
            self.bar.advance(self.gens, self.gens_per_run - gens_run)
        self.bar.advance(self.runs, 1)
        if final.get("first_success_generation") is not None:
            self.successes += 1
        self._info()

    def others(self, done: int) -> None:
        if not self.quiet:
            self.bar.update(self.runs, completed=done)

    def _info(self) -> None:
        self.bar.update(self.runs, info=f"successes {self.successes}")

    def close(self) -> None:
        if not self.quiet:
            self.bar.stop()


def print_summary(db: Path, exp_id: int, numba: float = 0.0) -> None:
    """The line that ends a run command: runs done, successes, the median best fitness and
    the compute time (Numba's compilation apart)."""
    from evorobo.display import markup
    from evorobo.runs.store import Store

    with Store(db, readonly=True) as store:
        runs = store.runs(exp_id)
    ok = runs["first_success_generation"].notna().sum()
    apart = f"; Numba compilation {numba:.1f} s, not counted" if numba >= 0.05 else ""
    status_console().print(
        f"{len(runs)} runs done in {markup(db)}: {ok} successful, best fitness "
        f"median {runs['best_fitness'].median():.6g}, {runs['seconds'].sum():.1f} s computing "
        f"({runs['cpu_seconds'].sum():.1f} CPU s{apart})"
    )
