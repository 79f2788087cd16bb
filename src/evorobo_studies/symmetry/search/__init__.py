"""The symmetry study's model or search (docs/symmetry-study.md, "Model or search"): `analysis`
(the runs measured against the landscape).
"""
