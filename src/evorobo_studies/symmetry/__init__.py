"""The symmetry study (Yasuda et al.): co-evolved sensor morphology and GP decision trees.

Runs Case A (robot 0.2, target 0.1 m/s) and Case B (the reverse) at each genotype-phenotype noise
ratio, then analyses the final generation's elites beside the chapter's values.

The package, in the book's shape (docs/architecture.md, "The engine and the book") and in the
order a reader follows a run: `presets` (parameters, sizes, the chapter's values), `plan` (the
experiments and their configs), `analysis` (the store -> a JSON-ready result; with its helpers:
`robot` and `classify`, the chapter's measures on one individual, `tables`, `figures` and
`pictures`, what the result shows, `stored`, the stored full study, `stored_config`, the model
an experiment ran under), `page` (the result -> its report page), `study` (the `Study`: the
command's options and `run` on the study driver, `evorobo.studies.driver`, and the study's
commands of the pursuit arena, `study.commands`), `data/` (the stored full study). The side
investigations, each a subpackage of the same shape: `variants` (the readings the chapter
leaves open, run as variants, and the seeded test), `verdicts` (the verdicts on the chapter's
claims and their causes), `search` (the runs against the landscape: model or search),
`readings` (the readings never tried), `landscape` (the task's fitness landscape), `census`
(random robots classified), `illuminate` (MAP-Elites over the sensor axes, `--illuminate`).

This module keeps its top level light and names the package's public definitions lazily.
"""

from evorobo.faces import lazy

_NAMES = {
    "STUDY": "evorobo_studies.symmetry.study",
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
    "params_from_args": "evorobo_studies.symmetry.study",
    "stored_landscape": "evorobo_studies.symmetry.study",
    "stored_verdicts": "evorobo_studies.symmetry.study",
}
__getattr__, __dir__ = lazy(__name__, _NAMES)
__all__ = list(_NAMES)
