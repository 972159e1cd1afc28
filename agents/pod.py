"""POD: a conventional power-oscillation damper as an agent (washout, two lead-lags, output limit), tuned by the
residue method on the env's linearised plant (settings in ``agents/pod_settings.toml``, made by
``benchmarks/studies/tune_pod.py``).

Each channel is the lead-lag stabiliser of Kundur (1994) section 12.5 / Example 12.6,
H(s) = K sTw/(1 + sTw) (1 + sT1)/(1 + sT2) (1 + sT3)/(1 + sT4), from one measured deviation (the observation's
signal at t) onto one supplementary input (the farm's Delta Q_ref or the STATCOM's Delta V_ref), its output
clipped to +-limit; channels onto the same input add. It runs in discrete time at the env's control interval,
each channel discretised by Tustin's method (Franklin, Powell & Workman 1998, section 6.3.1), and sees the
observation only (the layout of the WindGridEnv docstring, Observation space).
"""

from __future__ import annotations

import json
import tomllib
from dataclasses import asdict
from pathlib import Path

import numpy as np
from gymnasium import spaces

from .atomic_write import write_atomic
from .linear_control import PODParams, tustin

SETTINGS_PATH = Path(__file__).with_name("pod_settings.toml")


def _task(kind: str):
    from wind_grid_envs.envs.tasks import task_named

    return task_named(kind)


def observation_layout(kind: str) -> dict[str, tuple[int, float]]:
    """The observation layout of an env of ``kind``: signal -> (index of its value at t, scale), the task's
    published spec (``env.unwrapped.task.observation_layout()``)."""
    return _task(kind).observation_layout()


def output_index(kind: str, out: str) -> int:
    """The action index of POD output ``out`` in an env of ``kind``: its place in the task's ``action_names``."""
    names = _task(kind).action_names
    if out not in names:
        raise ValueError(f"POD output {out!r} does not exist in a {kind} env: {sorted(names)}")
    return names.index(out)


FORMAT = "wind_grid_envs.pod"


def load_settings(path: str | Path = SETTINGS_PATH) -> dict:
    """The POD settings file: one table per case (the env's ``scenario.case``) with its channels."""
    with open(path, "rb") as fh:
        return tomllib.load(fh)


def channel_from_settings(ch: dict) -> tuple[str, str, PODParams]:
    """(input signal, output, PODParams in physical units) of one ``[[<case>.channel]]`` entry."""
    for key in ("input", "output", "gain", "tw_s", "t1_s", "t2_s", "t3_s", "t4_s", "limit_pu"):
        if key not in ch:
            raise ValueError(f"POD channel {ch.get('input', '?')} -> {ch.get('output', '?')}: missing {key!r}")
    from wind_grid_envs.envs.tasks import TASKS

    outputs = {name for task in TASKS.values() for name in task.action_names}  # every env's action elements
    if ch["output"] not in outputs:
        raise ValueError(f"POD channel output must be one of {sorted(outputs)}, got {ch['output']!r}")
    p = PODParams.check(gain=ch["gain"], tw_s=ch["tw_s"], t1_s=ch["t1_s"], t2_s=ch["t2_s"], t3_s=ch["t3_s"],
                        t4_s=ch["t4_s"], limit=ch["limit_pu"])  # fmt: skip
    return str(ch["input"]), str(ch["output"]), p


def action_unit_channels(case: str, model, action_limits_pu, settings_path=SETTINGS_PATH) -> list[tuple]:
    """The settings' channels of ``case`` in the env's action units, as :mod:`agents.linear_control`'s closed-loop
    functions take them: (PODParams with gain and limit divided by the output's action limit, action index, index
    of the input in the outputs of ``model``, the env's linear model (``env.unwrapped.linear_model()``, a
    :class:`~wind_grid_envs.sim.studies.modal.LinearModel`, whose inputs are the action's elements), input scale
    1)."""
    out = []
    for ch in load_settings(settings_path)[case]["channel"]:
        inp, o, p = channel_from_settings(ch)
        if o not in model.input_names:
            raise ValueError(f"POD output {o!r} is not an input of the model: {list(model.input_names)}")
        j = list(model.input_names).index(o)
        lim = action_limits_pu[j]
        pa = PODParams(p.gain / lim, p.tw_s, p.t1_s, p.t2_s, p.t3_s, p.t4_s, p.limit / lim)
        out.append((pa, j, list(model.output_names).index(inp), 1.0))
    return out


