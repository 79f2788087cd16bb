"""`evorobo study modular`: cube-module robots, a Messy GA on the plane and GP on stairs.

The chapter (Tohge, Shimada, Iba; only its conclusion is in the source) reports that the Messy
GA's plane robot rotated its body by extending legs perpendicular to the rotation axis, and that
GP's stair robot fitted the stair gap with a flat or hook-shaped support at its back. This study
runs both set-ups through the batch runner (results in the same store as the other studies),
then measures the descriptors of the best bodies (`evorobo_studies.modular.analysis.descriptors`)
and reports how often those findings appear among each run's final elites, with fitness
curves, a picture and a GIF of each run's best robot.

The package, in the book's shape (docs/architecture.md, "The engine and the book"): `presets`
(the full and quick set-ups), `plan` (each task's experiment config), `analysis` (the store ->
a JSON-ready summary of each experiment; with its helpers: `tables`, the summary as console and
markdown tables, and the body measures `descriptors`, with `shape` and `motion`), `page` (its
report page), `study` (the `Study`: the command's options and `run`, on the study driver's
pieces, `evorobo.studies.driver`). The side investigations, each a subpackage of the same
shape: the hand-built robots `handbuilt` (`analysis`, `report`, `data/`), the re-scoring under
perturbation `rescore` (`analysis`, `report`, `push_reading`, `data/`), the integration step
study `steps`.

This module keeps its top level light and names the package's public definitions lazily.
"""

from evorobo.faces import lazy

_NAMES = {
    "STUDY": "evorobo_studies.modular.study",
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
__all__ = list(_NAMES)
