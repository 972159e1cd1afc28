"""What a lane-major batch layout (the batch index innermost) buys on this machine, measured on
the engine's most regular part: the linear network solution of one derivative evaluation (every machine's
sin/cos of its rotor angle, its Norton current E'' y, then V_a = Z_aa I_a), for a batch of Scenario I systems.

* system-major: the engine's own compiled functions (``machines.fill_trig``, ``machines.machine_norton``), one
  system after another, as the kernel runs them today;
* lane-major: the same arithmetic in the same order with arrays (..., B), every loop over the batch innermost
  (real and imaginary parts in separate arrays), so LLVM can vectorise across systems (this machine has AVX-512);
  the sin/cos loop stays a libm call per element (numba here has no SVML: ``numba.config.USING_SVML``).

Both give the same bits (checked). Printed: ns per system for each part and the ratios; returned: the summary
row of ``wind-grid-bench perf``. The voltage-dependent
loads' Newton iteration, the devices' equations (branches on limits, libm exp/atan2/hypot) are not in the probe:
they vectorise less well than this part, so its ratio bounds what the layout can give for a whole evaluation.

Usage: ``python benchmarks/studies/lane_major_probe.py [--batch 256]``
"""

from __future__ import annotations

import argparse
import math
import time

import numba
import numpy as np
from numba import njit

from wind_grid_envs.sim import Simulation, build_system
from wind_grid_envs.sim.models.layout import (
    MP_GD1,
    MP_GD2,
    MP_GQ1,
    MP_XD1,
    MP_XL,
    MP_YIM,
    MP_YRE,
    MT_GENROU,
    NS_MACH,
    S_DELTA,
    S_E1D,
    S_E1Q,
    S_E2D,
    S_E2Q,
)
from wind_grid_envs.sim.models.machines import fill_trig, machine_norton

CASE = "two_area_wind_s1"


@njit  # not cached: it calls the engine's functions, whose changes numba's cache would not see here
def system_major(reps, x, mtype, mp, gen_a, zaa, trig, ia, va):
    """``reps`` times: per system, the engine's trig, Norton currents and V_a = Z_aa I_a."""
    nb, ng, na = x.shape[0], gen_a.shape[0], zaa.shape[1]
    for _ in range(reps):
        for b in range(nb):
            xb = x[b]
            fill_trig(xb, ng, trig[b])
            for i in range(na):
                ia[b, i] = 0j
            for k in range(ng):
                ia[b, gen_a[k]] += machine_norton(xb, k * NS_MACH, k, mtype[k], mp[b], trig[b, k], trig[b, ng + k])
            for i in range(na):
                acc = 0j
                for j in range(na):
                    acc += zaa[b, i, j] * ia[b, j]
                va[b, i] = acc


@njit
def _lane_trig(x, ng, s, c):
    for k in range(ng):
        for b in range(x.shape[1]):
            d = x[k * NS_MACH + S_DELTA, b]
            s[k, b] = math.sin(d)
            c[k, b] = math.cos(d)


@njit
def _lane_norton_and_solve(x, mtype, mp, gen_a, zr, zi, s, c, ir, ii, vr, vi):
    ng, na, nb = gen_a.shape[0], zr.shape[0], x.shape[1]
    for i in range(na):
        for b in range(nb):
            ir[i, b] = 0.0
            ii[i, b] = 0.0
    for k in range(ng):
        o = k * NS_MACH
        a = gen_a[k]
        for b in range(nb):
            if mtype[k] == MT_GENROU:
                x2d = mp[k, MP_XD1, b] - mp[k, MP_XL, b]
                psi2d = mp[k, MP_GD1, b] * x[o + S_E1Q, b] + mp[k, MP_GD2, b] * x2d * x[o + S_E2D, b]
                psi2q = mp[k, MP_GQ1, b] * x[o + S_E1D, b] + (1.0 - mp[k, MP_GQ1, b]) * x[o + S_E2Q, b]
                er, ei = psi2q, psi2d
            else:
                er, ei = 0.0, x[o + S_E1Q, b]
            # (er + j ei) (sd - j cd), then times (y_re + j y_im): complex products as numba forms them
            tr = er * s[k, b] - ei * (-c[k, b])
            ti = er * (-c[k, b]) + ei * s[k, b]
            yr, yi = mp[k, MP_YRE, b], mp[k, MP_YIM, b]
            ir[a, b] += tr * yr - ti * yi
            ii[a, b] += tr * yi + ti * yr
    for i in range(na):
        for b in range(nb):
            vr[i, b] = 0.0
            vi[i, b] = 0.0
        for j in range(na):
            for b in range(nb):
                vr[i, b] += zr[i, j, b] * ir[j, b] - zi[i, j, b] * ii[j, b]
                vi[i, b] += zr[i, j, b] * ii[j, b] + zi[i, j, b] * ir[j, b]


