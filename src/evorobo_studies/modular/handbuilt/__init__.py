"""The modular's hand-built robots: robots built by hand, scored on the study's tasks (`evorobo
study modular --handbuilt`): `analysis` (the runs and the stored summary), `report` (its
markdown and figures).
"""
