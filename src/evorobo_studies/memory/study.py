"""The memory study as a `Study` (`evorobo.studies.protocol`): what the CLI, `evorobo reproduce`
and the report know of it (`STUDY`, the entry point), and its recipe for the study driver
(`RECIPE`, `evorobo.studies.driver.Recipe`): what it is made of, in one place (its `run` and
its report page both use it). `--validate` is the study `baseline`, `--pareto` the Pareto
front (`evorobo_studies.memory.pareto`)."""

from __future__ import annotations

import argparse

from evorobo.studies import driver
from evorobo.studies.protocol import Study
from evorobo_studies import on_call
from evorobo_studies.memory import analysis, plan
from evorobo_studies.memory.analysis import tables
from evorobo_studies.memory.presets import PRESETS

# One database for every command (evorobo.options: results/evorobo.db or $EVOROBO_DB); the
# experiment names keep the presets apart: memory-*, memory-quick-*, memval-*, memval-quick-*.
RECIPE = driver.Recipe(name="memory", title="memory study", presets=PRESETS,
                     plan=plan.make_specs, analyse=analysis.analyse, files=analysis.files,
                     lines=tables.lines, label=plan.label, one_thread_quick=True)
"""The study for the driver. --quick with one worker runs in this process on one thread: its
60-ant populations fill one kernel chunk, so a process pool and kernel threads only add
start-up and synchronisation (measured: 92 s with one worker against 128 s with two on the
loaded 2-core machine, and the kernel 8x faster on one thread than on two there)."""


class MemoryStudy(Study):
    """`evorobo study memory`: the study on the driver, `--validate`, `--pareto`."""

    report_page = on_call("evorobo_studies.memory.page:report_page")
    scaling_base = on_call("evorobo_studies.memory.plan:scaling_base")

    def add_arguments(self, p: argparse.ArgumentParser) -> None:
        """The driver's options, then `--validate` (with `--deap-runs`) and `--pareto`."""
        driver.add_options(p, RECIPE,
                           quick="a small version (8 runs per structure, 7 FSM sizes, small "
                                 "budget)",
                           runs="runs per structure and trail")
        p.add_argument("--validate", action="store_true",
                       help="instead: GP at Koza's 1992 settings (evorobo and DEAP) and the "
                            "study's GP at 400 and 600 steps (as `evorobo study baseline`)")
        p.add_argument("--deap-runs", type=int, default=None,
                       help="with --validate: DEAP runs (default 100; 0 in quick mode)")
        p.add_argument("--pareto", action="store_true",
                       help="instead: NSGA-II over FSMs of up to 10 states, food eaten against "
                            "states used (the Pareto front; evorobo_studies.memory.pareto)")

    def run(self, args: argparse.Namespace) -> int:
        """`evorobo study memory`: the study, or with `--validate` the study `baseline`, or
        with `--pareto` the Pareto front."""
        if getattr(args, "validate", False):
            from evorobo_studies.baseline.study import RECIPE as BASELINE

            return driver.drive(BASELINE, args)
        if getattr(args, "pareto", False):
            from evorobo_studies.memory.pareto.analysis import RECIPE as PARETO

            return driver.drive(PARETO, args)
        return driver.drive(RECIPE, args)



STUDY = MemoryStudy(
    "memory", "how many FSM states the ant needs; FSMs against Koza GP at equal budget",
    title="Memory: how many states does the ant need?",
    summary=("Kim: finite-state machines with 1..10 states against Koza's GP on the Santa Fe "
             "and John Muir trails at equal evaluation budget; success rates, computational "
             "effort and their intervals."),
    command="evorobo study memory --quick", prefixes=("memory-",), reproduce=True, order=10)
"""The memory study (the `evorobo.studies` entry point `memory`)."""
