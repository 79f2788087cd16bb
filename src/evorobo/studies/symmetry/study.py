"""The symmetry study for the study driver (`evorobo.studies.driver.Study`): what it is made of,
in one place (the command, `--illuminate` and the plan's runner all use it)."""

from __future__ import annotations

from evorobo.studies import driver
from evorobo.studies.symmetry import analysis, plan
from evorobo.studies.symmetry.cli import configure
from evorobo.studies.symmetry.presets import FULL, QUICK


def files(result: dict) -> dict[str, str]:
    """What a result is written as: summary.json and tables.md."""
    from evorobo.options import dumps

    return {"summary.json": dumps(result, indent=1, default=float),
            "tables.md": result["tables_md"]}


STUDY = driver.Study(name="symmetry", title="symmetry study",
                     presets=driver.Presets(full=FULL, quick=QUICK), plan=plan.make_specs,
                     analyse=analysis.analyse, files=files, label=plan.label,
                     configure=configure, min_runs=1, max_segment=50)
"""The study for the driver: experiments `symmetry[-quick]-*`, files in `symmetry[-quick]/`
next to the database; runs stored in segments of at most 50 generations."""
