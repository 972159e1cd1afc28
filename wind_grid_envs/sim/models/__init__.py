"""Device models: each family's equations (compiled), parameters and steady-state initialisation, and the
memory layout of their states and parameters.

Import the modules themselves (this package imports nothing, so the modules may import each other).
"""
