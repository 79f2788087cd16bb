"""The memory study (Kim): how many FSM states does the artificial ant need, and do finite-state
machines beat Koza's GP at the same evaluation budget?

Evolves Mealy FSMs of 1..10 states and Koza GP programs on Santa Fe (600 steps) and John Muir
(200 steps), every structure with the same population and generation count (so the same budget
of evaluations per run), then reports per trail: success rate with interval, computational effort
E with intervals, Kim's Eq. 1 effort, Lee's cost, best fitness, this project's fitness-beta
model of success, the pairwise significance matrix (Holm), figures, and a stated answer.
Parameters the chapter does not give are the fields of `presets.MemoryParams`
(docs/memory-study.md). The package, on the study driver (`evorobo.studies.driver`), in the
book's shape (docs/architecture.md, "The engine and the book"): `study` (the `Study`, its
options and `run`, and the driver's `RECIPE`), `presets` (the parameters), `plan` (the
experiments), `analysis` (store -> result; `analysis.figures` the figures it draws,
`analysis.tables` what the result is shown as on the console and in markdown), `page` (its
report page); `pareto` (`--pareto`, the Pareto front over states) a side investigation of the
same shape.
`--validate` is the study `baseline` (`evorobo_studies.baseline`).

This module is only the package's map: the CLI imports the study (`study`) to list it.
"""
