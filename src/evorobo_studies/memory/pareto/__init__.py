"""The memory study's Pareto front (`evorobo study memory --pareto`): `analysis` (NSGA-II over
FSMs, food eaten against states used).
"""
