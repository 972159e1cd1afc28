"""One object per env family: what it measures, observes, rewards and reports (as PettingZoo's MPE has one
scenario object per task). The env core, the single and vector envs and the renderer ask the task instead of
branching on the family's name.

* :class:`TwoAreaTask`: the paper's eqs. (8), (9) on the two-area systems (Scenarios I and II);
* :class:`TwoAreaWECCTask`: the same on Scenario I with the farm a WECC type-3 plant;
* :class:`ZhangdongTask`: eqs. (10), (11) on the Zhangdong system;
* :class:`IEEE39WindTask`: a wide-area version of eqs. (8), (9) on the IEEE 39-bus system with three farms.

Units as in :mod:`wind_grid_envs.envs.core`.

A task is its env family's published spec, ``env.unwrapped.task``; what the benchmark, the report and the agents
read of it:

* ``sig_names`` and ``obs_scales``, and :meth:`TwoAreaTask.observation_layout` (the observation is each signal
  at t, t-1, t-2 divided by its scale);
* ``action_names`` (the action's elements, in order) and ``action_keys`` (their info keys, pu);
* ``reward_keys``, ``angle_key`` (the info keys of eq. (9)'s or (11)'s signals);
* ``metric_signals``, ``metric_refs`` (the info keys and pre-fault references the episode metrics read,
  :func:`wind_grid_envs.metrics.episode_metrics`) and ``report_columns`` (the comparison report's columns);
* ``agent_observations`` (a multi-farm task's observation indices of each farm's own learner, else None).
"""

from __future__ import annotations

import numpy as np

from ..sim.engine import kernel
from ..sim.models import wecc as wecc_model
from ..sim.models.layout import DS_IR, DS_PE, DS_QE, DS_V, SS_Q


class Task:
    """What every task publishes beyond its own attributes (module docstring)."""

    name = ""
    sig_names: tuple = ()
    obs_scales: tuple = ()
    #: one learner for the whole action (a multi-farm task: each farm learner's observation indices)
    agent_observations = None

    @classmethod
    def observation_layout(cls) -> dict[str, tuple[int, float]]:
        """Each signal's (index of its value at t in the observation, scale): signal i's values at t, t-1, t-2
        are observation elements 3 i, 3 i + 1, 3 i + 2."""
        pairs = zip(cls.sig_names, cls.obs_scales, strict=True)
        return {name: (3 * i, scale) for i, (name, scale) in enumerate(pairs)}


