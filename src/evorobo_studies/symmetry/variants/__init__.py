"""The symmetry study's readings as variants (`evorobo study symmetry --variant`): `analysis`
(the variants, the sensitivity and verdict tables), `seeding` (the seeded variants' generation
0).
"""
