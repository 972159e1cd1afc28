"""Studies on the engine: linearisation and modal analysis, stability (critical clearing time), PI-only figures.

Import the modules themselves (this package imports nothing, so the modules may import each other).
"""
