"""The memory study (Kim): how many FSM states does the artificial ant need, and do finite-state
machines beat Koza's GP at the same evaluation budget?

Evolves Mealy FSMs of 1..10 states and Koza GP programs on Santa Fe (600 steps) and John Muir
(200 steps), every structure with the same population and generation count (so the same budget
of evaluations per run), then reports per trail: success rate with interval, computational effort
E with intervals, Kim's Eq. 1 effort, Lee's cost, best fitness, this project's fitness-beta
model of success, the pairwise significance matrix (Holm), figures, and a stated answer.
Parameters the chapter does not give are the fields of `presets.MemoryParams`
(docs/memory-study.md). The package, on the study driver (`evorobo.studies.driver`):
`presets` (the parameters), `plan` (the experiments), `analysis` (store -> result), `tables`
and `figures` (what the result is shown as), `page` (its report page), `pareto` (`--pareto`,
the Pareto front over states). `--validate` is the study `baseline` (`evorobo_studies.baseline`).
"""

from __future__ import annotations

import argparse

from evorobo.studies import driver
from evorobo_studies.memory.page import report_page
from evorobo_studies.memory.plan import scaling_base
from evorobo_studies.memory.presets import FULL, QUICK, MemoryParams
from evorobo_studies.memory.study import RECIPE

__all__ = ["HELP", "TITLE", "SUMMARY", "COMMAND", "PREFIXES", "REPRODUCE", "RECIPE",
           "add_arguments", "run", "report_page", "scaling_base", "MemoryParams", "FULL",
           "QUICK"]

HELP = "how many FSM states the ant needs; FSMs against Koza GP at equal budget"
ORDER = 10  # its place in the registry's order (the report, `evorobo reproduce`)

# The study protocol (evorobo.studies.protocol): its report page and its place in `reproduce`.
TITLE = 'Memory: how many states does the ant need?'
SUMMARY = ("Kim: finite-state machines with 1..10 states against Koza's GP on the Santa Fe and "
           "John Muir trails at equal evaluation budget; success rates, computational effort "
           "and their intervals.")
COMMAND = "evorobo study memory --quick"
PREFIXES = ('memory-',)
REPRODUCE = True

def add_arguments(p: argparse.ArgumentParser) -> None:
    """The driver's options, then `--validate` (with `--deap-runs`) and `--pareto`."""
    driver.add_options(p, RECIPE,
                       quick="a small version (8 runs per structure, 7 FSM sizes, small budget)",
                       runs="runs per structure and trail")
    p.add_argument("--validate", action="store_true",
                   help="instead: GP at Koza's 1992 settings (evorobo and DEAP) and the study's "
                        "GP at 400 and 600 steps (as `evorobo study baseline`)")
    p.add_argument("--deap-runs", type=int, default=None,
                   help="with --validate: DEAP runs (default 100; 0 in quick mode)")
    p.add_argument("--pareto", action="store_true",
                   help="instead: NSGA-II over FSMs of up to 10 states, food eaten against "
                        "states used (the Pareto front; evorobo_studies.memory.pareto)")


def run(args: argparse.Namespace) -> int:
    """`evorobo study memory`: the study, or with `--validate` the study `baseline`, or with
    `--pareto` the Pareto front."""
    if getattr(args, "validate", False):
        from evorobo_studies.baseline import RECIPE as BASELINE

        return driver.drive(BASELINE, args)
    if getattr(args, "pareto", False):
        from evorobo_studies.memory.pareto.analysis import RECIPE as PARETO

        return driver.drive(PARETO, args)
    return driver.drive(RECIPE, args)
