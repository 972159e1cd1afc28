"""Single-agent environments of the paper's systems (Gymnasium)."""

from __future__ import annotations

import dataclasses

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numpy.typing import ArrayLike

from ..sim.network.events import LineTrip
from ..sim.studies.modal import LinearModel, network_count
from .core import OBS_LIMIT, EnvCore, NonFiniteActionError
from .scenarios import IEEE39_WIND_RANDOM, PAPER_SCENARIOS, TWO_AREA_RANDOM, ZHANGDONG_RANDOM, Distribution, Scenario
from .tasks import task_of

#: episode window around the fault, s: (before the fault, after it)
WINDOW = {"paper": (0.5, 10.0), "random": (0.5, 8.0)}
#: the default control interval, s
DEFAULT_CONTROL_DT = 0.02
#: the keys ``reset(options=...)`` understands
RESET_OPTIONS = ("scenario_index",)
#: the random envs' scenario distributions
DISTRIBUTIONS = {"two_area_random": TWO_AREA_RANDOM, "zhangdong_random": ZHANGDONG_RANDOM,
                 "ieee39_wind_random": IEEE39_WIND_RANDOM}  # fmt: skip
RANDOM_SCENARIOS = tuple(DISTRIBUTIONS)
#: the IEEE 39-bus case's variant with the optional STATCOM (``statcom=True``)
STATCOM_VARIANT = "wind_statcom"


def episode_steps(scenario: str, control_dt: float = DEFAULT_CONTROL_DT) -> int:
    """Control steps of a full episode of ``scenario`` (the registered ``max_episode_steps`` at the default
    control interval: 525 for the paper's scenarios, 425 for the random ones)."""
    before, after = WINDOW["random" if scenario in RANDOM_SCENARIOS else "paper"]
    return int(round((before + after) / control_dt))


def check_reset_options(options: dict | None) -> dict:
    """``options`` of ``reset`` as a dict, refusing keys other than ``RESET_OPTIONS`` by name."""
    if options is None:
        return {}
    if not isinstance(options, dict):
        raise TypeError(f"options must be a dict or None, got {type(options).__name__}")
    unknown = sorted(set(options) - set(RESET_OPTIONS), key=str)
    if unknown:
        raise ValueError(f"unknown reset option(s) {', '.join(map(repr, unknown))}; known: {', '.join(RESET_OPTIONS)}")
    return options


def info_from_measurements(core: EnvCore, m: np.ndarray, ref: np.ndarray, t: float) -> dict:
    """Physical signals of one slot (measurement row ``m``, pre-fault reference ``ref``) for ``info``."""
    base = core.sim.systems[0].case.base_mva
    # Python floats: cheaper arithmetic than numpy scalars, and plain floats in info
    return core.task.info(core, m.tolist(), ref.tolist(), t, base)


