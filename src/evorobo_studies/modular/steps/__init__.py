"""The modular's integration step study: random bodies' fitness against a fine step (`evorobo
study modular --step-study`): `analysis`.
"""
