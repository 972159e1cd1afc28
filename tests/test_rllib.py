"""RLlib PPO on the native vector env (agents/train_rllib.py) and the ``rllib-ppo`` agent of ``wind-grid-bench
compare``, smoke-trained on a local Ray instance.

These tests need the ``rllib`` extra (``pip install -e ".[rllib]"``), which ``dev`` does not pull in (ray[rllib] pins
gymnasium 1.2.2 and brings pandas, pyarrow, dm_tree): without RLlib the module is skipped, with it nothing here
skips. Run them with ``OMP_NUM_THREADS=1 python -m pytest tests/test_rllib.py`` in an environment with the extra.
A missing RLlib is reported with the extra's name (tests/test_packaging.py, which runs everywhere).
"""

from __future__ import annotations

import csv
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

import gymnasium as gym
import numpy as np
import pytest

pytest.importorskip("ray.rllib")  # skips only when ray[rllib] (with its own dependencies) is not installed

import ray  # noqa: E402

import wind_grid_envs  # noqa: E402, F401
from agents.train_rllib import RLlibPolicy, make_env, train  # noqa: E402
from benchmarks.cli import main as bench_main  # noqa: E402
from benchmarks.episodes import PolicyController, post_fault_metrics, run_episode  # noqa: E402
from wind_grid_envs.envs.vector import WindGridVectorEnv  # noqa: E402

BUDGET = 256  # one train batch of 16 vector steps of the 16 sub-envs


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    """One smoke training on a local Ray (one env runner actor), then Ray is shut down."""
    out = tmp_path_factory.mktemp("rllib_ppo")
    try:
        res = train("WindGrid/TwoAreaRandom-v1", out, timesteps=BUDGET, seed=0, stdout_log=False, curve_points=2,
                    ray_address="local", num_env_runners=1)  # fmt: skip
    finally:
        ray.shutdown()
    return out, res


def test_the_env_creator_gives_rllib_the_native_vector_env():
    venv = make_env({"env_id": "WindGrid/TwoAreaRandom-v1", "num_envs": 3})
    assert isinstance(venv.unwrapped, WindGridVectorEnv) and venv.num_envs == 3
    assert venv.metadata["autoreset_mode"] == gym.vector.AutoresetMode.NEXT_STEP  # what RLlib's env runner expects
    assert make_env({"env_id": "WindGrid/TwoArea-v1"}).spec.id == "WindGrid/TwoArea-v1"