@njit
def lane_major(reps, trig_only, x, mtype, mp, gen_a, zr, zi, s, c, ir, ii, vr, vi):
    """``reps`` times the same computation with the batch innermost (``trig_only``: the sin/cos loop alone)."""
    ng = gen_a.shape[0]
    for _ in range(reps):
        _lane_trig(x, ng, s, c)
        if not trig_only:
            _lane_norton_and_solve(x, mtype, mp, gen_a, zr, zi, s, c, ir, ii, vr, vi)


def _best_ns(fn, reps: int, per: int, repeat: int = 7) -> float:
    fn(1)
    best = math.inf
    for _ in range(repeat):
        t = time.perf_counter()
        fn(reps)
        best = min(best, (time.perf_counter() - t) / (reps * per))
    return best * 1e9


def main(argv: list[str] | None = None) -> list[tuple[str, str, str, str]]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--batch", type=int, default=256)
    args = ap.parse_args(argv)
    nb = args.batch
    system = build_system(CASE)
    sim = Simulation(system, batch=nb, parallel=False)
    rng = np.random.default_rng(0)
    x = np.ascontiguousarray(sim.x + rng.normal(0.0, 1e-3, sim.x.shape) * (sim.x != 0))  # distinct per system
    mp = np.ascontiguousarray(sim.machine_params)
    zaa = np.ascontiguousarray(sim.zaa[:, 0])
    ng, na = len(system.machine_ids), zaa.shape[1]
    trig = np.empty((nb, 2 * ng))
    ia = np.empty((nb, na), complex)
    va = np.empty((nb, na), complex)
    # lane-major copies of the same numbers
    xl = np.ascontiguousarray(x.T)
    mpl = np.ascontiguousarray(np.moveaxis(mp, 0, -1))
    zr = np.ascontiguousarray(np.moveaxis(zaa.real, 0, -1))
    zi = np.ascontiguousarray(np.moveaxis(zaa.imag, 0, -1))
    s, c = np.empty((ng, nb)), np.empty((ng, nb))
    ir, ii, vr, vi = (np.empty((na, nb)) for _ in range(4))
    mtype, gen_a = sim.mtype, sim.gen_a

    def sm(r):
        system_major(r, x, mtype, mp, gen_a, zaa, trig, ia, va)

    def lm(r):
        lane_major(r, False, xl, mtype, mpl, gen_a, zr, zi, s, c, ir, ii, vr, vi)

    def lm_trig(r):
        lane_major(r, True, xl, mtype, mpl, gen_a, zr, zi, s, c, ir, ii, vr, vi)

    reps = max(1, 200_000 // nb)
    t_sm, t_lm, t_trig = _best_ns(sm, reps, nb), _best_ns(lm, reps, nb), _best_ns(lm_trig, reps, nb)
    same = np.array_equal(va.real, vr.T) and np.array_equal(va.imag, vi.T)
    print(f"linear network part of one evaluation, {CASE} ({ng} machines, {na} active buses), B = {nb}, "
          f"SVML {'on' if numba.config.USING_SVML else 'off'}")  # fmt: skip
    print(f"  system-major (the engine's functions): {t_sm:7.1f} ns per system")
    print(f"  lane-major (batch innermost):          {t_lm:7.1f} ns per system ({t_sm / t_lm:.2f}x), of which the "
          f"sin/cos loop {t_trig:.1f} ns ({t_trig / t_lm:.0%})")  # fmt: skip
    print(f"  the same bits: {same}")
    return [(f"lane-major layout, network part, B = {nb} (ns per system)", f"{t_lm:.0f}", f"{t_sm / t_lm:.2f}x",
             "(vs system-major; sin/cos " + f"{t_trig / t_lm:.0%})")]  # fmt: skip


if __name__ == "__main__":
    main()
