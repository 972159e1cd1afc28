"""One task object per env family: the envs ask it instead of branching on the family."""

import gymnasium as gym
import numpy as np
import pytest

import wind_grid_envs  # noqa: F401
from wind_grid_envs.envs.core import reward_from_info
from wind_grid_envs.envs.tasks import TASKS, TwoAreaTask, ZhangdongTask, task_named


@pytest.mark.parametrize(
    "env_id, task, n_act",
    [("WindGrid/TwoArea-v0", TwoAreaTask, 2), ("WindGrid/TwoAreaWeak-v0", TwoAreaTask, 2),
     ("WindGrid/Zhangdong-v0", ZhangdongTask, 1)],
)  # fmt: skip
def test_each_env_poses_its_papers_task_with_its_signals_actions_and_info(env_id, task, n_act):
    env = gym.make(env_id)
    core = env.unwrapped.core
    assert core.task is task and env.unwrapped.kind == task.name
    assert env.action_space.shape == (n_act,)
    assert env.observation_space.shape == (3 * len(task.sig_names),)
    env.reset(seed=0)
    history = []
    for _ in range(3):
        _, r, _, _, info = env.step(np.zeros(n_act, np.float32))
        history.append(info)
        # the reward the env returns is eq. (9)/(11) recomputed from the task's info keys
        assert r == pytest.approx(reward_from_info(task.name, history), rel=1e-9, abs=1e-15)
    for key in (*task.reward_keys, *task.trace_keys):
        assert key in info
    venv = gym.make_vec(env_id, num_envs=2, vectorization_mode="vector_entry_point")
    venv.reset(seed=0)
    _, _, _, _, infos = venv.step(np.zeros((2, n_act), np.float32))
    assert set(task.infos(venv.unwrapped.core, np.zeros((2, 8)), 100.0)) <= set(infos)


def test_an_unknown_task_is_refused_by_name():
    with pytest.raises(ValueError, match="unknown task kind 'three_area'"):
        task_named("three_area")
    assert sorted(TASKS) == ["ieee39_wind", "one_farm", "two_area", "two_area_wecc", "zhangdong"]
