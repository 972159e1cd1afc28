"""The ADP agents on their published benchmark: cart-pole balancing, He, Ni & Fu 2012 / Si & Wang 2001.

Validates :class:`agents.GrHDP` and :class:`agents.HDP` as ANDES validates the engine: the same protocol as the
papers, the published numbers printed beside ours.

Protocol (He 2012 Sec. 3; Si & Wang 2001 Sec. IV):

* Plant: gymnasium's ``CartPole-v1`` dynamics (Barto et al. 1983, Euler steps of 0.02 s; the papers add friction
  mu_c = 0.0005, mu_p = 0.000002, which gymnasium leaves out). Failure: |theta| > 12 deg or |x| > 2.4 m.
* Action: the agent's continuous u in (-1, 1) is fed to the critic; the cart gets F = +10 N if u > 0, else
  -10 N (He eq. (26), sgn; u = 0 exactly has probability zero and pushes left).
* Reinforcement: r = 0 at every step, r = -1 at the failure step; no other signal.
* Initial state of every trial (He 2012 Sec. 3.2): x = x_dot = 0, theta uniform in [-0.1, 0.1] deg, theta_dot
  uniform in [-0.5, 0.5] deg/s (the text prints the rate range ambiguously, as "[-0.5, 0.5] 180/pi rad/s";
  this reading keeps it of the angle's size). ``--init gym`` uses gymnasium's reset instead (every state
  uniform in +-0.05).
* A run: trials until one lasts ``--steps`` (6,000, the length of He 2012's Figs. 6-7 trajectories) steps
  without failure (success; the trial count is reported), or ``--max-trials`` (1,000, Si & Wang) trials fail.
  Every run has its own seed (weights and initial states); trial 1 starts from random weights, later trials
  carry them on.
* Sensors: the agent sees each state divided by its range, x / 2.4 m, x_dot / 2 m/s, theta / 12 deg,
  theta_dot / 2 rad/s (the failure bounds, and the speeds reached near them), so that every network input is
  O(1), as the power-system envs scale theirs. Neither paper says how its inputs were scaled; ``--raw`` feeds
  the states in SI units (see the last section for what that gives).
* Noise rows (He 2012 Table 2, after Si & Wang): ``actuator5`` multiplies the force by 1 + U(-0.05, 0.05) every
  step; ``sensor5`` multiplies every measured state by 1 + U(-0.05, 0.05) (the agent sees the noisy state; the
  failure test uses the true one). The papers' wording ("uniform 5 % a./s.") does not define the noise further.

Published (He 2012 Table 2; the HDP columns there are Si & Wang's own results): success rate / mean trials,
GrHDP noise-free 100 % / 13.7, uniform 5 % actuator 100 % / 16.1, 10 % actuator 100 % / 20.6, uniform 5 %
sensor 100 % / 12.6, 10 % sensor 100 % / 14.4; HDP 100 % / 6, 8, 14, 32, 54.

Measured with the defaults (100 runs per row, seeds 0-99, 1,000-trial budget; success / mean / median trials):
GrHDP noise-free 96 % / 49.2 / 3.5, actuator5 55 % / 167.5 / 49; HDP noise-free 100 % / 33.7 / 6.0, actuator5
69 % / 124.7 / 27. Under actuator noise the failed runs balance for 230-290 steps per trial on average but not
6,000; 8 of GrHDP's lock into a constant push (trials of 9 steps).

Conventions tried on the way to the agents' defaults (screens of 10-40 runs, seeds from 0, He 2012 initial
states, 200-300 trial budget unless stated; "x/n" = runs that balanced the pole, mean trials of those):

* Before the review's fixes (bias in every layer, no update at the failure step, one schedule over the whole
  run, caps 150/120/100, |e| thresholds, init +-0.5, weights clipped at +-10): 0/20 for both (the review).
* The review's fixes 1-3 on that code (failure-step update, per-trial schedule, biases frozen at 0), gymnasium's
  initial states, raw SI inputs: HDP 2/10; the review quotes 19/20 and 18/20 for its own copy, which this
  harness does not reproduce.
* Every fix (no bias, E = e^2/2 thresholds, He's caps, no clipping), raw SI inputs: init +-0.1: GrHDP 1/10,
  HDP 7/10 (mean 521 trials, 1,000 budget); init +-0.5: GrHDP 1/10; +-1.0: GrHDP 2/10. The action net locks
  into a constant push (u of one sign for the whole trial, trials of 9 steps), and with E thresholds most steps
  do not update at all: the errors of O(0.01) never reach Tc = 0.05 (|e| > 0.32) or Ta = 0.005 (|e| > 0.1).
* The same with |e| thresholds and the caps 150/120/100 (the review's copy minus clipping): GrHDP 0/10
  (sequential order) and 2/10 (cooperative), HDP 1/10 to 2/10.
* Normalised sensors (this benchmark's default), E thresholds: HDP init +-0.1 9/10 (39), +-0.5 40/40 (22.2,
  median 9), +-1.0 40/40 (22.4, median 6.5; the default), +-1.5 40/40 (45.1); GrHDP sequential +-0.5 4/10,
  +-1.0 32/40 (24.2), +-1.5 38/40 (22.1, median 4; the default), +-2.0 (cooperative) 37/40 (33.1); GrHDP
  cooperative (reference and critic cycles interleaved) +-1.0 32/40 (26.5), +-1.5 37/40 (33.4).
* Other sensor scalings, GrHDP +-1.0: x_dot and theta_dot / 1 instead of / 2: 14/20 (13.0); theta / 0.1 rad
  with the rest raw: 18/20 (9.7); theta and theta_dot in degrees: 3/20; raw SI: 3/20.
* GrHDP with Si & Wang's floor l(f) = 0.005 instead of He's 0.001 (+-1.0): 35/40 (27.4). With the schedule
  at its floor, the failure step of a trial longer than 30 steps moves the reference net by at most
  50 x 0.001 x its gradient: a run that has not learnt in its first, short trials learns slowly (the long tail
  of the trial counts).
* GrHDP without the u -> s -> J path in the action gradient (``s_path=False``): 7/10 (+-1.0), 8/10
  (+-1.0, cooperative); 10 hidden units instead of 6 (cooperative, +-1.0, gymnasium's initial states): 15/20.
* Why the bias-free nets struggle: without biases every net is an odd function of its inputs, so the critic
  gives mirror-image states (a failure to the left and one to the right) opposite values; only the action input
  breaks the symmetry. He 2012 writes its nets without biases (eqs. (9)-(12), (17)-(19)) and is followed here.

* The actuator-noise gap's levers (20 runs, 250-trial budget; GrHDP / HDP success): none 25 / 45 %; both floors at
  0.005 65 / 45 %; at 0.01 90 / 80 % (noise-free 95 / 95 %, against 90 / 100 % at the published floors); the papers'
  friction terms (``--friction``) 40 / 55 %; floor 0.01 and friction 90 / 60 %. ``model-hdp``, ``ls-hdp``,
  ``ls-grhdp`` (not published agents): 0 / 10 runs noise-free each; they learn only from non-terminal held
  transitions, and the reward is 0 until the failure, so they have nothing to learn from.

Usage: ``python benchmarks/studies/adp_cartpole.py [--runs 100] [--agents grhdp hdp] [--noise none actuator5 sensor5]``
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.envs.classic_control.cartpole import CartPoleEnv

#: He 2012 Table 2: (success %, mean trials) per noise condition, GrHDP (He 2012) and HDP (Si & Wang 2001)
PUBLISHED = {
    "grhdp": {"none": (100, 13.7), "actuator5": (100, 16.1), "actuator10": (100, 20.6), "sensor5": (100, 12.6),
              "sensor10": (100, 14.4)},
    "hdp": {"none": (100, 6), "actuator5": (100, 8), "actuator10": (100, 14), "sensor5": (100, 32),
            "sensor10": (100, 54)},
}  # fmt: skip
NOISE = {"none": (0.0, 0.0), "actuator5": (0.05, 0.0), "actuator10": (0.10, 0.0), "sensor5": (0.0, 0.05),
         "sensor10": (0.0, 0.10)}  # fmt: skip
FORCE_N = 10.0
#: friction coefficients of the cart on the track and of the pole on the cart (Barto, Sutton & Anderson 1983)
MU_CART, MU_POLE = 0.0005, 0.000002
#: sensor ranges the states are divided by (module docstring): x (m), x_dot (m/s), theta (rad), theta_dot (rad/s)
STATE_RANGE = np.array([2.4, 2.0, 12.0 * math.pi / 180.0, 2.0])


class SignForceCartPole(gym.Env):
    """Gymnasium's cart-pole plant under the ADP benchmark's interface (module docstring): a Box(-1, 1, (1,))
    action whose sign picks +-10 N, reward 0 and -1 at failure, no time limit, He 2012's initial states and
    optional uniform actuator / sensor noise (fractions of the force / of each measured state)."""

    def __init__(self, actuator_noise: float = 0.0, sensor_noise: float = 0.0, init: str = "he2012",
                 normalise: bool = True, friction: bool = False):  # fmt: skip
        if init not in ("he2012", "gym"):
            raise ValueError(f"init must be 'he2012' or 'gym', got {init!r}")
        for name, v in (("actuator_noise", actuator_noise), ("sensor_noise", sensor_noise)):
            if not (math.isfinite(v) and 0.0 <= v < 1.0):
                raise ValueError(f"{name} must be a fraction in [0, 1), got {v!r}")
        self.plant = CartPoleEnv()
        self.actuator_noise, self.sensor_noise, self.init = float(actuator_noise), float(sensor_noise), init
        self.friction = bool(friction)
        self._scale = 1.0 / STATE_RANGE if normalise else np.ones(4)
        self.action_space = spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.observation_space = spaces.Box(-np.inf, np.inf, (4,), np.float64)

    def _observe(self) -> np.ndarray:
        s = np.array(self.plant.state, dtype=np.float64)
        if self.sensor_noise:
            s = s * (1.0 + self.np_random.uniform(-self.sensor_noise, self.sensor_noise, 4))
        return s * self._scale

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.plant.reset(seed=int(self.np_random.integers(2**31)))
        if self.init == "he2012":
            deg = math.pi / 180.0
            self.plant.state = np.array([0.0, 0.0, self.np_random.uniform(-0.1, 0.1) * deg,
                                         self.np_random.uniform(-0.5, 0.5) * deg])  # fmt: skip
        return self._observe(), {}

    def step(self, action):
        u = float(np.asarray(action).reshape(-1)[0])
        if not math.isfinite(u):
            raise ValueError(f"action is {u}: actions must be finite")
        gain = 1.0 + (self.np_random.uniform(-self.actuator_noise, self.actuator_noise) if self.actuator_noise else 0.0)
        self.plant.force_mag = FORCE_N * gain
        if self.friction:
            failed = self._step_with_friction(self.plant.force_mag if u > 0.0 else -self.plant.force_mag)
        else:
            _, _, failed, _, _ = self.plant.step(1 if u > 0.0 else 0)
        return self._observe(), (-1.0 if failed else 0.0), bool(failed), False, {}

    def _step_with_friction(self, force: float) -> bool:
        """One Euler step of the cart-pole with the cart's and the pole's friction (Barto, Sutton & Anderson 1983,
        the equations Si & Wang 2001 and He 2012 simulate; mu_c = 0.0005, mu_p = 0.000002), on Gymnasium's
        constants and thresholds; returns whether the pole fell or the cart left the track."""
        pl = self.plant
        x, x_dot, th, th_dot = (float(v) for v in pl.state)
        m, mc, half = pl.masspole, pl.masscart, pl.length
        c, s = math.cos(th), math.sin(th)
        f_cart = MU_CART * float(np.sign(x_dot))
        tmp = (-force - m * half * th_dot**2 * s + f_cart) / (mc + m)
        th_acc = (pl.gravity * s + c * tmp - MU_POLE * th_dot / (m * half)) / (
            half * (4.0 / 3.0 - m * c * c / (mc + m))
        )
        x_acc = (force + m * half * (th_dot**2 * s - th_acc * c) - f_cart) / (mc + m)
        tau = pl.tau
        pl.state = np.array([x + tau * x_dot, x_dot + tau * x_acc, th + tau * th_dot, th_dot + tau * th_acc])
        return bool(abs(pl.state[0]) > pl.x_threshold or abs(pl.state[2]) > pl.theta_threshold_radians)


@dataclass(frozen=True)
class RunSpec:
    agent: str
    seed: int
    noise: str = "none"
    init: str = "he2012"
    normalise: bool = True
    max_trials: int = 1000
    success_steps: int = 6000
    friction: bool = False


def run_once(spec: RunSpec, agent_kwargs: dict | None = None) -> dict:
    """One run of the protocol: trials until one lasts ``success_steps`` (success) or ``max_trials`` failed.

    Returns {"success", "trials" (the successful trial's number, or max_trials), "steps" (total), "last_len"}."""
    from agents import HDP, LSHDP, GrHDP, LSGrHDP, ModelHDP

    act_noise, sens_noise = NOISE[spec.noise]
    env = SignForceCartPole(act_noise, sens_noise, spec.init, spec.normalise, spec.friction)
    cls = {"grhdp": GrHDP, "hdp": HDP, "model-hdp": ModelHDP, "ls-hdp": LSHDP, "ls-grhdp": LSGrHDP}[spec.agent]
    agent = cls(env, seed=spec.seed, **(agent_kwargs or {}))
    env.reset(seed=spec.seed)  # one stream of initial states and noise per run
    total = 0
    for trial in range(1, spec.max_trials + 1):
        obs, _ = env.reset()
        agent.reset_trial()
        reward, failed, n = 0.0, False, 0
        while True:
            action = agent.step(obs, reward, failed)  # adapts with r(t), the failure step included
            if failed:
                break
            if n >= spec.success_steps:
                return {"success": True, "trials": trial, "steps": total, "last_len": n}
            obs, reward, failed, _, _ = env.step(action)
            n += 1
            total += 1
    return {"success": False, "trials": spec.max_trials, "steps": total, "last_len": n}


def _run(args):
    spec, kw = args
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    t0 = time.perf_counter()
    out = run_once(spec, kw)
    out["wall_s"] = time.perf_counter() - t0
    return asdict(spec), out


def run_many(specs: list[RunSpec], agent_kwargs: dict | None = None, workers: int | None = None) -> list[dict]:
    """Run the specs (in a process pool when ``workers`` > 1); returns [{"spec", "result"}] in spec order."""
    jobs = [(s, agent_kwargs) for s in specs]
    workers = min(os.cpu_count() or 1, 2) if workers is None else workers
    if workers <= 1:
        done = [_run(j) for j in jobs]
    else:
        with ProcessPoolExecutor(workers) as pool:
            done = list(pool.map(_run, jobs, chunksize=max(1, len(jobs) // (4 * workers))))
    return [{"spec": s, "result": r} for s, r in done]


def summarise(rows: list[dict]) -> dict:
    """Success rate (%), mean and median trials over the successful runs, runs, mean wall time."""
    ok = [r["result"]["trials"] for r in rows if r["result"]["success"]]
    return {
        "runs": len(rows),
        "success_pct": 100.0 * len(ok) / len(rows),
        "mean_trials": statistics.fmean(ok) if ok else float("nan"),
        "median_trials": statistics.median(ok) if ok else float("nan"),
        "wall_s": statistics.fmean(r["result"]["wall_s"] for r in rows),
    }


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=100, help="runs per agent and noise condition (default 100)")
    ap.add_argument(
        "--agents",
        nargs="+",
        default=["grhdp", "hdp"],
        choices=["grhdp", "hdp", "model-hdp", "ls-hdp", "ls-grhdp"],
        help="agents (default grhdp hdp; model-hdp, ls-hdp, ls-grhdp: the least-squares agents with their defaults, "
        "not published agents)",
    )
    ap.add_argument("--noise", nargs="+", default=["none", "actuator5", "sensor5"], choices=sorted(NOISE))
    ap.add_argument("--init", default="he2012", choices=["he2012", "gym"], help="initial-state distribution")
    ap.add_argument("--raw", action="store_true", help="feed the states in SI units (no sensor normalisation)")
    ap.add_argument("--steps", type=int, default=6000, help="steps a trial must last to succeed (default 6000)")
    ap.add_argument("--max-trials", type=int, default=1000, help="trial budget of a run (default 1000)")
    ap.add_argument("--seed0", type=int, default=0, help="first run's seed; runs use seed0 .. seed0 + runs - 1")
    ap.add_argument("--workers", type=int, default=None, help="processes (default: up to 2)")
    ap.add_argument(
        "--friction",
        action="store_true",
        help="the papers' cart and pole friction (Barto, Sutton & Anderson 1983; Gymnasium has none)",
    )
    ap.add_argument(
        "--lr-final",
        type=float,
        default=None,
        help="the GrHDP/HDP learning-rate floor l(f), a lever (default: the agent's, 0.001)",
    )
    ap.add_argument("--out", default=None, help="write the per-run results and the summary to this JSON file")
    args = ap.parse_args(argv)
    for name in ("runs", "steps", "max_trials"):
        if getattr(args, name) < 1:
            ap.error(f"--{name.replace('_', '-')} must be >= 1")
    table, everything = {}, []
    t0 = time.perf_counter()
    print(f"cart-pole, {args.runs} runs each, success = a trial of {args.steps} steps within {args.max_trials} "
          f"trials, init {args.init}, {'raw' if args.raw else 'normalised'} sensors")  # fmt: skip
    print(f"{'agent':6s} {'noise':11s} {'success':>8s} {'mean tr.':>9s} {'median':>7s}   published (He 2012 Tab. 2)",
          flush=True)  # fmt: skip
    for agent in args.agents:
        for noise in args.noise:
            specs = [RunSpec(agent, args.seed0 + k, noise, args.init, not args.raw, args.max_trials, args.steps,
                             args.friction) for k in range(args.runs)]  # fmt: skip
            kw = {"lr_final": args.lr_final} if args.lr_final is not None and agent in ("grhdp", "hdp") else None
            rows = run_many(specs, kw, workers=args.workers)
            s = table[(agent, noise)] = summarise(rows)
            everything += rows
            pub = PUBLISHED.get(agent, {}).get(noise)
            pub_s = f"{pub[0]:3d} % / {pub[1]}" if pub else "-"
            print(f"{agent:6s} {noise:11s} {s['success_pct']:7.0f}% {s['mean_trials']:9.1f} {s['median_trials']:7.1f}"
                  f"   {pub_s}", flush=True)  # fmt: skip
    wall = time.perf_counter() - t0
    print(f"({wall:.0f} s)")
    summary = {f"{a}/{n}": s for (a, n), s in table.items()}
    if args.out:
        from agents.atomic_write import write_atomic

        blob = {"args": vars(args), "summary": summary, "runs": everything, "wall_s": wall}
        write_atomic(args.out, json.dumps(blob, indent=1).encode())
    return summary


if __name__ == "__main__":
    sys.exit(0 if main() else 1)
