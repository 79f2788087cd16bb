"""`evorobo study modular`: cube-module robots, a Messy GA on the plane and GP on stairs.

The chapter (Tohge, Shimada, Iba; only its conclusion is in the source) reports that the Messy
GA's plane robot rotated its body by extending legs perpendicular to the rotation axis, and that
GP's stair robot fitted the stair gap with a flat or hook-shaped support at its back. This study
runs both set-ups through the batch runner (results in the same store as the other studies),
then measures the descriptors of the best bodies (`evorobo_studies.modular.analysis.descriptors`)
and reports how often those findings appear among each run's final elites, with fitness
curves, a picture and a GIF of each run's best robot.

The package: `presets` (the full and quick set-ups), `plan` (each task's experiment config),
`analysis` (the store -> a JSON-ready summary of each experiment), `tables` (the summary as
console and markdown tables), `page` (its report page), `study` (the study for the driver,
`evorobo.studies.driver`), `cli` (the command's options and entry point, on the driver's
pieces); the body measures are `descriptors` (with `shape` and `motion`); the hand-built
robots `handbuilt` (with `handbuilt_report`); the integration step study `steps`.

This module is the study protocol's face (`evorobo.studies.protocol`): it keeps its top level
light, and names the package's public definitions lazily.
"""

from __future__ import annotations

from pathlib import Path

from evorobo.faces import lazy
from evorobo_studies.modular.cli import add_arguments, run

HELP = "cube-module robots in MuJoCo: Messy GA on a plane, GP on stairs"
TITLE = 'Modular: cube-module robots'
SUMMARY = ("Tohge, Shimada, Iba: robots of cubic modules in a 3-D physics simulator; a Messy GA "
           "evolves a robot that moves on a plane, GP a robot that climbs stairs.")
COMMAND = "evorobo study modular --quick"
PREFIXES = ('modular-',)
REPRODUCE = True
ORDER = 30  # its place in the registry's order (the report, `evorobo reproduce`)


def report_page(db: Path, names: list[str], data: dict, figdir: Path) -> dict:
    """Its report page (`evorobo_studies.modular.page.report_page`)."""
    from evorobo_studies.modular.page import report_page

    return report_page(db, names, data, figdir)


def add_commands(hooks) -> None:
    """`evorobo bench parallel` (`evorobo_studies.bench_parallel`), which times this study's
    plane run beside the symmetry study's pursuit runs."""
    from evorobo_studies.bench_parallel import add_commands as add

    add(hooks)


def scaling_base() -> dict:
    """A small experiment for `evorobo bench scaling modular` (enough work to be measured: a
    point takes seconds on a shared 2-core machine)."""
    from evorobo_studies.modular.presets import raw_config

    # the evaluator remembers episodes of genomes it has seen; off, so that every evaluation
    # is simulated (the study runs with it on)
    return {"config": raw_config("plane", True, 2, 1),
            "set": {"experiment.runs": 2, "evolution.generations": 3, "task.duration": 3.0,
                    "task.cache_size": 0},
            "vary": "evolution.population=6,12,24"}


_NAMES = {
    "RECIPE": "evorobo_studies.modular.study",
    "ModularParams": "evorobo_studies.modular.presets",
    "FULL": "evorobo_studies.modular.presets",
    "QUICK": "evorobo_studies.modular.presets",
    "RUNS": "evorobo_studies.modular.presets",
    "SEED": "evorobo_studies.modular.presets",
    "raw_config": "evorobo_studies.modular.presets",
    "variant": "evorobo_studies.modular.presets",
    "stored_config": "evorobo_studies.modular.plan",
    "analyse_experiment": "evorobo_studies.modular.analysis",
    "describe": "evorobo_studies.modular.analysis.descriptors",
    "Descriptors": "evorobo_studies.modular.analysis.descriptors",
}
__getattr__, __dir__ = lazy(__name__, _NAMES)
__all__ = ["HELP", "TITLE", "SUMMARY", "COMMAND", "PREFIXES", "REPRODUCE", "add_arguments",
           "run", "report_page", "scaling_base", "add_commands", *_NAMES]
