"""The physics layer: the random radio channel, trilateration, the Cramer-Rao bound,
energy models and the grid behind "who can hear". It builds on the core only and knows
nothing of missions, fields or planners.
"""
