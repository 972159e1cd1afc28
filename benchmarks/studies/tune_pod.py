"""The engineer's baselines, tuned and checked: the POD by the residue method on each paper scenario's linearised
plant, its closed-loop eigenvalues, and the post-fault costs of PI, POD and the LQR oracle side by side.

    OMP_NUM_THREADS=1 python benchmarks/studies/tune_pod.py [--write] [--json out.json]

``--write`` rewrites ``agents/pod_settings.toml`` with the tuned values (the file the ``POD`` agent reads). Takes
about a minute on one core.

Per scenario (the plan each settings table states):

* Scenario I and II (``two_area_wind_s1``/``_s2``): one channel dP12 -> the STATCOM's Delta V_ref, for the
  inter-area mode (the G1-G3 mode of :meth:`Modes.inter_area`), target damping ratio 30 %: residue method
  (:func:`agents.linear_control.residue_design`: lead-lags turn R H(lambda) to 180 degrees, the gain bisected to
  the target on the sampled closed loop), washout 10 s (Kundur's PSS value), output limit the env's +-0.02 pu.
* Zhangdong: two channels onto the farm's Delta Q_ref from the farm-bus signals. dV_B15: voltage support with the
  gain of the grid codes' reactive-current support, k = dI_q/dV = 2 pu/pu (E.ON Netz 2006 grid code, 3.3.13.5;
  VDE-AR-N 4120), washout 10 s, no lead-lag, limit the env's +-0.1 pu. dP_B15: a damper for the P15 mode (the
  oscillatory mode of the largest |R| / |Re lambda| in dP_B15 / dQ_ref between 0.1 and 3 Hz: the DFIG drive-train
  mode at 1.59 Hz), target 20 %, with the voltage channel in place; the first-order residue design cannot reach it
  (a mode the damper creates coalesces with the target first), so it is refined by
  :func:`agents.linear_control.refine_design` (every other oscillatory mode kept at >= 10 %); limit +-0.01 pu
  (the channel's full range costs voltage: see the report).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import gymnasium as gym
import numpy as np

import wind_grid_envs  # noqa: F401  (registers the ids)
from agents import LQR, POD, InfoFeed, PIBaseline
from agents.linear_control import (
    PODParams,
    closed_loop_mode,
    continuous_closed_loop,
    damping,
    discrete_closed_loop,
    refine_design,
    residue_design,
    s_plane,
)
from agents.pod import SETTINGS_PATH, observation_layout, output_index
from benchmarks.episodes import post_fault_metrics, run_episode
from wind_grid_envs.sim.studies.modal import modal_analysis

SCENARIOS = {"two_area_wind_s1": "WindGrid/TwoArea-v0", "two_area_wind_s2": "WindGrid/TwoAreaWeak-v0",
             "zhangdong": "WindGrid/Zhangdong-v0", "two_area_wecc": "WindGrid/TwoAreaWECC-v0",
             "ieee39": "WindGrid/IEEE39Wind-v0"}  # fmt: skip
#: the 39-bus farms' channels: the inter-area mode's damping raised by one farm at a time, each channel
#: designed with the previous ones in place (dP_G10 -> each farm's Delta Q_ref)
IEEE39_STEPS = (0.21, 0.23, 0.25)
TW_S = 10.0  # washout, s (Kundur 1994, Example 12.6: TW = 10 s)
TARGET = {"two_area_wind_s1": 0.30, "two_area_wind_s2": 0.30, "zhangdong": 0.20, "two_area_wecc": 0.30,
          "ieee39": IEEE39_STEPS[-1]}  # fmt: skip
VOLTAGE_SUPPORT_K = 2.0  # pu Delta Q per pu Delta V (grid-code reactive-current gain k = 2)
P15_LIMIT_PU = 0.01
OTHER_MODES_FLOOR = 0.10


def p15_mode(lm) -> complex:
    """The P15 mode: the oscillatory mode between 0.1 and 3 Hz with the largest |R| / |Re lambda| (its peak in the
    frequency response) in dP_B15 / dQ_ref."""
    lam, res = lm.residues()
    i, j = lm.output_names.index("p_b15"), 0
    f = lam.imag / (2 * np.pi)
    cand = [k for k in range(len(lam)) if 0.1 < f[k] < 3.0]
    return complex(lam[max(cand, key=lambda k: abs(res[k, i, j]) / abs(lam[k].real))])


def tune(case: str) -> dict:
    """Tune the POD of one scenario; returns its channels (design units: action per pu) and eigenvalue report."""
    env = gym.make(SCENARIOS[case])
    u = env.unwrapped
    lm = u.linear_model()
    dt = u.control_dt
    limits = u.action_limits_pu
    out: dict = {"case": case, "env_id": SCENARIOS[case], "target_zeta": TARGET[case], "channels": []}
    chans = []  # (PODParams in action units per pu, j, i, 1.0)
    if u.kind == "ieee39_wind":
        modes = modal_analysis(u.scenario.system())
        osc = modes.oscillatory(0.5)
        mode = complex(modes.eigenvalues[osc[np.argmin(np.abs(modes.freq_hz[osc] - 0.65))]])
        out["mode_name"] = "inter-area mode G10 against G1-G9"
        i = lm.output_names.index("p_g10")
        for j, zeta in enumerate(IEEE39_STEPS):
            d = residue_design(lm, mode, j, i, zeta, dt, tw_s=TW_S, limit=1.0, other_channels=chans, best_effort=True)
            chans.append((d.params, j, i, 1.0))
            out["channels"].append({"input": "p_g10", "output": f"dq_ref_w{j + 1}", "design": d, "method": "residue"})
    elif u.kind in ("two_area", "two_area_wecc"):
        modes = modal_analysis(u.scenario.system())
        mode = complex(modes.eigenvalues[modes.inter_area(1, 3)])
        out["mode_name"] = "inter-area mode G1-G3"
        j, i = output_index(u.kind, "dv_ref"), lm.output_names.index("p12")
        d = residue_design(lm, mode, j, i, TARGET[case], dt, tw_s=TW_S, limit=1.0)
        chans.append((d.params, j, i, 1.0))
        out["channels"].append({"input": "p12", "output": "dv_ref", "design": d, "method": "residue"})
    else:
        j = output_index(u.kind, "dq_ref")
        iv, ip = lm.output_names.index("v_b15"), lm.output_names.index("p_b15")
        pv = PODParams(-VOLTAGE_SUPPORT_K / limits[j], TW_S, 0.0, 0.0, 0.0, 0.0, 1.0)
        chans.append((pv, j, iv, 1.0))
        out["channels"].append({"input": "v_b15", "output": "dq_ref", "params": pv, "method": "voltage support"})
        mode = p15_mode(lm)
        out["mode_name"] = "P15 mode (DFIG drive train)"
        d0 = residue_design(lm, mode, j, ip, TARGET[case], dt, tw_s=TW_S, other_channels=chans, best_effort=True)
        d = d0
        if damping(d0.mode_closed) < TARGET[case]:
            d = refine_design(lm, d0, j, ip, TARGET[case], dt, zeta_floor=OTHER_MODES_FLOOR, other_channels=chans)
        p = PODParams(d.params.gain, d.params.tw_s, d.params.t1_s, d.params.t2_s, d.params.t3_s, d.params.t4_s,
                      P15_LIMIT_PU / limits[j])  # fmt: skip
        chans.append((p, j, ip, 1.0))
        out["channels"].append({"input": "p_b15", "output": "dq_ref", "design": d, "first_order": d0,
                                "method": "residue + refinement"})  # fmt: skip
    # closed-loop eigenvalues with every channel in place
    lam_all = np.linalg.eigvals(lm.a)
    lam_open = complex(lam_all[np.argmin(np.abs(lam_all - mode))])
    zc = np.linalg.eigvals(continuous_closed_loop(lm, chans))
    zd = s_plane(np.linalg.eigvals(discrete_closed_loop(lm, chans, dt)), dt)
    out["mode_open"] = lam_open
    out["mode_closed_continuous"] = closed_loop_mode(lm, chans, lam_open)
    out["mode_closed_sampled"] = closed_loop_mode(lm, chans, lam_open, dt)
    out["least_damped_open"] = _least_damped(lam_all)
    out["least_damped_closed"] = _least_damped(zc)
    out["max_real_closed"] = float(max(zc.real.max(), zd.real.max()))
    out["chans"] = chans
    out["limits"] = limits
    return out


def _least_damped(eigs, n: int = 3):
    osc = eigs[(eigs.imag > 1e-3) & (eigs.imag < 2 * np.pi * 10)]
    order = np.argsort(damping(osc))[:n]
    return [complex(osc[k]) for k in order]


def _fmt_mode(lam: complex) -> str:
    return f"{lam.real:.3f}{lam.imag:+.3f}j ({lam.imag / (2 * np.pi):.3f} Hz, {100 * damping(lam):.1f} %)"


def costs(case: str, settings_path: Path) -> dict:
    """Post-fault cost (benchmarks.episodes.post_fault_metrics) of PI, POD and LQR on the scenario, seed 0."""
    env_id = SCENARIOS[case]
    res = {}
    env = gym.make(env_id)
    for name, ctl in (("pi", PIBaseline(env)), ("pod", POD(env, settings_path=settings_path))):
        rec = run_episode(env, ctl, {"seed": 0})
        res[name] = (post_fault_metrics(env.unwrapped.kind, rec)["cost"], rec["stable"])
    fenv = InfoFeed(gym.make(env_id, oracle_state=True))
    rec = run_episode(fenv, LQR(fenv), {"seed": 0})
    res["lqr"] = (post_fault_metrics(fenv.unwrapped.kind, rec)["cost"], rec["stable"])
    return res


def settings_toml(results: list[dict]) -> str:
    """The settings file: every value with its unit and where it came from."""
    lines = [
        "# POD settings per case (agents.POD reads the table of env.unwrapped.scenario.case).",
        "# Made by benchmarks/studies/tune_pod.py --write (residue method on env.linear_model(), the pre-fault",
        "# linearisation; control interval 0.02 s; Tustin discretisation in the agent). Units:",
        "#   gain: pu of the output per pu of the input; output dq_ref in pu of the farm rating, dv_ref in pu;",
        "#   inputs in the units of the WindGridEnv docstring (p12: pu of one unit's rating; v_*: pu; p_b15: pu",
        "#   of the farm rating); time constants in s (t_num = t_den = 0: stage bypassed); limit_pu in pu of the",
        "#   output. The eigenvalues quoted are of the linearised plant, open loop and with every channel in place",
        "#   (sampled loop, s = ln(z)/dt).",
        "",
    ]
    for r in results:
        case = r["case"]
        lines += [f"[{case}]", f'env_id = "{r["env_id"]}"',
                  f'target_mode = "{r["mode_name"]}"  # open loop {_fmt_mode(r["mode_open"])}',
                  f"mode_open = [{r['mode_open'].real:.8g}, {r['mode_open'].imag:.8g}]  # 1/s, (Re, Im) of the "
                  "target mode's eigenvalue, pre-fault linearisation, PI only",
                  f"target_damping = {r['target_zeta']}  # damping ratio, chosen (target >= 0.15)",
                  f'closed_loop_mode = "{_fmt_mode(r["mode_closed_sampled"])}"  # with every channel', ""]  # fmt: skip
        for ch, (p, j, _i, _s) in zip(r["channels"], r["chans"], strict=True):
            lim = r["limits"][j]
            note = {
                "residue": "residue method: lead-lags turn R*H(lambda) to 180 deg, gain bisected to the target",
                "voltage support": f"grid-code reactive-current gain k = {VOLTAGE_SUPPORT_K} pu/pu (E.ON Netz 2006, "
                "VDE-AR-N 4120), washout 10 s, no lead-lag",
                "residue + refinement": "residue method, refined (Nelder-Mead, other modes >= 10 %), gain bisected",
            }[ch["method"]]
            src = "bypassed" if ch["method"] == "voltage support" else "tuning below"
            env_lim = "dv_max_pu" if ch["output"] == "dv_ref" else "dq_max_pu"
            lim_src = (f"the env's whole action range ({env_lim} = {lim:g} pu)" if p.limit == 1.0 else
                       f"chosen, {100 * p.limit:g} % of the action range ({env_lim} = {lim:g} pu): the channel's "
                       "whole range costs bus-15 voltage (benchmarks/studies/tune_pod.py)")  # fmt: skip
            lines += [
                f"[[{case}.channel]]",
                f'input = "{ch["input"]}"  # observation signal '
                f"{observation_layout(_kind(case))[ch['input']]} (index, scale)",
                f'output = "{ch["output"]}"',
                f"gain = {p.gain * lim:.8g}  # pu/pu, {'tuning below' if src != 'bypassed' else 'k, tuning below'}",
                f"tw_s = {p.tw_s:.8g}  # s, washout (Kundur 1994, Example 12.6)",
                f"t1_s = {p.t1_s:.8g}  # s, {src}",
                f"t2_s = {p.t2_s:.8g}  # s, {src}",
                f"t3_s = {p.t3_s:.8g}  # s, {src}",
                f"t4_s = {p.t4_s:.8g}  # s, {src}",
                f"limit_pu = {p.limit * lim:.8g}  # pu of the output, {lim_src}",
                f'tuning = "{note}"',
                "",
            ]
    return "\n".join(lines)


def _kind(case: str) -> str:
    return {"zhangdong": "zhangdong", "two_area_wecc": "two_area_wecc", "ieee39": "ieee39_wind"}.get(case, "two_area")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--write", action="store_true", help=f"rewrite {SETTINGS_PATH.name} with the tuned values")
    ap.add_argument("--json", type=Path, help="write the eigenvalues and costs to this JSON file")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    results = [tune(c) for c in SCENARIOS]
    text = settings_toml(results)
    target = SETTINGS_PATH if args.write else Path(f"/tmp/pod_settings.{time.time_ns()}.toml")
    target.write_text(text)
    summary = []
    print("| scenario | POD channels | target | open-loop mode | closed loop (sampled) | closed loop (continuous) | "
          "PI cost | POD cost | LQR cost |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|---|")
    for r in results:
        c = costs(r["case"], target)
        chans = ", ".join(f"{ch['input']}->{ch['output']}" for ch in r["channels"])
        pi = c["pi"][0]
        print(f"| {r['case']} | {chans} | {100 * r['target_zeta']:.0f} % | {_fmt_mode(r['mode_open'])} | "
              f"{_fmt_mode(r['mode_closed_sampled'])} | {_fmt_mode(r['mode_closed_continuous'])} | {pi:.4g} | "
              f"{c['pod'][0]:.4g} ({100 * (c['pod'][0] / pi - 1):+.1f} %) | "
              f"{c['lqr'][0]:.4g} ({100 * (c['lqr'][0] / pi - 1):+.1f} %) |")  # fmt: skip
        print(
            f"|  | least-damped open: {'; '.join(map(_fmt_mode, r['least_damped_open']))} | | | closed: "
            f"{'; '.join(map(_fmt_mode, r['least_damped_closed']))} | max Re {r['max_real_closed']:.3g} | | | |"
        )
        summary.append({"case": r["case"], "target_zeta": r["target_zeta"],
                        "mode_open": [r["mode_open"].real, r["mode_open"].imag],
                        "mode_closed_sampled": [r["mode_closed_sampled"].real, r["mode_closed_sampled"].imag],
                        "mode_closed_continuous": [r["mode_closed_continuous"].real,
                                                   r["mode_closed_continuous"].imag],
                        "costs": {k: {"cost": v[0], "stable": v[1]} for k, v in c.items()}})  # fmt: skip
    print(f"settings: {target}  ({time.perf_counter() - t0:.0f} s)")
    if args.json:
        args.json.write_text(json.dumps(summary, indent=1))


if __name__ == "__main__":
    main()
