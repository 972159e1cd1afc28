"""Where the IEEE 39-bus wind case's optional STATCOM goes (variant ``wind_statcom``).

For each candidate bus and rating: the STATCOM of ``wind_statcom`` moved there, its ac-voltage loop re-scaled so
that kp X_th and ki X_th (X_th: the bus's Thevenin reactance on the STATCOM's base, sub-transient machines) are
statcom_s1's at the two-area bus 4, Vs0 = the bus's power-flow voltage. Printed: X_th, the gain scale, the
0.6-0.7 Hz inter-area mode and the magnitude of its residue from Delta V_ref (at dv_max = 0.02 pu) to the G5 - G10
speed difference, from the linearisation at the operating point. The case file's choice, bus 16 at 200 MVA, is
the largest residue of these.

    python benchmarks/studies/ieee39_statcom_placement.py [--buses 16,17,21,24,26] [--mva 200]
"""

from __future__ import annotations

import argparse
import copy
import warnings

import numpy as np

from wind_grid_envs.sim.case import load_case
from wind_grid_envs.sim.studies.modal import input_matrix, input_names, state_matrix
from wind_grid_envs.sim.system import build_system

#: statcom_s1's Thevenin reactance at its bus (two-area bus 4), pu on its 10 MVA rating
X_TH_S1 = 0.249
#: the ac-voltage loop gains of statcom_s1 (two_area_wind_s1.toml)
VAC_KP_S1, VAC_KI_S1 = 0.5, 90.0
DV_MAX_PU = 0.02


def thevenin_pu(system, bus: int) -> float:
    """|Z_bus(bus, bus)| of the dynamic network (machines' sub-transient admittances in), system pu."""
    p = system.bus_pos[bus]
    return float(abs(np.linalg.inv(system.y_base)[p, p]))


def candidate(bus: int, mva: float) -> dict:
    wind = build_system("ieee39", variant="wind")
    x_th = thevenin_pu(wind, bus) * mva / wind.case.base_mva
    scale = X_TH_S1 / x_th
    case = copy.deepcopy(load_case("ieee39", variant="wind_statcom"))
    st = case["statcom"].columns
    st["bus"][:], st["s_mva"][:] = bus, mva
    st["c_uf"][:] = 3333.0 * mva / 10.0
    st["vs0_pu"][:] = float(abs(wind.pf.v[wind.bus_pos[bus]]))
    vals = case.param_sets["statcom_types"]["statcom_ieee39"].values
    vals["vac_kp"], vals["vac_ki"] = VAC_KP_S1 * scale, VAC_KI_S1 * scale
    s = build_system(case)
    a, used = state_matrix(s)
    b = input_matrix(s)[:, input_names(s).index(f"dv_ref_S{s.statcom_ids[0]}")]
    names = [s.state_names[i] for i in used]
    lam, v = np.linalg.eig(a)
    w = np.linalg.inv(v)
    k5, k10 = names.index("omega_G5"), names.index("omega_G10")
    f = np.abs(lam.imag) / (2 * np.pi)
    # the inter-area mode: of the 0.6-0.7 Hz modes, the one G5 and G10 swing in most against each other
    i = max((i for i in range(len(lam)) if 0.6 < f[i] < 0.7 and lam[i].imag > 0),
            key=lambda i: abs(v[k5, i] - v[k10, i]))  # fmt: skip
    res = abs((v[k5, i] - v[k10, i]) * (w[i] @ b)) * DV_MAX_PU
    return {"bus": bus, "mva": mva, "x_th": x_th, "scale": scale, "f_hz": f[i],
            "zeta": -lam[i].real / abs(lam[i]), "residue": res}  # fmt: skip


def main(argv=None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--buses", default="16,17,21,24,26")
    ap.add_argument("--mva", type=float, default=200.0)
    args = ap.parse_args(argv)
    warnings.simplefilter("ignore", UserWarning)  # the case's xl > xd2 note
    rows = [candidate(int(b), args.mva) for b in args.buses.split(",")]
    print("bus  MVA   X_th (pu, own base)  gain scale  mode (Hz, zeta)   |residue| (pu speed / s)")
    for r in rows:
        print(f"{r['bus']:3d}  {r['mva']:4.0f}  {r['x_th']:.4f}               {r['scale']:5.1f}       "
              f"{r['f_hz']:.3f}, {100 * r['zeta']:.1f} %    {r['residue']:.3g}")  # fmt: skip
    return rows


if __name__ == "__main__":
    main()
