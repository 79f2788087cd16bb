"""The baseline study's powered comparison (`evorobo study baseline --power`): `analysis` (its
parameters, experiments and DEAP's runs, and the driver's `RECIPE`), `report` (store ->
result: the tests, the markdown and the figure).
"""
