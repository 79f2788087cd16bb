"""The symmetry's illumination: MAP-Elites over the sensor axes at the GP's budget (`evorobo
study symmetry --illuminate`): `analysis`.
"""
