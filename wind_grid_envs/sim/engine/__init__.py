"""The compiled engine: RK4 stepping of a batch of systems with events and records (``kernel``), the optional
exponential step of fast lags, the ``Simulation`` object around it and the warm-up that compiles it.

Import the modules themselves (this package imports nothing, so the modules may import each other).
"""
