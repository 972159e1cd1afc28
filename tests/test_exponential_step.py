"""The exponential (ETDRK4) step of the converters' fast linear lags, ``Simulation(stiff_step="exponential")``."""

import math
from fractions import Fraction

import numpy as np
import pytest

from benchmarks.studies.step_schedule import scenario, worst_change
from wind_grid_envs.sim import Simulation, SimulationError, build_system
from wind_grid_envs.sim.engine.exponential import (
    ETD_E,
    ETD_E2,
    ETD_F1,
    ETD_F2,
    ETD_F3,
    ETD_Q,
    ETD_ROWS,
    etd_coefficients,
    phi123,
)


def _phi_exact(z: Fraction, k: int, terms: int = 160) -> float:
    """phi_k(z) = sum_n z^n / (n + k)!, summed in exact rational arithmetic."""
    return float(sum(z**n / math.factorial(n + k) for n in range(terms)))


@pytest.mark.parametrize("z", ["-1e-9", "-0.001", "-0.5", "-0.999", "-1.001", "-2", "-7.5", "-25"])
def test_the_phi_functions_match_their_series_to_rounding_on_both_sides_of_the_switch(z):
    got = phi123(float(z))
    for k, value in enumerate(got, start=1):
        assert value == pytest.approx(_phi_exact(Fraction(z), k), rel=4e-15, abs=0.0), k


def test_one_exponential_step_of_a_linear_lag_is_exact_for_any_step():
    """x' = lam (x - u) with u constant: N = -lam u, and x(h) = u + (x0 - u) e^{lam h}, also at |lam h| >> 1."""
    lam = np.array([-200.0, -50.0, -5000.0])
    u, x0 = 0.7, -0.3
    for dt in (1e-4, 0.005, 0.02):
        cf = np.zeros((ETD_ROWS, 3))
        etd_coefficients(lam, dt, cf)
        n = -lam * u
        a = cf[ETD_E2] * x0 + cf[ETD_Q] * n
        c = cf[ETD_E2] * a + cf[ETD_Q] * n  # 2 N(b) - N(x) = N for a constant N
        assert np.allclose(a, u + (x0 - u) * np.exp(0.5 * lam * dt), rtol=0, atol=1e-15)
        assert np.allclose(c, u + (x0 - u) * np.exp(lam * dt), rtol=0, atol=1e-15)
        x1 = cf[ETD_E] * x0 + (cf[ETD_F1] + 4 * cf[ETD_F2] + cf[ETD_F3]) * n
        assert np.allclose(x1, u + (x0 - u) * np.exp(lam * dt), rtol=0, atol=1e-15)


@pytest.mark.parametrize("case", ["two_area_wind_s1", "zhangdong"])
def test_the_operating_point_stays_an_equilibrium_of_the_exponential_step(case):
    system = build_system(case)
    sim = Simulation(system, stiff_step="exponential", h=0.01)
    sim.reset(0.0)
    sim.advance(3.0)
    assert np.max(np.abs(sim.x[0] - system.x0)) < 1e-10


def test_the_exponential_step_converges_to_the_same_trajectory_as_rk4():
    """Both methods at a fine step through the scenario fault: the same solution (a wrong coefficient would
    leave an O(h^0) difference)."""
    system, ev, t0, t_eval = scenario("two_area_wind_s1")
    t_eval = t_eval[t_eval <= ev[0].t_off_s + 1.0]
    cols = {}
    for method in ("rk4", "exponential"):
        sim = Simulation(system, events=ev, h=0.000625, stiff_step=method)
        sim.reset(t0)
        cols[method] = sim.run(float(t_eval[-1]), t_eval=t_eval).columns()
    worst, name = worst_change(cols["exponential"], cols["rk4"])
    assert worst < 2e-4, name


def test_a_kundur_case_without_converters_steps_the_same_either_way_bit_for_bit():
    system = build_system("kundur_andes")
    out = []
    for method in ("rk4", "exponential"):
        sim = Simulation(system, h=0.005, stiff_step=method)
        sim.reset(0.0)
        sim.x[0, 1] += 1e-3  # a speed kick
        sim.advance(1.0)
        out.append(sim.x.copy())
    np.testing.assert_array_equal(out[0], out[1])


def test_an_unknown_stiff_step_is_refused_by_name():
    with pytest.raises(SimulationError, match="stiff_step"):
        Simulation(build_system("zhangdong"), stiff_step="implicit")
