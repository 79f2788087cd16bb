"""The symmetry's landscape: the pursuit task's fitness landscape over the sensor axes, found by
CMA-ES per region class (`evorobo pursuit landscape`): `analysis` (the search), `tables` and
`summary` (what it is shown as).
"""