class TwoAreaTask(Task):
    """dV_wind, dP_wind, dP12 (pu of one unit) and the G1-G3 angle difference; actions on the farm's dQ_ref and,
    with a STATCOM, its dV_ref."""

    name = "two_area"
    #: the observed and rewarded signals, in the observation's order
    sig_names = ("v_wind", "p_wind", "p12")
    #: each signal's observation scale (pu): the observation is the signal's deviation divided by it
    obs_scales = (0.2, 0.5, 0.5)
    #: the measurement column of eq. (9)'s angle-difference term (the rotor-angle difference)
    angle_column = 3
    #: info keys of the signals the reward is made of (eq. (9)), and of the angle difference
    reward_keys = ("v_wind_pu", "p_wind_pu", "p12_pu")
    angle_key = "delta12_rad"
    #: info keys of the traces the renderer draws (power, voltage) and their axis labels
    trace_keys = ("p12_mw", "v_wind_pu")
    trace_labels = ("P12 (MW)", "V wind (pu)")

    @staticmethod
    def n_act(has_statcom: bool) -> int:
        return 2 if has_statcom else 1

    #: the farm's measurement rows (kind, signal) of its V, P, Q and current (measurement columns 0, 1, 4, 5)
    farm_rows = ((kernel.M_FARM, DS_V), (kernel.M_FARM, DS_PE), (kernel.M_FARM, DS_QE), (kernel.M_FARM, DS_IR))
    #: the info key of the farm's current (measurement column 5)
    current_key = "i_rotor_pu"

    @staticmethod
    def action_inputs(n_act: int) -> list[tuple[str, int]]:
        """The engine input (:data:`..sim.engine.simulation.SUPPLEMENTARY_INPUTS`) and device each action element
        drives: the farm's Delta Q_ref, the STATCOM's Delta V_ref."""
        return [("dfig_dq_ref", 0), ("statcom_dv_ref", 0)][:n_act]

    #: the action's elements (the POD's output names), and the info keys of the applied actions (pu), in order
    action_names = ("dq_ref", "dv_ref")
    action_keys = ("dq_ref_pu", "dv_ref_pu")
    #: the info keys of the signals and of the pre-fault references the episode metrics read
    metric_signals = ("p12_pu", "delta12_rad", "v_pcc_pu", "i_rotor_pu", "q_statcom_mvar")
    metric_refs = ("p12_pu", "delta12_rad")
    #: the comparison report's columns: (metric key, header, better: "low", "high" or None)
    report_columns = (
        ("cost", "cost Σ(−r)", "low"),
        ("p12_peak_dev_pu", "peak |ΔP12| (pu)", "low"),
        ("p12_settling_s", "ΔP12 settling (s)", "low"),
        ("p12_mode_damping", "ζ of ΔP12", "high"),
        ("p12_mode_freq_hz", "f of ΔP12 (Hz)", None),
        ("p12_mode_fit_residual", "fit resid.", None),
        ("delta12_max_swing_rad", "max Δδ13 (rad)", "low"),
        ("v_pcc_min_fault_pu", "min V_PCC (pu)", "high"),
        ("v_pcc_recovery_s", "V_PCC to 0.9 pu (s)", "low"),
        ("i_rotor_peak_pu", "peak I_r (pu, DFIG base)", "low"),
        ("q_statcom_peak_mvar", "peak Q_STATCOM (Mvar)", None),
        ("stable", "stable runs", None),
        ("wall_time_s", "wall (s)", None),
    )

    @staticmethod
    def action_scales(n_act: int, dq_max: float, dv_max: float) -> list[float]:
        """The physical value of action +1 per element, pu."""
        return [dq_max, dv_max][:n_act]

    @staticmethod
    def linear_inputs(system, n_act: int) -> tuple[list[int], list[str]]:
        """The linearisation's input columns (:func:`..sim.studies.modal.input_names`: every farm's and plant's
        Delta Q_ref, then every STATCOM's Delta V_ref) the actions drive, and their names."""
        n_q = len(system.dfig_ids) + len(system.wecc_ids)
        return [0, n_q][:n_act], ["dq_ref", "dv_ref"][:n_act]

    @staticmethod
    def farm_mva(s0) -> float:
        """The farm's rating, MVA (its P and Q are measured in pu of it)."""
        return float(s0.dfig_params[0, 0] * s0.case.base_mva)

    @classmethod
    def measurement_plan(cls, s0, has_statcom: bool) -> list[list[int]]:
        """Measurement columns: 0 farm V, 1 farm P, 2 tie power (area 1 -> 2), 3 angle difference, 4 farm Q,
        5 the farm's current (the DFIG's rotor current), then the STATCOM's Q (6) and its bus voltage (7)."""
        w = 0
        (kv, sv), (kp, sgp), (kq, sq), (ki, si) = cls.farm_rows
        spec = [[kv, w, sv, 0], [kp, w, sgp, 1]]
        for k in s0.tie_branches:
            br = s0.branches
            from_in_1 = s0.case["bus"]["area"][br.f[k]] == int(s0.case.header.get("tie_from_area", 1))
            spec.append([kernel.M_PBRANCH_FROM if from_in_1 else kernel.M_PBRANCH_TO, k, 0, 2])
        pair = s0.case.header["angle_pair"]
        k1, k2 = s0.machine_ids.index(int(pair[0])), s0.machine_ids.index(int(pair[1]))
        spec.append([kernel.M_ANGLE_DIFF, k1, k2, 3])
        spec.append([kq, w, sq, 4])
        spec.append([ki, w, si, 5])
        if has_statcom:
            spec.append([kernel.M_STATCOM, 0, SS_Q, 6])
            spec.append([kernel.M_VBUS, s0.stat_bus[0], 0, 7])
        return spec

    @staticmethod
    def signals(m: np.ndarray, p12_to_unit: float) -> np.ndarray:
        """(B, 3) signals from measurements (B, n_meas)."""
        return np.stack([m[:, 0], m[:, 1], m[:, 2] * p12_to_unit], axis=1)

    @staticmethod
    def linear_outputs(p12_to_unit: float) -> tuple[list[int], list[str], list[float]]:
        """Measurement rows, names and scales of the linear model's outputs (the reward's signals)."""
        return [0, 1, 2, 3], ["v_wind", "p_wind", "p12", "delta12"], [1.0, 1.0, p12_to_unit, 1.0]

    @classmethod
    def info(cls, core, m: list, ref: list, t: float, base: float) -> dict:
        """The single env's ``info`` from one slot's measurement row and reference (Python floats)."""
        info = {
            "t": t,
            "v_wind_pu": m[0],
            "p_wind_pu": m[1],
            "p_wind_mw": m[1] * core.farm_mva,
            "q_wind_mvar": m[4] * core.farm_mva,
            "p12_pu": m[2] * core.p12_to_unit,
            "p12_mw": m[2] * base,
            "delta12_rad": m[3],
            cls.current_key: m[5],
        }
        if core.has_statcom:
            stat_mva = float(core.sim.statcom_params[0, 0, 0] * base)
            info["q_statcom_mvar"] = m[6] * stat_mva
            info["v_pcc_pu"] = m[7]
        info["ref"] = {"v_wind_pu": ref[0], "p_wind_pu": ref[1], "p12_pu": ref[2] * core.p12_to_unit,
                       "delta12_rad": ref[3]}  # fmt: skip
        return info

    @classmethod
    def infos(cls, core, m: np.ndarray, base: float) -> dict:
        """The same keys as :meth:`info` (without ``ref``) as arrays over the batch."""
        out = dict(
            v_wind_pu=m[:, 0].copy(),
            p_wind_pu=m[:, 1].copy(),
            p_wind_mw=m[:, 1] * core.farm_mva,
            q_wind_mvar=m[:, 4] * core.farm_mva,
            p12_pu=m[:, 2] * core.p12_to_unit,
            p12_mw=m[:, 2] * base,
            delta12_rad=m[:, 3].copy(),
        )
        out[cls.current_key] = m[:, 5].copy()
        if core.has_statcom:
            out["q_statcom_mvar"] = m[:, 6] * core.sim.statcom_params[:, 0, 0] * base
            out["v_pcc_pu"] = m[:, 7].copy()
        return out