def test_smoke_training_writes_the_record_checkpoint_and_learning_curve(trained):
    out, res = trained
    assert json.loads((out / "evaluation.json").read_text()) == res
    assert res["algo"] == "rllib-ppo" and res["eval_env"] == "WindGrid/TwoArea-v1"
    assert res["vector_env"] == ["WindGridVectorEnv"]  # the env runner sampled the native vector env
    assert res["timesteps_requested"] == BUDGET and res["timesteps"] >= BUDGET and res["iterations"] == 1
    with open(out / "progress.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert int(rows[-1]["timesteps"]) == res["timesteps"]  # the steps actually trained, as RLlib counted them
    assert res["wall_s"] > 0 and res["env_steps_per_s"] == pytest.approx(res["timesteps"] / res["wall_s"])
    curve = np.genfromtxt(out / "learning_curve.csv", delimiter=",", names=True)
    assert curve["timesteps"][0] == 0 and curve["timesteps"][-1] == res["timesteps"]
    assert np.all(np.isfinite(curve["post_fault_cost"])) and curve["post_fault_cost"][-1] == pytest.approx(
        res["post_fault_cost_trained"], rel=1e-9
    )
    assert curve["post_fault_cost"][0] != curve["post_fault_cost"][-1]  # the gradient updates changed the policy
    assert (out / "checkpoint" / "rllib_checkpoint.json").is_file()


def test_the_checkpointed_policy_evaluates_deterministically_through_the_gymnasium_api(trained):
    out, res = trained
    policy = RLlibPolicy.load(out / "checkpoint")  # no Ray needed to load and run the module
    env = gym.make("WindGrid/TwoArea-v1")
    policy.check_env(env)
    recs = [run_episode(env, PolicyController(policy), {"seed": 0}) for _ in range(2)]
    costs = [post_fault_metrics(env.unwrapped.kind, r)["cost"] for r in recs]
    assert costs[0] == costs[1]  # deterministic
    assert costs[0] == pytest.approx(res["post_fault_cost_trained"], rel=1e-9)  # the record's evaluation
    assert np.abs(recs[0]["signals"]["dq_ref_pu"]).max() > 0  # it acts (not the PI baseline's zero action)
    obs, _ = env.reset(seed=0)
    a = policy.predict(obs, deterministic=True)[0]
    assert a.shape == env.action_space.shape and a.dtype == np.float32 and env.action_space.contains(a)


def test_the_policy_refuses_an_env_with_other_spaces_naming_them(trained):
    out, _ = trained
    with pytest.raises(ValueError, match=r"observation space Box.*\(9,\).*the env has Box.*\(6,\)"):
        RLlibPolicy.load(out / "checkpoint").check_env(gym.make("WindGrid/Zhangdong-v0"))


def test_evaluate_runs_an_rllib_checkpoint_and_refuses_it_on_other_spaces(trained, tmp_path, capsys):
    out, res = trained
    assert bench_main(["evaluate", str(out / "checkpoint"), "--json", str(tmp_path / "m.json")]) == 0
    assert capsys.readouterr().out.startswith("rllib-ppo (")
    metrics = json.loads((tmp_path / "m.json").read_text())["metrics"]
    assert metrics["cost"] == pytest.approx(res["post_fault_cost_trained"], rel=1e-9)
    assert bench_main(["evaluate", str(out / "checkpoint"), "--scenario", "zhangdong"]) == 2
    err = capsys.readouterr().err
    assert "error: the policy was trained on observation space" in err and "the env has" in err


def test_compare_trains_rllib_ppo_on_a_local_ray_and_evaluates_it_end_to_end(tmp_path, capsys):
    out = tmp_path / "bench"
    argv = ["compare", "--agents", "rllib-ppo,pi", "--ray-address", "local", "--scenarios", "two-area-1",
            "--seeds", "1", "--sb3-timesteps", str(BUDGET), "--out", str(out)]  # fmt: skip
    try:
        assert bench_main(argv) == 0
        assert "2 jobs run, 0 skipped (done before), 1 SB3/RLlib models trained" in capsys.readouterr().out
        model = out / "models" / f"rllib-ppo__TwoAreaRandom-v1__s0__n{BUDGET}"
        ev = json.loads((model / "evaluation.json").read_text())
        assert ev["ray_address"] == "local" and ev["timesteps"] >= BUDGET
        result = json.loads((out / "results" / "rllib-ppo__two-area-1__s0.json").read_text())
        # the job evaluated the checkpoint through the Gymnasium API: the training record's cost, to rounding
        assert result["metrics"]["cost"] == pytest.approx(ev["post_fault_cost_trained"], rel=1e-9)
        assert (out / "traces" / "rllib-ppo__two-area-1__s0.npz").is_file()
        report = (out / "report.md").read_text()
        assert f"| rllib-ppo | RLlib PPO on the random train split | {ev['timesteps']} |" in report
        assert (out / "figures" / "learning_curves.png").is_file()
        assert bench_main(argv) == 0  # a re-run reuses the model and the results
        assert "0 jobs run, 2 skipped (done before), 0 SB3/RLlib models trained" in capsys.readouterr().out
    finally:
        ray.shutdown()


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def test_compare_trains_rllib_ppo_on_a_running_ray_cluster_given_as_host_port(tmp_path):
    """A head node started apart (``ray start --head`` on this machine's loopback, as on a cluster's head), joined
    by ``--ray-address HOST:PORT``: the env-runner actor is the cluster's, the driver is this process."""
    port = _free_port()
    # its own temp dir: the head writes its address there, not into /tmp/ray/ray_current_cluster, which every
    # address-less ray.init on this machine would join (a short path: Ray's unix sockets live in it)
    temp_dir = tempfile.mkdtemp(prefix="ray_", dir="/tmp")
    head = subprocess.Popen([sys.executable, "-m", "ray.scripts.scripts", "start", "--head", "--block",
                             "--node-ip-address", "127.0.0.1", "--port", str(port), "--num-cpus", "2",
                             "--temp-dir", temp_dir, "--include-dashboard=false", "--disable-usage-stats"],
                            env={**os.environ, "OMP_NUM_THREADS": "1"}, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)  # fmt: skip
    out = tmp_path / "bench"
    try:
        deadline = time.monotonic() + 120
        while True:  # until the head's GCS answers
            try:
                socket.create_connection(("127.0.0.1", port), timeout=1).close()
                break
            except OSError:
                assert head.poll() is None and time.monotonic() < deadline, "ray start --head did not come up"
                time.sleep(1)
        address = f"127.0.0.1:{port}"
        argv = ["compare", "--agents", "rllib-ppo", "--ray-address", address, "--scenarios", "two-area-1",
                "--seeds", "1", "--sb3-timesteps", str(BUDGET), "--out", str(out)]  # fmt: skip
        assert bench_main(argv) == 0
        # the driver joined that cluster (its GCS port; Ray names the node by its own interface address)
        assert ray.get_runtime_context().gcs_address.rsplit(":", 1)[1] == str(port)
        model = out / "models" / f"rllib-ppo__TwoAreaRandom-v1__s0__n{BUDGET}"
        ev = json.loads((model / "evaluation.json").read_text())
        assert ev["ray_address"] == address and ev["vector_env"] == ["WindGridVectorEnv"]
        assert (out / "results" / "rllib-ppo__two-area-1__s0.json").is_file()
    finally:
        ray.shutdown()
        head.send_signal(signal.SIGTERM)  # ray start --block stops the processes it started
        head.wait(timeout=60)
        shutil.rmtree(temp_dir, ignore_errors=True)
