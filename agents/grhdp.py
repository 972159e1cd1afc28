"""GrHDP: goal-representation heuristic dynamic programming (paper Sec. III; He, Ni & Fu 2012)."""

from __future__ import annotations

from .adp_base import ADPAgent


class GrHDP(ADPAgent):
    """Online GrHDP controller with an action net, a reference (goal) net and a critic (paper Sec. III, Fig. 6;
    He, Ni & Fu 2012, "A three-network architecture for on-line learning and optimization based on adaptive
    dynamic programming", Neurocomputing 78, 3-13).

    The published conventions it follows (He 2012 unless stated; :mod:`agents.adp_kernel` has the equations):

    * **Networks**: three layers each (one hidden layer of ``n_hidden`` bipolar sigmoids) and **no bias terms**
      (He eqs. (9)-(12), (17)-(19) sum over the inputs only). Action net x -> u (bipolar outputs), reference net
      (x, u) -> s (bipolar output), critic (x, u, s) -> J (linear output). Hidden size: He 2012 does not state
      it for the cart-pole; 6 is Si & Wang's cart-pole network (He 2012 follows their setup).
    * **Errors**: e_a = J(t) - U_c with U_c = 0; e_f = alpha J(t) - [J(t-1) - r(t)]; e_c = alpha J(t) -
      [J(t-1) - s(t)], each E = e^2 / 2 (He eqs. (3)-(5); the paper's eq. (6)).
    * **Gradient paths** (He eqs. (6)-(8), (13)-(23); the paper's eq. (7)): the reference net through the
      critic's s input, dE_f/dw_f = alpha e_f (dJ/ds)(ds/dw_f); the critic directly, alpha e_c dJ/dw_c; the
      action net through the total dJ/du (u -> J and u -> s -> J: He 2012 refers to Si & Wang for the action net
      and does not spell out the s path; the chain rule includes it).
    * **Order and stopping** (He Sec. 2.3; also He & Zhong 2018, "Learning without external reward", IEEE
      Comput. Intell. Mag., Algorithm 1): each step, the reference net, then the critic, then the action net,
      each repeating its update until E <= its threshold (Tr, Tc, Ta) or ``N`` internal cycles (Nr, Nc, Na),
      recomputing the forward pass after every update (the cart-pole default). ``cooperative=True``, the
      power-system setting (:data:`agents.settings.POWER_SYSTEM`), alternates the reference net's and the
      critic's cycles, the paper's "cooperative learning strategy" (Tang et al. Sec. III-B, workflow step 4).
    * **Terminal step**: the failure step adapts like any other (He and Si & Wang apply the same errors there);
      that is where r = -1 enters the weights.
    * **Schedule**: every rate starts at 0.3 and is "decreased by 0.05 every five time steps until it reach
      l(f) and stay thereafter" (He Sec. 3.2, Table 1: l(f) = 0.001); the clock restarts with each trial.
    * **Trials** (paper Sec. III-C; He Sec. 3.2): trial 1 starts from random weights, later trials carry the
      weights on; a trial's first step only acts (no J(t-1) yet).
    * **Which steps adapt**: every step of a trial after its first, the failure step included; a net's update
      runs only while its E exceeds its threshold. In the power-system envs every observation and reward is 0
      until the fault (the pre-fault steady state), so bias-free nets output u = s = J = 0 and nothing adapts
      before the fault: learning waits for the disturbance by itself, while the schedule runs from the trial's
      start as published (``lr_clock="disturbance"`` starts it at the fault instead; an ablation).
    * **Initial weights**: He 2012 and Si & Wang do not state the range. ``init_range`` = 1.5 (uniform; HDP
      1.0) is the choice this project measured on the published cart-pole protocol
      (``benchmarks/studies/adp_cartpole.py``; its docstring lists what other ranges gave). Weights are not clipped
      (neither paper clips them).

    Defaults are He 2012's cart-pole settings (Table 1): Nc/Na/Nr = 80/100/50, Tc/Ta/Tr = 0.05/0.005/0.05,
    alpha = 0.95. The paper's power-system settings differ and are collected, each difference stated, in
    :data:`agents.settings.POWER_SYSTEM`.

    :param env: a Gymnasium env with Box observations and actions (or pass the spaces).
    :param n_hidden: hidden neurons of each net (6).
    :param alpha: discount factor alpha (0.95).
    :param lr_action, lr_critic, lr_reference: initial learning rates la(0), lc(0), lr(0) (0.3 each).
    :param lr_final: floor l(f) of the learning rates (0.001).
    :param lr_decay: amount subtracted every ``lr_decay_every`` steps of a trial (0.05 every 5 steps).
    :param n_action_iters, n_critic_iters, n_reference_iters: internal cycles Na = 100, Nc = 80, Nr = 50.
    :param tol_action, tol_critic, tol_reference: thresholds on E = e^2 / 2: Ta = 0.005, Tc = 0.05, Tr = 0.05.
    :param init_range: initial weights uniform in [-init_range, init_range] (trial 1; 1.5, see above).
    :param reward_scale: factor on the reward before learning (1: the published setting; the thresholds are
        absolute, so they act on the scaled reward).
    :param obs_scale: factor on the observation before the networks (1: the published setting).
    :param seed: seed of the initial weights (and of env resets in :meth:`learn`).
    """

    algorithm = "grhdp"
    uses_reference = True
    PUBLISHED = dict(n_hidden=6, alpha=0.95, lr_action=0.3, lr_critic=0.3, lr_reference=0.3, lr_final=0.001,
                     lr_decay=0.05, lr_decay_every=5, n_action_iters=100, n_critic_iters=80, n_reference_iters=50,
                     tol_action=0.005, tol_critic=0.05, tol_reference=0.05, init_range=1.5, reward_scale=1.0,
                     obs_scale=1.0)  # fmt: skip
