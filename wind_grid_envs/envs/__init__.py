"""Gymnasium environments of the paper's systems; registered when ``wind_grid_envs`` is imported.

Versions (Gymnasium's convention: an env whose dynamics change gets a new version, the old one stays):

* ``-v1`` (the DFIG two-area and Zhangdong ids): the simulator's step schedule (their cases' default), steps of
  ``h`` within 0.1 s after every fault, clearing or switching and 2 ``h`` elsewhere (:data:`STEP_SCHEDULE`), measured by
  ``benchmarks/studies/step_schedule.py`` on these three cases: halving every step changes no recorded signal by more
  than 0.31 % of its range, also under random supplementary inputs (tests/test_step_schedule.py);
* ``-v0``: uniform steps of ``h``, as first published, kept so that published ``-v0`` results reproduce. The WECC
  and IEEE 39-bus ids are ``-v0`` only: the schedule has not been measured on their plants.
"""

from .grid_env import WindGridEnv, episode_steps
from .vector import WindGridVectorEnv

#: the step schedule of the ``-v1`` ids (``Simulation(coarse_step_multiple=..., event_window_s=...)``)
STEP_SCHEDULE = {"coarse_step_multiple": 2, "event_window_s": 0.1}
#: the ``-v0`` ids' uniform step
UNIFORM_STEP = {"coarse_step_multiple": 1, "event_window_s": 0.0}
#: env name -> scenario, for the ids with a ``-v1`` (the step schedule) beside their ``-v0``
SCHEDULED = {"TwoArea": "two_area_1", "TwoAreaWeak": "two_area_2", "Zhangdong": "zhangdong",
             "TwoAreaRandom": "two_area_random", "ZhangdongRandom": "zhangdong_random"}  # fmt: skip
#: env name -> scenario, for the ids that exist as ``-v0`` only
UNSCHEDULED = {"TwoAreaWECC": "two_area_wecc", "IEEE39Wind": "ieee39_wind", "IEEE39WindRandom": "ieee39_wind_random"}

ENV_IDS = {
    **{f"WindGrid/{name}-v1": {"scenario": s, **STEP_SCHEDULE} for name, s in SCHEDULED.items()},
    **{f"WindGrid/{name}-v0": {"scenario": s, **UNIFORM_STEP} for name, s in SCHEDULED.items()},
    **{f"WindGrid/{name}-v0": {"scenario": s} for name, s in UNSCHEDULED.items()},
}


def register_envs() -> None:
    """Register every ID with Gymnasium (idempotent)."""
    import gymnasium as gym

    for env_id, kwargs in ENV_IDS.items():
        if env_id in gym.registry:
            continue
        gym.register(
            id=env_id,
            entry_point="wind_grid_envs.envs.grid_env:WindGridEnv",
            vector_entry_point="wind_grid_envs.envs.vector:WindGridVectorEnv",
            kwargs=dict(kwargs),
            max_episode_steps=episode_steps(kwargs["scenario"]),  # the env's own end at the default control_dt
        )


__all__ = ["ENV_IDS", "STEP_SCHEDULE", "UNIFORM_STEP", "WindGridEnv", "WindGridVectorEnv", "register_envs"]