class TwoAreaWECCTask(TwoAreaTask):
    """The two-area task on a system whose farm is a WECC type-3 plant (:mod:`..sim.models.wecc`): the same
    observations, actions and reward as :class:`TwoAreaTask`, so agents transfer between the two. The action's
    Delta Q_ref adds to REECA1's Q reference (pu of the plant's rating); the current in ``info`` is the
    converter's (``i_conv_pu``, pu of the plant's rating) instead of the DFIG's rotor current."""

    name = "two_area_wecc"
    farm_rows = (
        (kernel.M_WECC, wecc_model.WSIG_V),
        (kernel.M_WECC, wecc_model.WSIG_PE),
        (kernel.M_WECC, wecc_model.WSIG_QE),
        (kernel.M_WECC, wecc_model.WSIG_I),
    )
    current_key = "i_conv_pu"
    metric_signals = ("p12_pu", "delta12_rad", "v_pcc_pu", "i_conv_pu", "q_statcom_mvar")
    report_columns = tuple(
        ("i_conv_peak_pu", "peak I_conv (pu, plant base)", "low") if c[0] == "i_rotor_peak_pu" else c
        for c in TwoAreaTask.report_columns
    )

    @staticmethod
    def action_inputs(n_act: int) -> list[tuple[str, int]]:
        return [("wecc_dq_ref", 0), ("statcom_dv_ref", 0)][:n_act]

    @staticmethod
    def farm_mva(s0) -> float:
        return float(s0.wecc_params[0, wecc_model.WP_SRATIO] * s0.case.base_mva)


