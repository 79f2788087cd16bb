"""The modular's re-scoring: every finished run's best robot scored again under perturbations:
`analysis`, `report` (its markdown and figure).
"""
