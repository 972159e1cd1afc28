"""The network: admittance matrices and branch flows, the power flow, disturbances (faults, trips) as network
topologies, and the compiled network solution at each integration stage.

Import the modules themselves (this package imports nothing, so the modules may import each other).
"""