class ZhangdongTask(Task):
    """dV_B15 and dP_B15 (pu of the farm rating) at the farm's 35 kV bus; one action, the farm's dQ_ref."""

    name = "zhangdong"
    sig_names = ("v_b15", "p_b15")
    obs_scales = (0.2, 0.5)
    action_names = ("dq_ref",)
    metric_signals = ("v_b15_pu", "i_b15_pu", "p_b15_pu", "i_rotor_pu")
    #: ``i_b15_pu`` is optional (the metrics take the last pre-fault sample without it)
    metric_refs = ("v_b15_pu", "p_b15_pu")
    report_columns = (
        ("cost", "cost Σ(−r)", "low"),
        ("v_b15_dev_integral_pu_s", "∫|ΔV15| (pu s)", "low"),
        ("i_b15_dev_integral_pu_s", "∫|ΔI15| (pu s)", "low"),
        ("v_b15_peak_dev_pu", "peak |ΔV15| (pu)", "low"),
        ("i_b15_peak_dev_pu", "peak |ΔI15| (pu)", "low"),
        ("p_b15_settling_s", "ΔP15 settling (s)", "low"),
        ("p_b15_mode_damping", "ζ of ΔP15", "high"),
        ("v_b15_min_fault_pu", "min V15 (pu)", "high"),
        ("i_rotor_peak_pu", "peak I_r (pu, DFIG base)", "low"),
        ("stable", "stable runs", None),
        ("wall_time_s", "wall (s)", None),
    )
    #: eq. (11) has no angle term
    angle_column = -1
    reward_keys = ("v_b15_pu", "p_b15_pu")
    angle_key = None
    trace_keys = ("p_b15_mw", "v_b15_pu")
    trace_labels = ("P_B15 (MW)", "V_B15 (pu)")

    @staticmethod
    def n_act(has_statcom: bool) -> int:
        return 1

    @staticmethod
    def action_inputs(n_act: int) -> list[tuple[str, int]]:
        """The engine input and device of the one action: the farm's Delta Q_ref."""
        return [("dfig_dq_ref", 0)]

    action_keys = ("dq_ref_pu",)
    action_scales = staticmethod(TwoAreaTask.action_scales)
    linear_inputs = staticmethod(TwoAreaTask.linear_inputs)

    farm_mva = staticmethod(TwoAreaTask.farm_mva)  # the DFIG farm's rating, as in the two-area task

    @staticmethod
    def measurement_plan(s0, has_statcom: bool) -> list[list[int]]:
        """Measurement columns: 0 bus-15 V, 1 farm P, 2 farm Q, 3 farm terminal V, 4 rotor current."""
        w = 0
        bus = s0.bus_pos[int(s0.case.header.get("farm_bus", 15))]
        return [[kernel.M_VBUS, bus, 0, 0], [kernel.M_FARM, w, DS_PE, 1], [kernel.M_FARM, w, DS_QE, 2],
                [kernel.M_FARM, w, DS_V, 3], [kernel.M_FARM, w, DS_IR, 4]]  # fmt: skip

    @staticmethod
    def signals(m: np.ndarray, p12_to_unit: float) -> np.ndarray:
        return np.stack([m[:, 0], m[:, 1]], axis=1)

    @staticmethod
    def linear_outputs(p12_to_unit: float) -> tuple[list[int], list[str], list[float]]:
        return [0, 1], ["v_b15", "p_b15"], [1.0, 1.0]

    @staticmethod
    def info(core, m: list, ref: list, t: float, base: float) -> dict:
        i_pu = float(np.hypot(m[1], m[2])) / max(m[3], 1e-6) * core.farm_mva / base  # as the vector env
        return {
            "t": t,
            "v_b15_pu": m[0],
            "p_b15_pu": m[1],
            "p_b15_mw": m[1] * core.farm_mva,
            "q_b15_mvar": m[2] * core.farm_mva,
            "i_b15_pu": i_pu,
            "i_rotor_pu": m[4],
            "ref": {"v_b15_pu": ref[0], "p_b15_pu": ref[1]},
        }

    @staticmethod
    def infos(core, m: np.ndarray, base: float) -> dict:
        return dict(
            v_b15_pu=m[:, 0].copy(),
            p_b15_pu=m[:, 1].copy(),
            p_b15_mw=m[:, 1] * core.farm_mva,
            q_b15_mvar=m[:, 2] * core.farm_mva,
            i_b15_pu=np.hypot(m[:, 1], m[:, 2]) / np.maximum(m[:, 3], 1e-6) * core.farm_mva / base,
            i_rotor_pu=m[:, 4].copy(),
        )


