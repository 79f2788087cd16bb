"""The symmetry's census: random robots classified under a model, their basins beside the
landscape's class optima (`evorobo pursuit census`): `analysis` (the census), `summary` (its
tables and figure).
"""
