"""The baseline study: the memory study's GP validated (docs/memory-study.md, "Validating the
GP baseline").

GP at Koza's (1992) own settings on Santa Fe at 400 and 600 steps, in evorobo and in DEAP
(`analysis.deap_koza`; DEAP is a `bench` extra), beside the memory study's GP at both step
limits and two of its FSM sizes at 400 steps: success rates, Koza's effort with intervals, the
success curves, and tests between them. `evorobo study baseline`, also `evorobo study memory
--validate`. The package, on the study driver (`evorobo.studies.driver`), in the book's shape
(docs/architecture.md, "The engine and the book"): `study` (the `Study`: its options and `run`,
and the driver's `RECIPE`), `presets` (`ValidationParams`), `plan`, `analysis` (store ->
result, and DEAP's runs; `analysis.report` its markdown and figure, `analysis.deap_koza` the
DEAP twin); `power` (`--power`, evorobo against DEAP with power: `power.analysis`, with
`power.report`) a side investigation of the same shape. It has no report page.

This module is only the package's map: the CLI imports the study (`study`) to list it.
"""
