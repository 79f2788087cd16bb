"""The symmetry study (Yasuda et al.): co-evolved sensor morphology and GP decision trees.

Runs Case A (robot 0.2, target 0.1 m/s) and Case B (the reverse) at each genotype-phenotype noise
ratio, then analyses the final generation's elites beside the chapter's values.

The package, in the order a reader follows a run: `presets` (parameters, sizes, the chapter's
values), `plan` (the experiments and their configs), `analysis` (the store -> a JSON-ready
result), `tables` and `figures` (what the result shows), `page` (the result -> its report
page), `study` (the study for the driver, `evorobo.studies.driver`), `cli` (the command's
options and entry point, on the driver). The readings the chapter leaves open
are `variants`; the stored full study `stored`; the task's landscape against the GP runs
`search`; MAP-Elites over the sensor axes (`--illuminate`) `illuminate`.

This module is the study protocol's face (`evorobo.studies.protocol`): it keeps its top level
light, and names the package's public definitions lazily.
"""

from __future__ import annotations

from pathlib import Path

from evorobo.faces import lazy
from evorobo_studies.symmetry.cli import add_arguments, run

HELP = "sensor morphology and GP trees co-evolved: Cases A/B, G-P noise, symmetry analysis"
TITLE = 'Symmetry: pursuit robots with evolved sensors'
SUMMARY = ("Yasuda et al.: a two-wheeled robot keeps distance D from a moving target; sensor "
           "placement (morphology) and a decision tree (control) evolve together. Cases A "
           "(robot faster) and B (target faster).")
COMMAND = "evorobo study symmetry --quick"
PREFIXES = ('symmetry-', 'pursuit-')
REPRODUCE = True
ORDER = 20  # its place in the registry's order (the report, `evorobo reproduce`)


def report_page(db: Path, names: list[str], data: dict, figdir: Path) -> dict:
    """Its report page (`evorobo_studies.symmetry.page.report_page`)."""
    from evorobo_studies.symmetry.page import report_page

    return report_page(db, names, data, figdir)


def add_commands(hooks) -> None:
    """`evorobo pursuit show|classify|landscape|census` (`evorobo_studies.symmetry.study.commands`),
    added to the arena's command through its hook (`evorobo.cli_hooks`)."""
    from evorobo_studies.symmetry.study.commands import add_commands as add

    add(hooks)


def scaling_base() -> dict:
    """A small experiment for `evorobo bench scaling symmetry` (enough work to be measured: a
    point takes seconds on a shared 2-core machine)."""
    from evorobo_studies.symmetry.plan import raw_config
    from evorobo_studies.symmetry.presets import QUICK

    return {"config": raw_config(QUICK, "scaling-symmetry", "A", 0, 2),
            "set": {"experiment.runs": 2, "evolution.population": 200,
                    "evolution.generations": 20, "task.trials": 2, "task.t_min": 40.0,
                    "task.t_max": 40.0},
            "vary": "evolution.population=100,200,400"}


_NAMES = {
    "RECIPE": "evorobo_studies.symmetry.study",
    "SymmetryParams": "evorobo_studies.symmetry.presets",
    "FULL": "evorobo_studies.symmetry.presets",
    "QUICK": "evorobo_studies.symmetry.presets",
    "QUICK_NOISE_RUNS": "evorobo_studies.symmetry.presets",
    "CHAPTER": "evorobo_studies.symmetry.presets",
    "make_specs": "evorobo_studies.symmetry.plan",
    "name_suffix": "evorobo_studies.symmetry.plan",
    "raw_config": "evorobo_studies.symmetry.plan",
    "run_specs": "evorobo_studies.symmetry.study",
    "OLD_TASK_DEFAULTS": "evorobo_studies.symmetry.analysis.stored_config",
    "stored_task": "evorobo_studies.symmetry.analysis.stored_config",
    "elite_rows": "evorobo_studies.symmetry.analysis",
    "by_reading": "evorobo_studies.symmetry.analysis",
    "analyse": "evorobo_studies.symmetry.analysis",
    "compare_variants": "evorobo_studies.symmetry.analysis",
    "model_or_search": "evorobo_studies.symmetry.analysis",
    "examples": "evorobo_studies.symmetry.analysis.figures",
    "result_figures": "evorobo_studies.symmetry.analysis.figures",
    "tables_md": "evorobo_studies.symmetry.analysis.tables",
    "params_from_args": "evorobo_studies.symmetry.cli",
    "stored_landscape": "evorobo_studies.symmetry.cli",
    "stored_verdicts": "evorobo_studies.symmetry.cli",
}
__getattr__, __dir__ = lazy(__name__, _NAMES)
__all__ = ["HELP", "ORDER", "TITLE", "SUMMARY", "COMMAND", "PREFIXES", "REPRODUCE", "add_arguments",
           "run", "report_page", "scaling_base", *_NAMES]
