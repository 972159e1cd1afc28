"""Physics layer: a batched positive-sequence phasor (RMS) transient-stability engine.

Imports nothing above it (no gymnasium, no torch).
"""

from .case import Case, CaseError, available_cases, load_case
from .engine.simulation import Simulation, SimulationError, Trajectory
from .network.events import BusFault, EventError, LineClose, LineTrip
from .network.powerflow import PowerFlowError, solve_power_flow
from .system import InitError, System, build_system

__all__ = [
    "BusFault",
    "Case",
    "CaseError",
    "EventError",
    "InitError",
    "LineClose",
    "LineTrip",
    "PowerFlowError",
    "Simulation",
    "SimulationError",
    "System",
    "Trajectory",
    "available_cases",
    "build_system",
    "load_case",
    "solve_power_flow",
]