class WindGridEnv(gym.Env):
    """Supplementary control of a DFIG wind farm (and a STATCOM) during and after a grid fault.

    ## Description
    The plant is the compiled phasor-domain simulator of ``wind_grid_envs.sim`` running one of the systems of
    Tang, He, Wen and Liu, "Power System Stability Control for a Wind Farm Based on Adaptive Dynamic Programming":
    Kundur's two-area system with G4 replaced by a DFIG farm and a STATCOM (Scenarios I and II), or the Zhangdong
    wind-farm system (Sec. V); or the IEEE 39-bus system with three DFIG farms (``IEEE39Wind-v0``: a wide-area
    version of the task, one action per farm). Every control interval the agent adds a supplementary signal to the
    farm's reactive-power reference (and the STATCOM's voltage reference) on top of their PI loops (paper Fig. 6).
    The fault is applied half a second after the start.

    ## Action space
    ``Box(-1, 1, (n,), float32)``, scaled inside the env:

    | index | meaning | physical range |
    |---|---|---|
    | 0 | Delta Q_ref of the farm (added to Qs0 = 0) | +-``dq_max_pu`` (default 0.1) pu of the farm rating |
    | 1 | Delta V_ref of the STATCOM (added to Vs0 = 1), two-area envs only | +-``dv_max_pu`` (default 0.02) pu |
    | 0, 1, 2 | IEEE 39-bus: Delta Q_ref of farm 1, 2, 3 | +-``dq_max_pu`` pu of each farm's rating |
    | 3 | IEEE 39-bus with ``statcom=True``: Delta V_ref of the STATCOM at bus 16 (added to its Vs0 = 1.047328, the
      bus's power-flow voltage) | +-``dv_max_pu`` pu |

    The defaults bound the supplementary signals as a stabiliser's output is bounded (PSS output limits are
    typically 0.05-0.1 pu): a supplementary controller trims the PI set-points, it does not replace them. The
    model itself accepts up to about 0.5 pu Delta Q_ref at 11 m/s before the rotor-current limit curtails active
    power (reactive priority); larger ``dq_max_pu`` values are allowed.

    A non-finite action raises ``ValueError``; a finite out-of-range action is clipped and counted in
    ``info["clipped"]``.

    ## Observation space
    Eq. (8) (two-area, 9 values) or eq. (10) (Zhangdong, 6 values): each signal's deviation from its pre-fault
    steady state at t, t-1, t-2, divided by a scale and clipped to [-10, 10], float32.

    | index | two-area signal (scale) | Zhangdong signal (scale) |
    |---|---|---|
    | 0-2 | dV_wind, farm terminal voltage, pu (0.2) | dV_B15, pu (0.2) |
    | 3-5 | dP_wind, farm power, pu of the farm rating (0.5) | dP_B15, pu of the farm rating (0.5) |
    | 6-8 | dP12, tie power area 1 -> 2, pu of one unit's rating (0.5) | - |

    IEEE 39-bus (24 values, the same scaling): farm 1's dV (0-2, 0.2) and dP (3-5, 0.5), farm 2's (6-11), farm
    3's (12-17), the tie power area 1 -> 2 (18-20) and G10's export (21-23), both in pu of G1's 1040 MVA (0.5).

    ## Rewards
    Eq. (9): r = -sum_{i=0,1,2} w_i (dV_wind(t-i)^2 + dP_wind(t-i)^2 + dP12(t-i)^2) - 3 d_delta12(t)^2 with
    w = (1, 0.5, 0.1) and d_delta12 the G1-G3 rotor-angle deviation in rad; eq. (11) for Zhangdong with dV_B15,
    dP_B15; on the 39-bus system the same form on its eight signals with the G5 - G10 angle. Deviations in the
    units of the table above (not scaled), without measurement noise.

    Signals are sampled at the end of each control interval; at an event instant (fault on or off) they show
    the network after the event, the state the next interval starts from.

    ## Info
    Physical signals of the end of the control interval (of the start at ``reset``), noise-free:

    | key | meaning | unit |
    |---|---|---|
    | ``t`` | simulation time | s |
    | ``v_wind_pu`` | farm terminal voltage (two-area) | pu |
    | ``p_wind_pu``, ``p_wind_mw`` | farm active power (two-area) | pu of the farm rating, MW |
    | ``q_wind_mvar`` | farm reactive power (two-area) | Mvar |
    | ``p12_pu``, ``p12_mw`` | tie power, area 1 -> 2 (two-area) | pu of one unit's rating, MW |
    | ``delta12_rad`` | G1-G3 rotor-angle difference (two-area) | rad |
    | ``q_statcom_mvar`` | STATCOM reactive power (two-area; IEEE 39-bus with ``statcom=True``) | Mvar |
    | ``v_pcc_pu`` | voltage of the STATCOM's bus, the PCC (two-area) | pu |
    | ``v_b15_pu`` | bus-15 voltage (Zhangdong) | pu |
    | ``p_b15_pu``, ``p_b15_mw`` | farm active power into bus 15 (Zhangdong) | pu of the farm rating, MW |
    | ``q_b15_mvar`` | farm reactive power into bus 15 (Zhangdong) | Mvar |
    | ``i_b15_pu`` | farm current into bus 15 (Zhangdong) | pu on the 100 MVA system base |
    | ``v_farm_bus_pu``, ``p_farm_pu``, ``p_farm_mw``, ``q_farm_mvar``, ``i_farm_pu`` | the Zhangdong keys above
      under neutral names, on a case of one's own whose header names ``task = "one_farm"`` (its ``farm_bus``) |
      as the Zhangdong keys |
    | ``i_rotor_pu`` | DFIG rotor-current magnitude | pu of the generator rating (one turbine's = the farm's) |
    | ``i_conv_pu`` | the WECC plant's converter-current magnitude, in place of ``i_rotor_pu`` (``TwoAreaWECC``) |
      pu of the plant's rating |
    | ``v_w1_pu``, ``v_w2_pu``, ``v_w3_pu`` | each farm's terminal voltage (IEEE 39-bus) | pu |
    | ``p_w1_pu``, ``p_w2_pu``, ``p_w3_pu``, ``p_w1_mw``, ``p_w2_mw``, ``p_w3_mw`` | each farm's active power (IEEE
      39-bus) | pu of the farm rating, MW |
    | ``q_w1_mvar``, ``q_w2_mvar``, ``q_w3_mvar`` | each farm's reactive power (IEEE 39-bus) | Mvar |
    | ``i_rotor_w1_pu``, ``i_rotor_w2_pu``, ``i_rotor_w3_pu`` | each farm's rotor-current magnitude (IEEE 39-bus) |
      pu of the generator rating |
    | ``p_tie_pu``, ``p_tie_mw`` | tie power area 1 -> 2, the five circuits between the case's areas (IEEE 39-bus) |
      pu of G1's 1040 MVA, MW |
    | ``p_g10_pu``, ``p_g10_mw`` | G10's export, from bus 39 into Line_2 and Line_15 (IEEE 39-bus) | pu of 1040 MVA,
      MW |
    | ``delta_5_10_rad`` | G5 - G10 rotor-angle difference (IEEE 39-bus) | rad |
    | ``ref`` | the pre-fault values of the reward's signals and of ``delta12_rad`` (a dict) | as above |
    | ``scenario`` | the scenario's name (``reset`` only) | text |
    | ``clipped`` | how many action elements were clipped to [-1, 1] (``step`` only) | count |
    | ``dq_ref_pu`` | Delta Q_ref applied in the interval, after the delay (``step`` only) | pu of the farm rating |
    | ``dv_ref_pu`` | Delta V_ref applied in the interval (two-area ``step``; IEEE 39-bus with ``statcom=True``) | pu |
    | ``dq_ref_w1_pu``, ``dq_ref_w2_pu``, ``dq_ref_w3_pu`` | each farm's Delta Q_ref applied in the interval (IEEE
      39-bus ``step`` only) | pu of the farm rating |
    | ``v_statcom_pu`` | the STATCOM's bus voltage (IEEE 39-bus with ``statcom=True``; ``dv_ref_pu`` is then its
      applied Delta V_ref) | pu |
    | ``reason`` | why the engine stopped (only when ``terminated``) | text |
    | ``oracle_state`` | the full state deviation from the pre-fault operating point, float64, in the order of
      ``linear_model().state_names`` (only with ``oracle_state=True``; an oracle, not a measurement) | engine units
      (pu, rad, pu of each device's base) |
    | ``oracle_network`` | the network in force: 0 pre-fault, k after the k-th switching instant of the
      scenario (only with ``oracle_state=True``) | index |

    ## Starting state
    The power-flow steady state at the fault time minus 0.5 s (exactly an equilibrium of the model). The random
    envs draw the scenario from their split at every reset; ``reset(options={"scenario_index": k})`` takes the
    k-th scenario of the split instead (a fixed, ordered evaluation over the test list). Other option keys are
    refused (``ValueError`` naming them).

    ## Episode end
    ``terminated``: loss of stability reported by the engine (rotor-angle spread above pi, voltage collapse,
    non-finite state, wind-turbine speed out of range); ``info["reason"]`` says which. ``truncated``: the time
    limit, 10 s after the fault (8 s in the random envs): 525 steps (425) at the default control interval, the
    ids' registered ``max_episode_steps`` (Gymnasium's ``TimeLimit`` then ends the episode at the same step). It
    counts steps, not seconds: with a shorter ``control_dt`` pass ``max_episode_steps`` to ``gym.make`` too, e.g.
    ``gym.make(id, control_dt=0.01, max_episode_steps=1050)``, or the ``TimeLimit`` ends episodes early.

    ## Rendering
    ``render_mode="rgb_array"``: ``render()`` returns an RGB frame of the traces so far (P12 or P_B15, the farm
    voltage, the actions). ``render_mode="human"``: the same traces in a live matplotlib window (pyplot's
    interactive backend), redrawn at every ``reset`` and ``step`` and paced at no more than ``render_fps`` frames
    per second (real time at the default control interval); ``close()`` closes it.

    ## Arguments
    ``gym.make("WindGrid/TwoArea-v0", control_dt=0.02, h=None, delay_steps=0, noise_std=0.0, dq_max_pu=0.1,
    dv_max_pu=0.02, fault_bus=None, fault_duration_s=None, render_mode=None, oracle_state=False,
    coarse_step_multiple=None, event_window_s=None, statcom=False)``; the random
    envs also take ``split="train"`` or ``"test"`` (a fixed held-out list, never sampled in training).

    * ``scenario``: the scenario the id is registered with (``wind_grid_envs.envs.scenarios``: a paper scenario
      such as ``"two_area_1"``, or a random family such as ``"two_area_random"``); set by the id. A
      :class:`wind_grid_envs.envs.scenarios.Scenario` on a case file of one's own makes an env on that grid (the
      case's ``[case]`` header names its task, ``task = "one_farm"`` for one farm at its ``farm_bus``).
    * ``split``: the random envs only: ``"train"`` (the default) or ``"test"``, the fixed held-out list.
    * ``control_dt``: control interval, s (a multiple of the integration step ``h``; default 20 ms).
    * ``h``: the integration step, s (None: the case file's, 2.5 ms on the DFIG cases).
    * ``render_mode``: ``"rgb_array"``, ``"human"`` or None (see Rendering).
    * ``coarse_step_multiple``, ``event_window_s``: the simulator's step schedule (steps of ``h`` within the
      window after each fault or switching, ``coarse_step_multiple`` x ``h`` elsewhere;
      :class:`wind_grid_envs.sim.Simulation`; default: the case file's, uniform steps today). ``2, 0.1`` is the
      schedule measured by benchmarks/studies/step_schedule.py to stay within 0.5 % of the uniform run.
    * ``delay_steps``: communication delay of the action, in control steps (the paper's practical concern).
    * ``dq_max_pu``, ``dv_max_pu``: the physical value of action +1, pu: the farm's Delta Q_ref (of its rating)
      and the STATCOM's Delta V_ref (see Action space).
    * ``noise_std``: Gaussian measurement noise on the observed signals, pu (seeded by ``reset(seed=...)``).
    * ``fault_bus``, ``fault_duration_s``: move the paper's fault or change its duration (checked at make).
    * ``statcom``: the IEEE 39-bus envs only: add the optional STATCOM (200 MVA at bus 16, case variant
      ``wind_statcom``) and a last action element, its Delta V_ref (scaled by ``dv_max_pu``); the observation
      and the reward are unchanged, ``info`` gains ``q_statcom_mvar`` and ``v_statcom_pu``.
    * ``oracle_state``: put the full state deviation in ``info["oracle_state"]`` and the network in force in
      ``info["oracle_network"]`` (at ``reset`` and every ``step``), for full-state oracles such as ``agents.LQR``;
      a deployable controller sees the observation only.

    ## Linearisation
    ``linear_model(network=0)`` returns the plant linearised at the current scenario's pre-fault operating point
    (:class:`wind_grid_envs.sim.studies.modal.LinearModel`, central differences): dx' = A dx + B a (+ f0), y - y_ref =
    C dx + D a + (y0 - y_ref), with ``a`` the action (Box [-1, 1], so B's columns carry ``dq_max_pu`` /
    ``dv_max_pu``), ``y`` the reward's signals in the reward's units (two-area ``v_wind``, ``p_wind``, ``p12``,
    ``delta12``; Zhangdong ``v_b15``, ``p_b15``) and ``dx`` the coordinates of ``info["oracle_state"]``.
    ``network`` as ``info["oracle_network"]`` counts: 0 the pre-fault network (where x0 is an equilibrium, f0 = 0),
    the last one the post-fault network (after a trip x0 is no equilibrium there: f0 = dx/dt at x0). The action
    delay ``delay_steps`` is not part of it.

    ## Attributes
    What agents may read (``env.unwrapped``): ``task`` (the env family's published spec,
    :mod:`wind_grid_envs.envs.tasks`: its observation layout and scales, action names, info keys, metrics and
    report columns), ``kind`` (its name: ``"two_area"``, ``"two_area_wecc"``, ``"zhangdong"`` or
    ``"ieee39_wind"``), ``scenario`` (the current one; ``scenario.case`` names its case file), ``control_dt`` (s),
    ``action_limits_pu`` (the physical value of action +1 per element, pu), ``network_count`` (networks the
    scenario puts in force, the pre-fault one included), ``oracle_state`` (the option).

    ## Example
    >>> import gymnasium as gym, numpy as np, wind_grid_envs
    >>> env = gym.make("WindGrid/TwoArea-v0")
    >>> obs, info = env.reset(seed=0)
    >>> obs.shape, info["t"]
    ((9,), 4.5)
    >>> obs, reward, terminated, truncated, info = env.step(np.zeros(2, np.float32))
    >>> round(info["t"], 2), round(info["p12_mw"], 1), terminated
    (4.52, 4.0, False)
    >>> gym.spec("WindGrid/TwoArea-v0").max_episode_steps
    525

    ## Version history
    * v1 (``TwoArea``, ``TwoAreaWeak``, ``Zhangdong``, ``TwoAreaRandom``, ``ZhangdongRandom``): the simulator's step
      schedule by default (``coarse_step_multiple=2, event_window_s=0.1``: steps of ``h`` within 0.1 s after each
      fault, clearing or switching, 2 ``h`` elsewhere; halving every step changes no recorded signal by more than
      0.31 % of its range). Every number moves slightly against v0; spaces, reward and scenarios are the same.
    * v0: initial release (supplementary-signal limits 0.1 pu / 0.02 pu; an earlier pre-release used 0.3 / 0.05),
      uniform steps of ``h``; still registered, so published v0 results reproduce. The WECC and IEEE 39-bus ids
      are v0 only.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 50}

    def __init__(
        self,
        scenario: str = "two_area_1",
        split: str | None = None,
        control_dt: float = 0.02,
        h: float | None = None,
        delay_steps: int = 0,
        noise_std: float = 0.0,
        dq_max_pu: float = 0.1,
        dv_max_pu: float = 0.02,
        fault_bus: int | None = None,
        fault_duration_s: float | None = None,
        render_mode: str | None = None,
        oracle_state: bool = False,
        coarse_step_multiple: int | None = None,
        event_window_s: float | None = None,
        statcom: bool = False,
    ):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        numbers = [("control_dt", control_dt, 0.0), ("noise_std", noise_std, -1e-300), ("dq_max_pu", dq_max_pu, 0.0),
                   ("dv_max_pu", dv_max_pu, 0.0)]  # fmt: skip
        if fault_duration_s is not None:
            numbers.append(("fault_duration_s", fault_duration_s, 0.0))
        for name, v, lo in numbers:
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v) or not v > lo:
                raise ValueError(f"{name} must be a finite number > {max(lo, 0)}, got {v!r}")
        if isinstance(delay_steps, bool) or not isinstance(delay_steps, (int, np.integer)) or delay_steps < 0:
            raise ValueError(f"delay_steps must be a non-negative integer, got {delay_steps!r}")
        if not isinstance(oracle_state, bool):
            raise ValueError(f"oracle_state must be True or False, got {oracle_state!r}")
        if not isinstance(statcom, bool):
            raise ValueError(f"statcom must be True or False, got {statcom!r}")
        self.oracle_state = oracle_state
        self.render_mode = render_mode
        self.distribution: Distribution | None = None
        if scenario in RANDOM_SCENARIOS:
            self.distribution = DISTRIBUTIONS[scenario]
            self.split = "train" if split is None else split
            combos = self.distribution.split(self.split)  # validates the name
            first = self.distribution.scenario(combos[0])
            window = WINDOW["random"]
        elif scenario in PAPER_SCENARIOS:
            if split is not None:
                raise ValueError(f"split applies to the random envs only, got split={split!r} for {scenario!r}")
            first = PAPER_SCENARIOS[scenario]
            window = WINDOW["paper"]
        elif isinstance(scenario, Scenario):  # a scenario on a case of one's own (its header names the task)
            if split is not None:
                raise ValueError(f"split applies to the random envs only, got split={split!r} for {scenario!r}")
            if not scenario.name:
                raise ValueError("scenario: a Scenario given as the env's scenario needs a name")
            first = scenario
            window = WINDOW["paper"]
        else:
            raise ValueError(f"unknown scenario {scenario!r}")
        if statcom:  # the 39-bus system's optional STATCOM (case variant wind_statcom)
            if first.case != "ieee39" or first.variant != "wind":
                raise ValueError(f"statcom=True applies to the IEEE 39-bus wind envs only, got scenario {scenario!r}")
            first = dataclasses.replace(first, variant=STATCOM_VARIANT)
            if self.distribution is not None:
                self.distribution = dataclasses.replace(self.distribution, variant=STATCOM_VARIANT)
        if fault_bus is not None or fault_duration_s is not None:
            if self.distribution is not None:  # each reset draws its fault from the distribution
                raise ValueError(f"fault_bus / fault_duration_s apply to the paper scenarios, not to {scenario!r}, "
                                 "whose every reset draws a fault from its distribution (see split)")  # fmt: skip
            first = _override_fault(first, fault_bus, fault_duration_s)
        self.scenario = first
        system = first.system()
        ev = first.events()
        t_fault = ev[0].t_on_s
        self.kind = task_of(system).name
        #: the env family's published spec (:mod:`.tasks`)
        self.task = task_of(system)
        self.core = EnvCore([system], [ev], self.kind, t_fault - window[0], t_fault + window[1], control_dt, h,
                            dq_max_pu, dv_max_pu, int(delay_steps), float(noise_std), max_topologies=4,
                            coarse_step_multiple=coarse_step_multiple, event_window_s=event_window_s)  # fmt: skip
        if abs(control_dt / self.core.sim.h - round(control_dt / self.core.sim.h)) > 1e-9:
            raise ValueError(
                f"control_dt = {control_dt} s must be a multiple of the integration step {self.core.sim.h} s"
            )
        n_act = self.core.n_act
        self.action_space = spaces.Box(-1.0, 1.0, (n_act,), np.float32)
        self.observation_space = spaces.Box(-OBS_LIMIT, OBS_LIMIT, (self.core.obs_dim,), np.float32)
        self._trace: list[tuple] = []
        self._rng_noise = np.random.default_rng()
        self._window = None  # the human-mode window (render.TraceWindow)

    # -- Gymnasium API ----------------------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
        index = check_reset_options(options).get("scenario_index")
        super().reset(seed=seed)
        self._rng_noise = np.random.default_rng(self.np_random.integers(2**63))
        scen = self.draw_scenario(index)
        if scen is not None:
            self.core.sim.replace_system(0, scen.system(), scen.events())
            self.scenario = scen
        self.core.reset([0])
        info = info_from_measurements(self.core, self.core.ref[0], self.core.ref[0], self.core.t_start)
        info["scenario"] = self.scenario.name
        if self.oracle_state:
            info["oracle_state"] = self.core.oracle_state(0)
            info["oracle_network"] = self.core.network_in_force(0)
        p_key, v_key = self.core.task.trace_keys
        self._trace = [(self.core.t_start, info[p_key], info[v_key], *([0.0] * self.core.n_act))]
        if self.render_mode == "human":
            self._draw_window()
        return self.core.observation(0), info

    def draw_scenario(self, index: int | None = None) -> Scenario | None:
        """The next episode's scenario of a random env, from ``self.np_random`` (the ``index``-th of the split
        if given); None for the fixed envs, which refuse an index."""
        if self.distribution is None:
            if index is not None:
                raise ValueError("options['scenario_index'] applies to the random envs only")
            return None
        if index is None:
            return self.distribution.sample(self.np_random, self.split)
        return self.distribution.scenario_at(index, self.split)

    def step(self, action: ArrayLike) -> tuple[np.ndarray, float, bool, bool, dict]:
        core = self.core
        a = np.asarray(action, dtype=np.float64)
        if a.size != core.n_act:
            raise ValueError(f"action must have {core.n_act} elements, got shape {np.shape(action)}")
        try:  # checked (finite), clipped to [-1, 1] and applied in one compiled call
            obs, reward, term, trunc, meas, reasons, clipped = core.step(a.reshape(1, -1), [self._rng_noise])
        except NonFiniteActionError as e:
            raise ValueError(f"action[{e.index}] is {e.value}: actions must be finite") from None
        t = core.t_start + int(core.k[0]) * core.dt
        info = info_from_measurements(core, meas[0], core.ref[0], t)
        info["clipped"] = int(clipped[0])
        applied = core.applied[0].tolist()
        for i, key in enumerate(core.task.action_keys[: core.n_act]):
            info[key] = applied[i] * float(core.act_scale[i])
        if term[0]:
            info["reason"] = reasons[0] or "non-finite measurement"
        if self.oracle_state:
            info["oracle_state"] = self.core.oracle_state(0)
            info["oracle_network"] = self.core.network_in_force(0)
        p_key, v_key = self.core.task.trace_keys
        act = [min(max(v, -1.0), 1.0) for v in a.reshape(-1).tolist()]  # as applied before any delay
        self._trace.append((t, info[p_key], info[v_key], *act[: self.core.n_act]))  # every action element
        if self.render_mode == "human":
            self._draw_window()
        return obs[0].copy(), float(reward[0]), bool(term[0]), bool(trunc[0]), info

    def linear_model(self, network: int = 0) -> LinearModel:
        """The plant linearised at the current scenario's pre-fault operating point in network ``network`` (0 the
        pre-fault one, see ``info["oracle_network"]``), in the env's units (see the class docstring,
        Linearisation): a :class:`wind_grid_envs.sim.studies.modal.LinearModel`."""
        return self.core.linear_model(0, network)

    @property
    def control_dt(self) -> float:
        """The control interval, s."""
        return self.core.dt

    @property
    def action_limits_pu(self) -> tuple[float, ...]:
        """The physical value of action +1 per element: (``dq_max_pu``,) or (``dq_max_pu``, ``dv_max_pu``), pu."""
        return tuple(float(v) for v in self.core.act_scale)

    @property
    def network_count(self) -> int:
        """How many networks the current scenario puts in force, the pre-fault one included."""
        return network_count(self.core.sim.systems[0], self.core.sim.events[0])

    def render(self) -> np.ndarray | None:
        """An RGB frame (``rgb_array``); None in ``human`` mode (the window is redrawn by ``reset``/``step``)."""
        if self.render_mode == "rgb_array":
            from .render import render_traces

            return render_traces(self._trace, self.core.task, self.scenario.name)
        if self.render_mode == "human":
            self._draw_window()
        return None

    def _draw_window(self) -> None:
        from .render import TraceWindow

        if self._window is None:
            self._window = TraceWindow(self.core.task)
        self._window.update(self._trace, self.scenario.name, 1.0 / self.metadata["render_fps"])

    def close(self) -> None:
        if self._window is not None:
            self._window.close()
            self._window = None


def _override_fault(scen: Scenario, bus, duration) -> Scenario:
    """``scen`` with its fault moved to ``bus`` and/or lasting ``duration`` s (None: as it was; checked by the
    env's constructor with its other numbers). The fault keeps
    its kind, time and resistance; a line trip at its clearing stays (at the new clearing time) while the fault
    stays at its bus, and is dropped when the fault moves (the tripped line was the faulted bus's)."""
    if bus is not None and (isinstance(bus, bool) or not isinstance(bus, (int, np.integer))):
        raise ValueError(f"fault_bus must be a bus id (an integer), got {bus!r}")
    system = scen.system()
    ev = system.scenario_events if scen.fault_bus is None else scen.events()
    first = ev[0]
    if bus is not None and int(bus) not in system.bus_pos:
        raise ValueError(
            f"fault_bus {bus} does not exist in case {system.case.name!r}; buses: {sorted(system.bus_pos)}"
        )
    if first.unit != "ohm" or first.x != 0.0:  # a Scenario's fault is a resistance in ohm (every shipped one is)
        raise ValueError(f"fault_bus / fault_duration_s: scenario {scen.name!r}'s fault is not a resistance in ohm")
    new_bus = int(first.bus) if bus is None else int(bus)
    dur = first.t_off_s - first.t_on_s if duration is None else float(duration)
    trips = [e.line for e in ev[1:] if isinstance(e, LineTrip) and abs(e.t_s - first.t_off_s) < 1e-9]
    trip = trips[0] if trips and new_bus == int(first.bus) else ""
    name = f"{scen.name} (fault moved: bus {new_bus}, {dur:g} s" + (f", trip {trip})" if trip else ")")
    return Scenario(scen.case, scen.wind_ms, scen.load_level, new_bus, first.kind, float(first.t_on_s), dur, trip,
                    float(first.r), name=name, variant=scen.variant)  # fmt: skip


__all__ = [
    "DEFAULT_CONTROL_DT",
    "RESET_OPTIONS",
    "WINDOW",
    "WindGridEnv",
    "check_reset_options",
    "episode_steps",
    "info_from_measurements",
]
