"""The symmetry study's readings never tried (docs/symmetry-study.md): `analysis` (each
reading's landscape beside the default's), `gp` (the GP under the readings that reorder case B).
"""
