"""The online ADP agents' settings for the paper's power systems, and how each differs from the published defaults.

:class:`~agents.grhdp.GrHDP` and :class:`~agents.hdp.HDP` default to the settings their papers publish for the
cart-pole (He, Ni & Fu 2012 Table 1; Si & Wang 2001), where ``benchmarks/studies/adp_cartpole.py`` validates them. The
paper applies them to power systems with other settings; :data:`POWER_SYSTEM` collects ours, the same for every
scenario and for both agents (HDP ignores the reference entries), each entry with its reason. Everything not
listed keeps the published value: learning rates 0.3 lowered by 0.05 every 5 steps from the trial's first step,
thresholds Ta/Tc/Tr = 0.005/0.05/0.05 on E = e^2 / 2, alpha = 0.95, 6 hidden units, reward and observations as
the env gives them (reward_scale = obs_scale = 1: larger rewards make the critic diverge, see the ablation).

Use: ``GrHDP(env, seed=0, **POWER_SYSTEM)``; the benchmark (``wind-grid-bench compare``) does.
"""

from __future__ import annotations

#: (value, reason) of every setting that differs from the agents' published cart-pole defaults
POWER_SYSTEM_REASONS: dict[str, tuple[object, str]] = {
    "n_reference_iters": (100, "the paper's power-system caps, Sec. VI: Nr = 100 (He 2012 cart-pole: 50)"),
    "n_action_iters": (150, "the paper's power-system caps, Sec. VI: Na = 150 (He 2012 cart-pole: 100)"),
    "n_critic_iters": (120, "the paper's power-system caps, Sec. VI: Nc = 120 (He 2012 cart-pole: 80)"),
    "lr_final": (
        0.001,
        "He 2012 Table 1 for both agents (Si & Wang's HDP floor is 0.005): one setting for both; "
        "0.005 measured the same (docs/results/adp_ablation.md)",
    ),
    "init_range": (
        1.0,
        "measured on the three scenarios (docs/results/adp_ablation.md): 0.1-0.5 leaves the nets "
        "nearly inert (their outputs and dJ/ds too small to learn from), 1.5 locks more Zhangdong "
        "seeds; the cart-pole's GrHDP default is 1.5, HDP's 1.0",
    ),
    "cooperative": (
        True,
        "the paper's cooperative learning strategy (Sec. III-B, workflow step 4: the reference net's "
        "and the critic's steps 'performed alternately until the stop criterion is satisfied'; one "
        "update of each per cycle): also fewer Zhangdong lock-ups than the sequential order "
        "(ablation); the cart-pole measures both the same and defaults to He 2012's sequential order",
    ),
}

POWER_SYSTEM: dict[str, object] = {k: v for k, (v, _) in POWER_SYSTEM_REASONS.items()}

__all__ = ["POWER_SYSTEM", "POWER_SYSTEM_REASONS"]