class IEEE39WindTask(Task):
    """The IEEE 39-bus system with three DFIG farms (case ``ieee39``, variant ``wind``): a wide-area damping task
    in the spirit of eqs. (8), (9). Signals: each farm's terminal voltage and active power (pu of its rating) and
    two tie powers in pu of one unit's rating (G1's 1040 MVA, as the two-area task's dP12): area 1 -> 2 (the five
    circuits between the case's areas) and G10's export (bus 39 into Line_2 and Line_15, the 0.64 Hz inter-area
    mode's path); the reward's angle term is G5 - G10 (the machines swinging most against each other in that
    mode, the case's ``angle_pair``). One action per farm, its Delta Q_ref; with the optional STATCOM (variant
    ``wind_statcom``, ``statcom=True``) a last action, its Delta V_ref (the observation and reward unchanged)."""

    name = "ieee39_wind"
    n_farms = 3
    sig_names = ("v_w1", "p_w1", "v_w2", "p_w2", "v_w3", "p_w3", "p_tie", "p_g10")
    obs_scales = (0.2, 0.5) * 3 + (0.5, 0.5)
    action_names = ("dq_ref_w1", "dq_ref_w2", "dq_ref_w3", "dv_ref")
    metric_signals = ("p_tie_pu", "p_g10_pu", "delta_5_10_rad", "v_w1_pu", "v_w2_pu", "v_w3_pu", "i_rotor_w1_pu",
                      "i_rotor_w2_pu", "i_rotor_w3_pu")  # fmt: skip
    metric_refs = ("p_tie_pu", "p_g10_pu", "delta_5_10_rad")
    report_columns = (
        ("cost", "cost Σ(−r)", "low"),
        ("p_tie_peak_dev_pu", "peak |ΔP_tie| (pu)", "low"),
        ("p_tie_settling_s", "ΔP_tie settling (s)", "low"),
        ("p_tie_mode_damping", "ζ of ΔP_tie", "high"),
        ("p_tie_mode_freq_hz", "f of ΔP_tie (Hz)", None),
        ("p_g10_peak_dev_pu", "peak |ΔP_G10| (pu)", "low"),
        ("p_g10_mode_damping", "ζ of ΔP_G10", "high"),
        ("delta_max_swing_rad", "max Δδ5,10 (rad)", "low"),
        ("v_farm_min_fault_pu", "min V farm (pu)", "high"),
        ("v_farm_recovery_s", "V farm to 0.9 pu (s)", "low"),
        ("i_rotor_peak_pu", "peak I_r (pu, DFIG base)", "low"),
        ("stable", "stable runs", None),
        ("wall_time_s", "wall (s)", None),
    )
    #: each farm's learner observes its own farm's V and P and the two tie powers (each at t, t-1, t-2)
    agent_observations = tuple(tuple(range(6 * j, 6 * j + 6)) + tuple(range(18, 24)) for j in range(3))
    angle_column = 8
    reward_keys = ("v_w1_pu", "p_w1_pu", "v_w2_pu", "p_w2_pu", "v_w3_pu", "p_w3_pu", "p_tie_pu", "p_g10_pu")
    angle_key = "delta_5_10_rad"
    trace_keys = ("p_tie_mw", "v_w1_pu")
    trace_labels = ("P tie area 1 -> 2 (MW)", "V farm 1 (pu)")
    action_keys = ("dq_ref_w1_pu", "dq_ref_w2_pu", "dq_ref_w3_pu", "dv_ref_pu")
    current_key = "i_rotor_w1_pu"
    #: the tie into the equivalent machine G10 (bus 39): measured at bus 39
    g10_lines = ("Line_2", "Line_15")

    @classmethod
    def n_act(cls, has_statcom: bool) -> int:
        return cls.n_farms + int(has_statcom)

    @classmethod
    def action_inputs(cls, n_act: int) -> list[tuple[str, int]]:
        """The engine input and device of each action: farm j's Delta Q_ref, then the STATCOM's Delta V_ref."""
        farms = [("dfig_dq_ref", j) for j in range(min(n_act, cls.n_farms))]
        return farms + [("statcom_dv_ref", 0)] * (n_act - cls.n_farms)

    @classmethod
    def action_scales(cls, n_act: int, dq_max: float, dv_max: float) -> list[float]:
        return [dq_max] * min(n_act, cls.n_farms) + [dv_max] * (n_act - cls.n_farms)

    @classmethod
    def linear_inputs(cls, system, n_act: int) -> tuple[list[int], list[str]]:
        n_f = min(n_act, cls.n_farms)
        cols = list(range(n_f)) + [len(system.dfig_ids) + len(system.wecc_ids)] * (n_act - n_f)
        return cols, [f"dq_ref_w{j + 1}" for j in range(n_f)] + ["dv_ref"] * (n_act - n_f)

    farm_mva = staticmethod(TwoAreaTask.farm_mva)  # the farms share one rating

    @classmethod
    def measurement_plan(cls, s0, has_statcom: bool) -> list[list[int]]:
        """Columns: 2j farm j's V, 2j + 1 its P (j = 0, 1, 2), 6 the area 1 -> 2 tie power, 7 G10's export,
        8 the G5 - G10 angle difference, 9-11 the farms' Q, 12-14 their rotor currents; with the STATCOM, 15 its Q
        (pu of its rating) and 16 its bus voltage."""
        if len(s0.dfig_ids) != cls.n_farms:
            raise ValueError(f"the IEEE 39-bus wind task needs {cls.n_farms} DFIG farms, the case has "
                             f"{len(s0.dfig_ids)}")  # fmt: skip
        spec = []
        for j in range(cls.n_farms):
            spec += [[kernel.M_FARM, j, DS_V, 2 * j], [kernel.M_FARM, j, DS_PE, 2 * j + 1]]
        br = s0.branches
        fa = int(s0.case.header.get("tie_from_area", 1))
        for k in s0.tie_branches:
            from_in_1 = s0.case["bus"]["area"][br.f[k]] == fa
            spec.append([kernel.M_PBRANCH_FROM if from_in_1 else kernel.M_PBRANCH_TO, k, 0, 6])
        g10 = s0.bus_pos[int(s0.case["generator"]["bus"][s0.case["generator"].index_of(10)])]
        for name in cls.g10_lines:
            k = br.index(name)
            spec.append([kernel.M_PBRANCH_FROM if br.f[k] == g10 else kernel.M_PBRANCH_TO, k, 0, 7])
        pair = s0.case.header["angle_pair"]
        k1, k2 = s0.machine_ids.index(int(pair[0])), s0.machine_ids.index(int(pair[1]))
        spec.append([kernel.M_ANGLE_DIFF, k1, k2, 8])
        for j in range(cls.n_farms):
            spec.append([kernel.M_FARM, j, DS_QE, 9 + j])
        for j in range(cls.n_farms):
            spec.append([kernel.M_FARM, j, DS_IR, 12 + j])
        if has_statcom:
            spec.append([kernel.M_STATCOM, 0, SS_Q, 15])
            spec.append([kernel.M_VBUS, s0.stat_bus[0], 0, 16])
        return spec

    @staticmethod
    def signals(m: np.ndarray, p12_to_unit: float) -> np.ndarray:
        return np.concatenate([m[:, :6], m[:, 6:8] * p12_to_unit], axis=1)

    @staticmethod
    def linear_outputs(p12_to_unit: float) -> tuple[list[int], list[str], list[float]]:
        names = ["v_w1", "p_w1", "v_w2", "p_w2", "v_w3", "p_w3", "p_tie", "p_g10", "delta_5_10"]
        return list(range(9)), names, [1.0] * 6 + [p12_to_unit, p12_to_unit, 1.0]

    @classmethod
    def info(cls, core, m: list, ref: list, t: float, base: float) -> dict:
        info = {"t": t}
        for j in range(cls.n_farms):
            w = f"w{j + 1}"
            info[f"v_{w}_pu"] = m[2 * j]
            info[f"p_{w}_pu"] = m[2 * j + 1]
            info[f"p_{w}_mw"] = m[2 * j + 1] * core.farm_mva
            info[f"q_{w}_mvar"] = m[9 + j] * core.farm_mva
            info[f"i_rotor_{w}_pu"] = m[12 + j]
        info["p_tie_pu"] = m[6] * core.p12_to_unit
        info["p_tie_mw"] = m[6] * base
        info["p_g10_pu"] = m[7] * core.p12_to_unit
        info["p_g10_mw"] = m[7] * base
        info["delta_5_10_rad"] = m[8]
        if core.has_statcom:
            info["q_statcom_mvar"] = m[15] * float(core.sim.statcom_params[0, 0, 0] * base)
            info["v_statcom_pu"] = m[16]
        info["ref"] = {k: (ref[i] * (core.p12_to_unit if i in (6, 7) else 1.0))
                       for i, k in enumerate(cls.reward_keys)} | {"delta_5_10_rad": ref[8]}  # fmt: skip
        return info

    @classmethod
    def infos(cls, core, m: np.ndarray, base: float) -> dict:
        out = {}
        for j in range(cls.n_farms):
            w = f"w{j + 1}"
            out[f"v_{w}_pu"] = m[:, 2 * j].copy()
            out[f"p_{w}_pu"] = m[:, 2 * j + 1].copy()
            out[f"p_{w}_mw"] = m[:, 2 * j + 1] * core.farm_mva
            out[f"q_{w}_mvar"] = m[:, 9 + j] * core.farm_mva
            out[f"i_rotor_{w}_pu"] = m[:, 12 + j].copy()
        out["p_tie_pu"] = m[:, 6] * core.p12_to_unit
        out["p_tie_mw"] = m[:, 6] * base
        out["p_g10_pu"] = m[:, 7] * core.p12_to_unit
        out["p_g10_mw"] = m[:, 7] * base
        out["delta_5_10_rad"] = m[:, 8].copy()
        if core.has_statcom:
            out["q_statcom_mvar"] = m[:, 15] * core.sim.statcom_params[:, 0, 0] * base
            out["v_statcom_pu"] = m[:, 16].copy()
        return out