class POD:
    """Power-oscillation damper with the agents' interface (``reset_trial``, ``step``, ``predict``, ``learn``,
    ``save``, ``load``).

    :param env: a WindGrid env (or a wrapper of one): its ``kind``, ``scenario.case``, ``control_dt`` and
        ``action_limits_pu`` (documented attributes of ``env.unwrapped``) fix the observation layout, the settings
        and the scaling. Without an env pass every keyword below.
    :param scenario: the settings table to use (a case name, e.g. ``"two_area_wind_s1"``); default: the env's.
    :param channels: ``[(input signal, output, PODParams in physical units), ...]`` instead of the settings file.
    :param settings_path: the settings file (default ``agents/pod_settings.toml``).
    :param kind, control_dt, action_limits_pu, action_space: what the env would give.

    Units: a channel's gain is in pu of its output (Delta Q_ref: pu of the farm rating; Delta V_ref: pu) per pu
    of its input (the observation's signal in the units of the env docstring), its limit in pu of its output;
    the agent divides by ``action_limits_pu`` to act on the Box [-1, 1] action.
    """

    algorithm = "pod"

    def __init__(self, env=None, *, scenario: str | None = None, channels=None, settings_path=SETTINGS_PATH,
                 kind: str | None = None, control_dt: float | None = None, action_limits_pu=None,
                 action_space: spaces.Space | None = None):  # fmt: skip
        u = getattr(env, "unwrapped", env)
        self.kind = kind if kind is not None else getattr(u, "kind", None)
        self.dt = float(control_dt if control_dt is not None else getattr(u, "control_dt", np.nan))
        limits = action_limits_pu if action_limits_pu is not None else getattr(u, "action_limits_pu", None)
        sp = action_space if action_space is not None else getattr(env, "action_space", None)
        from wind_grid_envs.envs.tasks import TASKS

        if self.kind not in TASKS:
            raise ValueError(f"POD needs a WindGrid env (kind in {sorted(TASKS)}), got kind {self.kind!r}")
        layout = observation_layout(self.kind)
        if not (np.isfinite(self.dt) and self.dt > 0) or limits is None or not isinstance(sp, spaces.Box):
            raise ValueError("POD needs an env (or control_dt, action_limits_pu and a Box action_space)")
        self.action_space = sp
        self.action_limits = np.asarray(limits, dtype=float)
        if channels is None:
            key = scenario if scenario is not None else getattr(getattr(u, "scenario", None), "case", None)
            table = load_settings(settings_path)
            if key not in table:
                raise ValueError(f"no POD settings for {key!r} in {settings_path}; tables: {', '.join(table)}")
            channels = [channel_from_settings(ch) for ch in table[key]["channel"]]
            self.scenario = key
        else:
            self.scenario = scenario
        self.channels = [(str(i), str(o), p) for i, o, p in channels]
        self._plan = []
        for inp, out, p in self.channels:
            if inp not in layout:
                raise ValueError(f"POD input {inp!r} is not observed in a {self.kind} env: {sorted(layout)}")
            j = output_index(self.kind, out)
            if j >= self.action_limits.shape[0]:
                raise ValueError(f"POD output {out!r}: this env has {self.action_limits.shape[0]} action element(s)")
            obs_i, obs_scale = layout[inp]
            ad, bd, cd, dd = tustin(*p.state_space(), self.dt)
            self._plan.append((obs_i, obs_scale, j, ad, bd[:, 0], cd[0], float(dd[0, 0]), p.limit))
        self.reset_trial()

    def reset_trial(self) -> None:
        """Zero every filter state (the plant starts from its steady state)."""
        self._x = [np.zeros(ad.shape[0]) for _, _, _, ad, *_ in self._plan]

    def step(self, obs, reward: float = 0.0, terminated: bool = False) -> np.ndarray:
        """The action for observation ``obs`` (the filters advance one control interval); ``reward`` and
        ``terminated`` are not used (a fixed controller)."""
        obs = np.asarray(obs, dtype=float).reshape(-1)
        phys = np.zeros(self.action_limits.shape[0])
        for q, (obs_i, scale, j, ad, bd, cd, dd, limit) in enumerate(self._plan):
            y = obs[obs_i] * scale  # pu
            x = self._x[q]
            u = float(cd @ x) + dd * y
            self._x[q] = ad @ x + bd * y
            phys[j] += min(max(u, -limit), limit)
        a = np.clip(phys / self.action_limits, -1.0, 1.0)
        return np.clip(a.astype(self.action_space.dtype), self.action_space.low, self.action_space.high)

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        """SB3-style ``(action, None)``; the damper is dynamic, so this advances its filters like :meth:`step`
        (``episode_start`` true resets them first)."""
        if episode_start is not None and bool(np.any(episode_start)):
            self.reset_trial()
        return self.step(observation), None

    def learn(self, total_timesteps: int, callback=None, progress_bar: bool = False):
        return self

    def save(self, path) -> None:
        meta = {"format": FORMAT, "version": 1, "kind": self.kind, "scenario": self.scenario,
                "control_dt": self.dt, "action_limits_pu": self.action_limits.tolist(),
                "channels": [{"input": i, "output": o, **asdict(p)} for i, o, p in self.channels]}  # fmt: skip
        write_atomic(path, json.dumps(meta, indent=1).encode())

    @classmethod
    def load(cls, path, env=None) -> POD:
        meta = json.loads(Path(path).read_text())
        if meta.get("format") != FORMAT or meta.get("version") != 1:
            raise ValueError(f"{path} is not a version-1 POD checkpoint")
        chans = [(c["input"], c["output"], PODParams.check(**{k: c[k] for k in ("gain", "tw_s", "t1_s", "t2_s",
                  "t3_s", "t4_s", "limit")})) for c in meta["channels"]]  # fmt: skip
        if env is not None:
            return cls(env, scenario=meta["scenario"], channels=chans)
        lim = meta["action_limits_pu"]
        return cls(None, scenario=meta["scenario"], channels=chans, kind=meta["kind"], control_dt=meta["control_dt"],
                   action_limits_pu=lim, action_space=spaces.Box(-1, 1, (len(lim),), np.float32))  # fmt: skip
