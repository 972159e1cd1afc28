"""Direct HDP (Si & Wang 2001): action net and critic, the critic driven by the external reinforcement r(t)."""

from __future__ import annotations

from .adp_base import ADPAgent


class HDP(ADPAgent):
    """Online direct-HDP controller (Si & Wang 2001, "On-line learning control by association and
    reinforcement", IEEE Trans. Neural Netw. 12(2), 264-276; the paper's [21]): :class:`~agents.grhdp.GrHDP`
    without the reference net.

    The critic (x, u) -> J has the error e_c = alpha J(t) - [J(t-1) - r(t)], E_c = e_c^2 / 2 (Si & Wang eq. (2))
    and the gradient alpha e_c dJ/dw_c; the action net e_a = J(t) - U_c through dJ/du (Si & Wang eqs. (7)-(8)).
    Per step the critic is trained, then the action net, each until E <= its threshold or its internal-cycle cap.
    Networks, terminal step, per-trial schedule, trials and the initial weights' distribution follow the same
    conventions as :class:`~agents.grhdp.GrHDP` (see there); the measured range is 1.0 here (1.5 for GrHDP).
    The reference arguments (``lr_reference``, ``n_reference_iters``, ``tol_reference``) are accepted and unused.

    Defaults are Si & Wang's cart-pole settings: lc(0) = la(0) = 0.3 decreasing by 0.05 every 5 steps to
    lc(f) = la(f) = 0.005, Nc = 50, Na = 100, Tc = 0.05, Ta = 0.005, alpha = 0.95, 6 hidden neurons. The
    power-system settings (:data:`agents.settings.POWER_SYSTEM`) are the same for HDP and GrHDP.
    """

    algorithm = "hdp"
    uses_reference = False
    PUBLISHED = dict(n_hidden=6, alpha=0.95, lr_action=0.3, lr_critic=0.3, lr_reference=0.3, lr_final=0.005,
                     lr_decay=0.05, lr_decay_every=5, n_action_iters=100, n_critic_iters=50, n_reference_iters=0,
                     tol_action=0.005, tol_critic=0.05, tol_reference=0.05, init_range=1.0, reward_scale=1.0,
                     obs_scale=1.0)  # fmt: skip
