"""The ADP agents on their published benchmark (He, Ni & Fu 2012; Si & Wang 2001): benchmarks/studies/adp_cartpole.py,
20 runs per agent (the benchmark runs 100) with a 250-trial budget (the benchmark's is 1,000; of seeds 0-19 every
run that succeeded in the 100-run benchmark did so within 213 trials, and the two failed runs cost 4x less time
here). The protocol is deterministic per seed, so the success rates below are the ones measured when this test was
written on the project machine; the margins cover another machine's floating point (a chaotic learner can diverge
from a different libm)."""

import numpy as np
import pytest

from benchmarks.studies.adp_cartpole import RunSpec, SignForceCartPole, run_many, summarise

RUNS = 20
MAX_TRIALS = 250
#: measured: success % over seeds 0-19, and the margin. Benchmark (100 runs, 1,000 trials), seeds 0-19: GrHDP
#: 18/20, mean 32.8 trials (seeds 0 and 8 fail); HDP 20/20, mean 27.0 trials.
MEASURED = {"grhdp": (90.0, 10.0), "hdp": (100.0, 10.0)}


@pytest.mark.slow
@pytest.mark.parametrize("agent", ["grhdp", "hdp"])
def test_agents_balance_the_cart_pole_in_the_published_protocol(agent):
    rows = run_many([RunSpec(agent, seed, max_trials=MAX_TRIALS) for seed in range(RUNS)], workers=2)
    s = summarise(rows)
    trials = [r["result"]["trials"] if r["result"]["success"] else None for r in rows]
    print(f"{agent}: {s['success_pct']:.0f} % of {RUNS} runs, mean {s['mean_trials']:.1f} / median "
          f"{s['median_trials']:.1f} trials; per run {trials}")  # fmt: skip
    measured, margin = MEASURED[agent]
    assert s["success_pct"] >= measured - margin


def test_the_benchmark_plant_is_gymnasiums_cart_pole_with_sign_forces_and_failure_reward():
    env = SignForceCartPole(normalise=False)
    obs, _ = env.reset(seed=3)
    assert obs[0] == 0.0 and obs[1] == 0.0 and abs(obs[2]) <= np.deg2rad(0.1) and abs(obs[3]) <= np.deg2rad(0.5)
    rewards, failed, n = [], False, 0
    while not failed:
        obs, r, failed, trunc, _ = env.step(np.array([0.3]))  # u > 0: +10 N every step
        rewards.append(r)
        n += 1
    assert not trunc and rewards[-1] == -1.0 and set(rewards[:-1]) <= {0.0}
    assert abs(obs[2]) > np.deg2rad(12) or abs(obs[0]) > 2.4
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([np.nan]))
    with pytest.raises(ValueError, match="actuator_noise"):
        SignForceCartPole(actuator_noise=1.5)
    # normalised sensors: every state divided by its range
    a, b = SignForceCartPole(normalise=False), SignForceCartPole()
    xa, _ = a.reset(seed=1)
    xb, _ = b.reset(seed=1)
    np.testing.assert_allclose(xb, xa / np.array([2.4, 2.0, np.deg2rad(12), 2.0]))


def test_the_friction_dynamics_reduce_to_gymnasiums_without_friction(monkeypatch):
    """The benchmark's cart-pole with the papers' friction terms (Barto, Sutton & Anderson 1983) is Gymnasium's
    cart-pole when the friction coefficients are zero, step for step; with them the trajectory differs."""
    import benchmarks.studies.adp_cartpole as cp

    def trajectory(friction):
        env = cp.SignForceCartPole(friction=friction)
        env.reset(seed=3)
        return np.array([env.step(np.array([1.0 if k % 3 else -1.0]))[0] for k in range(40)])

    plain = trajectory(False)
    with_friction = trajectory(True)
    assert not np.array_equal(plain, with_friction)
    monkeypatch.setattr(cp, "MU_CART", 0.0)
    monkeypatch.setattr(cp, "MU_POLE", 0.0)
    np.testing.assert_allclose(trajectory(True), plain, rtol=1e-12, atol=1e-12)