#: the one-farm task's names of the Zhangdong task's bus-15 signals (key prefixes)
ONE_FARM_PREFIXES = {"v_b15": "v_farm_bus", "p_b15": "p_farm", "q_b15": "q_farm", "i_b15": "i_farm"}


def one_farm_key(key: str) -> str:
    """A Zhangdong info, metric or report key under the one-farm task's names (``v_b15_pu`` -> ``v_farm_bus_pu``,
    ``i_b15_dev_integral_pu_s`` -> ``i_farm_dev_integral_pu_s``); other keys as they are."""
    for old, new in ONE_FARM_PREFIXES.items():
        if key.startswith(old + "_"):
            return new + key[len(old) :]
    return key


class OneFarmTask(ZhangdongTask):
    """The Zhangdong task on any grid with one DFIG farm, under neutral names: the voltage of the case header's
    ``farm_bus`` and the farm's power, eqs. (10) and (11) on them, one action (the farm's Delta Q_ref). A case
    of one's own names it in its header (``task = "one_farm"``, ``farm_bus = ...``); the signals, observations
    and rewards are the Zhangdong task's, bit for bit, only the names differ (:func:`one_farm_key`)."""

    name = "one_farm"
    sig_names = ("v_farm_bus", "p_farm")
    metric_signals = tuple(map(one_farm_key, ZhangdongTask.metric_signals))
    metric_refs = tuple(map(one_farm_key, ZhangdongTask.metric_refs))
    report_columns = tuple(
        (one_farm_key(k), h.replace("V15", "V_farm").replace("I15", "I_farm").replace("P15", "P_farm"), b)
        for k, h, b in ZhangdongTask.report_columns
    )
    reward_keys = tuple(map(one_farm_key, ZhangdongTask.reward_keys))
    trace_keys = tuple(map(one_farm_key, ZhangdongTask.trace_keys))
    trace_labels = ("P farm (MW)", "V farm bus (pu)")

    @staticmethod
    def linear_outputs(p12_to_unit: float) -> tuple[list[int], list[str], list[float]]:
        return [0, 1], ["v_farm_bus", "p_farm"], [1.0, 1.0]

    @staticmethod
    def info(core, m: list, ref: list, t: float, base: float) -> dict:
        out = {one_farm_key(k): v for k, v in ZhangdongTask.info(core, m, ref, t, base).items()}
        out["ref"] = {one_farm_key(k): v for k, v in out["ref"].items()}
        return out

    @staticmethod
    def infos(core, m: np.ndarray, base: float) -> dict:
        return {one_farm_key(k): v for k, v in ZhangdongTask.infos(core, m, base).items()}


#: the tasks by name (``env.unwrapped.kind``)
TASKS = {t.name: t for t in (TwoAreaTask, TwoAreaWECCTask, ZhangdongTask, IEEE39WindTask, OneFarmTask)}


def task_of(system) -> type:
    """The task a case's system poses: the one its ``[case]`` header names (``task = "one_farm"``: one DFIG farm,
    observed at the header's ``farm_bus``; how a case of one's own gets an env), else Zhangdong for the
    ``zhangdong`` case, the 39-bus task for ``ieee39``, the two-area task otherwise (on its WECC plant when the
    system's farm is one)."""
    named = system.case.header.get("task")
    if named is not None:
        return task_named(named)
    if system.case.name == "zhangdong":
        return ZhangdongTask
    if system.case.name == "ieee39":
        return IEEE39WindTask
    return TwoAreaWECCTask if system.wecc_ids and not system.dfig_ids else TwoAreaTask


def task_named(kind: str) -> type:
    """The task called ``kind``; ``ValueError`` naming the known ones otherwise."""
    if kind not in TASKS:
        raise ValueError(f"unknown task kind {kind!r}; known: {sorted(TASKS)}")
    return TASKS[kind]
