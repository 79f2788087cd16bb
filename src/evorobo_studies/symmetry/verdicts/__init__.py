"""The symmetry study's verdicts with a cause (docs/symmetry-study.md, "Verdicts with a cause"):
`analysis` (each claim's statistic and verdict), `causes` (each verdict's cause), `stored` (the
stored variants' verdicts under the current rules).
"""
