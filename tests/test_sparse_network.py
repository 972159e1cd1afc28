"""The sparse network path (from network.SPARSE_MIN_BUSES buses on: the power flow's sparse Jacobian, the
network reduction's SuperLU factorisation) gives the dense path's numbers to rounding; forced here on the 39-bus
system, which is below the threshold."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from wind_grid_envs.sim import BusFault, Simulation, build_system, load_case, solve_power_flow
from wind_grid_envs.sim.network import network, powerflow


def _build(case):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # ieee39: xl above xd2, as published
        return build_system(case)


@pytest.fixture
def sparse_everywhere(monkeypatch):
    monkeypatch.setattr(network, "SPARSE_MIN_BUSES", 1)
    monkeypatch.setattr(powerflow, "SPARSE_MIN_BUSES", 1)


def test_the_sparse_power_flow_solves_as_the_dense_one(sparse_everywhere):
    case = load_case("ieee39")
    sparse = solve_power_flow(case)
    network.SPARSE_MIN_BUSES = powerflow.SPARSE_MIN_BUSES = 10**9  # (restored by monkeypatch)
    dense = solve_power_flow(case)
    assert np.max(np.abs(sparse.v - dense.v)) < 1e-13 and sparse.iterations == dense.iterations


def test_the_sparse_network_reduction_is_the_dense_inverse_to_rounding(sparse_everywhere):
    system = _build("ieee39")
    y = system.y_base
    cols = system.active_bus
    z = network.inverse_columns(y, cols)
    assert np.max(np.abs(z - np.linalg.inv(y)[:, cols])) < 1e-15
    singular = np.zeros((150, 150), complex)
    with pytest.raises(np.linalg.LinAlgError):
        network.inverse_columns(singular, [0])


def test_a_fault_run_on_the_sparse_path_follows_the_dense_one(sparse_everywhere, monkeypatch):
    events = [BusFault(16, 0.5, 0.6, r=0.0, x=1e-4)]
    t = np.arange(0, 2, 0.01)
    sparse = Simulation(_build("ieee39"), events=events, h=0.005).run(2.0, t_eval=t).columns()
    monkeypatch.setattr(network, "SPARSE_MIN_BUSES", 10**9)
    monkeypatch.setattr(powerflow, "SPARSE_MIN_BUSES", 10**9)
    dense = Simulation(_build("ieee39"), events=events, h=0.005).run(2.0, t_eval=t).columns()
    assert max(np.max(np.abs(sparse[k] - dense[k])) for k in dense if k.startswith("omega_G")) < 1e-11
