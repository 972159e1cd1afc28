"""The batched environment core: the paper's observations, actions and rewards over a batch of simulations.

Used by the single env (B = 1) and the native vector env (B = N), so both compute exactly the same thing.

Signals, per unit (pu), deviations from the pre-fault steady state measured at reset:

* two-area (eqs. (8), (9)): dV_wind = farm terminal voltage (pu); dP_wind = farm active power (pu of the farm
  rating); dP12 = tie power from area 1 to area 2 (pu of one synchronous unit's rating, G1's S_n);
  d(omega)12 = G1-G3 rotor-angle difference (rad; the paper: "we choose the rotor angle difference between G1 and
  G3 to represent area oscillation").
* Zhangdong (eqs. (10), (11)): dV_B15 (pu) and dP_B15 (pu of the farm rating), the farm's 35 kV bus.

Observation: the signals at t, t-1, t-2 control steps in the paper's order, divided by the task's ``obs_scales``
(:mod:`.tasks`) and clipped to
[-OBS_LIMIT, OBS_LIMIT], float32. Reward: eq. (9) or (11) on the unscaled deviations (noise-free).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..sim import Simulation
from ..sim.engine import arena
from ..sim.studies.modal import LinearModel, linearise
from .compiled_step import EI_N_STEPS, ENV_BLOCKS, begin_step, end_step, env_step, post_step
from .tasks import task_named

OBS_LIMIT = 10.0
#: eq. (9)/(11) weights of the signal at t, t-1, t-2
LAG_WEIGHTS = (1.0, 0.5, 0.1)
ANGLE_WEIGHT = 3.0


class NonFiniteActionError(ValueError):
    """Action element ``index`` of slot ``slot`` is not finite (nothing was changed)."""

    def __init__(self, slot: int, index: int, value: float):
        self.slot, self.index, self.value = slot, index, value
        super().__init__(f"actions[{slot}, {index}] is {value}: actions must be finite")


class EnvCore:
    """A batch of B episodes of one environment family.

    :param systems: one system per batch slot (same structure).
    :param kind: the task's name, ``"two_area"`` or ``"zhangdong"`` (:mod:`.tasks`).
    """

    def __init__(self, systems, events, kind: str, t_start: float, t_end: float, control_dt: float,
                 h: float | None, dq_max_pu: float, dv_max_pu: float, delay_steps: int, noise_std: float,
                 max_topologies: int = 0, coarse_step_multiple: int | None = None,
                 event_window_s: float | None = None):  # fmt: skip
        self.task = task_named(kind)
        self.kind = self.task.name
        self.B = len(systems)
        self.sim = Simulation(list(systems), events=list(events), h=h, max_topologies=max_topologies,
                              max_events=max_topologies, coarse_step_multiple=coarse_step_multiple,
                              event_window_s=event_window_s)  # fmt: skip
        self.t_start, self.t_end, self.dt = float(t_start), float(t_end), float(control_dt)
        self._n_steps = int(round((self.t_end - self.t_start) / self.dt))
        self.dq_max, self.dv_max = float(dq_max_pu), float(dv_max_pu)
        self.delay = int(delay_steps)
        self.noise_std = float(noise_std)
        s0 = systems[0]
        self.has_statcom = bool(s0.statcom_ids)
        self.n_act = self.task.n_act(self.has_statcom)
        self._plan(s0)
        B, n_sig = self.B, self.n_sig
        #: the physical value of action +1 of each element, pu (the task's: Delta Q_ref limits, Delta V_ref limits)
        self.act_scale = np.asarray(self.task.action_scales(self.n_act, self.dq_max, self.dv_max), dtype=np.float64)
        # each action element's input port (the engine's named supplementary inputs, Simulation.input_port)
        targets = [self.sim.input_port(name, j) for name, j in self.task.action_inputs(self.n_act)]
        self._act_targets = [(arena.BLOCK_NAMES[blk], row, col) for blk, row, col in targets]  # (block, row, column)
        flat = [v for target in targets for v in target]
        # the compiled step's arrays (compiled_step.ENV_BLOCKS), packed into the env's arena and used as its views
        arrays = {
            "envf": np.array([self.t_start, self.dt, ANGLE_WEIGHT, OBS_LIMIT, *self.act_scale]),  # EF_*
            "envi": np.array([self.delay, self.n_act, self.n_steps, self.task.angle_column, *flat], np.int64),  # EI_*
            "scale": self.scale,
            # each signal's unit factor, the task's (measurement rows 0..n_sig-1 in its linear outputs' order)
            "sig_unit": np.asarray(self.task.linear_outputs(self.p12_to_unit)[2][:n_sig], dtype=np.float64),
            "lag_w": np.asarray(LAG_WEIGHTS, dtype=np.float64),
            "queue": np.zeros((B, max(self.delay, 0) + 1, self.n_act)),
            "applied": np.zeros((B, self.n_act)),
            "k": np.zeros(B, np.int64),
            "ref": np.zeros((B, self.n_meas)),
            "hist": np.zeros((B, 3, n_sig)),  # deviations at t, t-1, t-2 (noise-free)
            "hist_obs": np.zeros((B, 3, n_sig)),  # as observed (with noise)
            "last_obs": np.zeros((B, self.obs_dim)),
            "noise": np.zeros((B, n_sig)),
            "obs": np.zeros((B, self.obs_dim)),
            "reward": np.zeros(B),
            "terminated": np.zeros(B, np.int64),
            "truncated": np.zeros(B, np.int64),
            "clipped": np.zeros(B, np.int64),
        }
        self.env_arena, views = arena.pack(arrays, B, ENV_BLOCKS)
        for name, v in views.items():
            setattr(self, name, v)
        self.sim.reset(self.t_start)

    @property
    def n_steps(self) -> int:
        """Control steps per episode (the last one truncates)."""
        return self._n_steps

    @n_steps.setter
    def n_steps(self, value: int) -> None:
        self._n_steps = int(value)
        self.envi[EI_N_STEPS] = self._n_steps

    # -- measurement plan -------------------------------------------------------------------------------------
    def _plan(self, s0) -> None:
        spec = self.task.measurement_plan(s0, self.has_statcom)
        self.sig_names = self.task.sig_names
        self.n_sig = len(self.sig_names)
        self.obs_dim = 3 * self.n_sig  # each signal at t, t-1, t-2
        self.spec = np.asarray(spec, dtype=np.int64)
        self.sim.measurement_plan(spec)
        self.n_meas = int(np.max(np.asarray(spec)[:, 3])) + 1
        base = s0.case.base_mva
        self.p12_to_unit = base / _unit_mva(s0)  # system pu -> pu of one unit's rating
        self.farm_mva = self.task.farm_mva(s0)
        self.scale = np.array(self.task.obs_scales, dtype=np.float64)

    def _signals(self, m: np.ndarray) -> np.ndarray:
        """(B, n_sig) raw signals in the documented units from measurements (B, n_meas)."""
        return self.task.signals(m, self.p12_to_unit)

    # -- linearisation (the engineer's baselines) ---------------------------------------------------------------
    def linear_model(self, b: int = 0, topology: int = 0) -> LinearModel:
        """Slot ``b``'s plant linearised at its pre-fault operating point
        (:func:`wind_grid_envs.sim.studies.modal.linearise`) in the env's units: inputs the action elements
        (dimensionless, Box [-1, 1], so B's columns are scaled by ``dq_max_pu`` / ``dv_max_pu``), outputs the
        reward's signals in the reward's units (two-area: v_wind, p_wind, p12 in pu of one unit's rating, delta12
        in rad; Zhangdong: v_b15, p_b15), states the deviations of :meth:`oracle_state`. ``topology``: the network
        (0 pre-fault, k the one after the k-th switching instant of the slot's events, as
        :meth:`network_in_force` counts)."""
        system = self.sim.systems[b]
        lm = linearise(system, self.spec, events=self.sim.events[b], topology=topology)
        rows, names, scale = self.task.linear_outputs(self.p12_to_unit)
        cols, u_names = self.task.linear_inputs(system, self.n_act)
        sy, su = np.asarray(scale)[:, None], self.act_scale[None, :]
        return replace(lm, b=lm.b[:, cols] * su, c=lm.c[rows] * sy, d=lm.d[np.ix_(rows, cols)] * sy * su,
                       y0=lm.y0[rows] * sy[:, 0], input_names=u_names, output_names=names)  # fmt: skip

    def oracle_state(self, b: int = 0) -> np.ndarray:
        """Slot ``b``'s full state deviation from the pre-fault operating point over the used engine states (the
        coordinates of :meth:`linear_model`), float64."""
        system = self.sim.systems[b]
        used = np.flatnonzero(system.state_mask)
        return self.sim.x[b, used] - system.x0[used]

    def network_in_force(self, b: int = 0) -> int:
        """Slot ``b``'s network now: 0 pre-fault, k after the k-th switching instant of its events."""
        return int(self.sim.topo[b])

    # -- episode control ---------------------------------------------------------------------------------------
    def reset(self, idx) -> None:
        idx = np.atleast_1d(np.asarray(idx, dtype=np.int64))
        self.sim.reset_systems(idx)
        va = self.sim.va.copy()
        m = self.sim.measure()  # solves every slot's network; keep the others' warm starts bit for bit
        others = np.setdiff1d(np.arange(self.B), idx)
        self.sim.va[others] = va[others]
        self.ref[idx] = m[idx]
        self.k[idx] = 0
        self.hist[idx] = 0.0
        self.hist_obs[idx] = 0.0
        self.queue[idx] = 0.0
        self.applied[idx] = 0.0
        self.last_obs[idx] = 0.0

    def observation(self, idx=slice(None)) -> np.ndarray:
        """The last observation of slots ``idx``, float32 (a copy)."""
        return self.last_obs[idx].astype(np.float32)

    def step(self, actions: np.ndarray, rngs) -> tuple:
        """Advance every slot one control interval with ``actions`` (B, n_act), in one compiled call
        (:func:`.compiled_step.env_step`, eight array arguments: the actions and the env's and the engine's arenas;
        three calls with the threaded kernels of a large batch): a non-finite element raises ``ValueError`` naming
        it (nothing changes), the others are clipped to [-1, 1].

        Returns (obs, reward, terminated, truncated, meas, reasons, clipped per slot).
        """
        a = np.asarray(actions, dtype=np.float64)
        if a.shape != (self.B, self.n_act):
            raise ValueError(f"actions must have shape {(self.B, self.n_act)}, got {np.shape(actions)}")
        sim = self.sim
        self._noise(rngs)
        if not sim.parallel:
            e, s = self.env_arena, sim.arena
            bad = env_step(a, e.tab, e.fpar, e.ipar, s.tab, s.fpar, s.cpar, s.ipar)
        else:  # the threaded kernels, called from Python (see env_step)
            bad = begin_step(a, self.clipped, self.queue, self.applied, self.envf, self.envi, self.k,
                             sim.t_end_target, sim.arena.tab, sim.arena.fpar)  # fmt: skip
            if bad < 0:
                sim.advance_kernel(*sim.kernel_args())
                sim.measure_kernel(*sim.measure_args())
                end_step(sim.measurements, sim.status, self.envf, self.envi, self.k, self.ref, self.hist,
                         self.hist_obs, self.noise, self.scale, self.sig_unit, self.lag_w, self.last_obs, self.obs,
                         self.reward, self.terminated, self.truncated)  # fmt: skip
        if bad >= 0:
            b, i = divmod(int(bad), self.n_act)
            raise NonFiniteActionError(b, i, float(a[b, i]))
        terminated = self.terminated.astype(np.bool_)
        return (self.obs.astype(np.float32), self.reward.copy(), terminated, self.truncated.astype(np.bool_),
                sim.measurements.copy(), self._reasons(terminated), self.clipped.copy())  # fmt: skip

    def _noise(self, rngs) -> np.ndarray:
        """This step's measurement noise, written into the ``noise`` block (zero without noise)."""
        if self.noise_std > 0:
            self.noise[:] = np.stack([r.normal(0.0, self.noise_std, self.n_sig) for r in rngs])
        return self.noise

    def _reasons(self, terminated: np.ndarray) -> list[str]:
        """Why each terminated slot's engine stopped ("" if it did not: a non-finite measurement, or running)."""
        if not terminated.any():
            return [""] * self.B
        return [self.sim.status_text(b) if terminated[b] and self.sim.status[b] != 0 else "" for b in range(self.B)]

    def step_numpy(self, actions: np.ndarray, rngs) -> tuple:
        """:meth:`step` as numpy and separate compiled calls (the implementation before the compiled step),
        kept as its reference: tests/test_compiled_step.py checks that both agree bit for bit, ``wind-grid-bench perf``
        times one against the other."""
        actions = np.asarray(actions, dtype=np.float64)
        bad = np.argwhere(~np.isfinite(actions))
        if len(bad):
            b, i = bad[0]
            raise NonFiniteActionError(int(b), int(i), float(actions[b, i]))
        clipped = np.sum(np.abs(actions) > 1.0, axis=1)
        actions = np.clip(actions, -1.0, 1.0)
        if self.delay > 0:
            self.queue[:, :-1] = self.queue[:, 1:]
            self.queue[:, -1] = actions
            act = self.queue[:, 0].copy()
        else:
            act = actions
        self.applied[:] = act
        for i, scale in enumerate(self.act_scale):  # validated by the env: finite, clipped
            name, row, col = self._act_targets[i]
            getattr(self.sim, name)[:, row, col] = act[:, i] * scale
        self.k += 1
        self.sim.advance(self.t_start + self.k * self.dt)  # each slot to its own time (autoreset desynchronises)
        meas = self.sim.measure().copy()
        noise = self._noise(rngs)
        obs = np.empty((self.B, self.obs_dim))
        reward = np.empty(self.B)
        finite = np.empty(self.B, np.bool_)
        post_step(meas, self.ref, self.hist, self.hist_obs, noise, self.scale, self.sig_unit,
                  self.task.angle_column, self.lag_w, ANGLE_WEIGHT, OBS_LIMIT, self.last_obs, obs, reward,
                  finite)  # fmt: skip
        terminated = (self.sim.status != 0) | ~finite
        truncated = (self.k >= self.n_steps) & ~terminated
        self.last_obs[:] = obs
        return obs.astype(np.float32), reward, terminated, truncated, meas, self._reasons(terminated), clipped


def _unit_mva(system) -> float:
    """Rating (MVA) of the first synchronous unit, the per-unit base of dP12."""
    case = system.case
    mid = system.machine_ids[0]
    tb = case["genrou"] if case.has("genrou") else case["gencls"]
    return float(tb["sn_mva"][tb.index_of(mid)])


def reward_from_info(kind: str, history: list[dict]) -> float:
    """Eq. (9) or (11) recomputed from the physical signals in ``info`` of the last three steps (newest last)
    and the pre-fault reference ``info["ref"]`` — an independent check of the env's reward."""
    w = LAG_WEIGHTS
    cur = history[-1]
    ref = cur["ref"]
    lags = [history[-1 - i] if len(history) > i else None for i in range(3)]
    total = 0.0
    task = task_named(kind)
    for n in task.reward_keys:
        for i, info in enumerate(lags):
            if info is not None:
                total -= w[i] * (info[n] - ref[n]) ** 2
    if task.angle_column >= 0:
        total -= ANGLE_WEIGHT * (cur[task.angle_key] - ref[task.angle_key]) ** 2
    return total


__all__ = ["EnvCore", "NonFiniteActionError", "OBS_LIMIT", "reward_from_info"]
