"""The modular study for the study driver (`evorobo.studies.driver.Recipe`): what it is made of,
in one place."""

from __future__ import annotations

from evorobo.runs.batch import SEGMENT_GENERATIONS
from evorobo.studies import driver
from evorobo_studies.modular import analysis, plan
from evorobo_studies.modular.presets import FULL_PARAMS, QUICK_PARAMS

RECIPE = driver.Recipe(name="modular", title="modular study",
                     presets=driver.Presets(full=FULL_PARAMS, quick=QUICK_PARAMS),
                     plan=plan.specs, analyse=analysis.analyse, files=analysis.files,
                     min_runs=1, max_segment=SEGMENT_GENERATIONS)
"""The study for the driver: experiments `modular-TASK[-quick]`, runs stored in segments of
the batch runner's default length. Its command keeps its own options (`cli`: `--analyse`,
`--seed` defaulting to the study's, the hand-built and step studies) and runs each task's
experiment then analyses it, one task after the other."""
