"""Gymnasium environments of the paper's systems; registered when ``wind_grid_envs`` is imported."""

from .grid_env import WindGridEnv, episode_steps
from .vector import WindGridVectorEnv

ENV_IDS = {
    "WindGrid/TwoArea-v0": {"scenario": "two_area_1"},
    "WindGrid/TwoAreaWeak-v0": {"scenario": "two_area_2"},
    "WindGrid/TwoAreaWECC-v0": {"scenario": "two_area_wecc"},
    "WindGrid/Zhangdong-v0": {"scenario": "zhangdong"},
    "WindGrid/TwoAreaRandom-v0": {"scenario": "two_area_random"},
    "WindGrid/ZhangdongRandom-v0": {"scenario": "zhangdong_random"},
    "WindGrid/IEEE39Wind-v0": {"scenario": "ieee39_wind"},
    "WindGrid/IEEE39WindRandom-v0": {"scenario": "ieee39_wind_random"},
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


__all__ = ["ENV_IDS", "WindGridEnv", "WindGridVectorEnv", "register_envs"]
