"""The memory study for the study driver (`evorobo.studies.driver.Recipe`): what it is made of,
in one place (the package's `run` and its report page both use it)."""

from __future__ import annotations

from evorobo.studies import driver
from evorobo_studies.memory import analysis, plan, tables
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
