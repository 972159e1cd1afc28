"""The WECC type-3 chain's layout: its states, discrete memory slots and parameter columns (one row per plant,
``wecc_params``), shared by the seven block modules of :mod:`wind_grid_envs.sim.models.wecc` (sources and units there).

The chain is one device of the engine's device table: its 26 continuous states (``WS_*``) are followed by 6
discrete memory slots (``WM_*``: the hold timers' time left and the held values), kept in the state vector with
zero derivative and changed only by :func:`.chain.wecc_update` after each accepted step. One evaluation's inputs
are algebraic: the terminal voltage's magnitude, REPCA1's compensated voltage and branch P, Q
(:func:`.repca1.plant_inputs`), the plant frequency.
"""

from __future__ import annotations

import numpy as np

from ..layout import NS_WECC

# --- continuous states -------------------------------------------------------------------------------------------
WS_IP = 0  # REGCA1 S0: active current Ip (lag Tg; upper limit LVPL, rate limit Rrpwr on the way up)
WS_IQ = 1  # REGCA1 S1: reactive current Iq, + = injection (lag Tg, rate limits Iqrmin/Iqrmax)
WS_VLV = 2  # REGCA1 S2: voltage filter of the LVPL (Tfltr)
WS_EVF = 3  # REECA1 s0: terminal voltage filter (Trv)
WS_EPF = 4  # REECA1 S1: electrical power filter (Tp)
WS_EPIQ = 5  # REECA1 PIQ integrator (Q control, VFLAG = 1)
WS_EQF = 6  # REECA1 s4: reactive current command filter (Tiq, frozen in a dip)
WS_EPRF = 7  # REECA1 pfilt: P reference filter (0.02 s, rate limits dPmin/dPmax)
WS_PORD = 8  # REECA1 s5: power order Pord (Tpord, limits PMIN/PMAX, frozen in a dip)
WS_EPIV = 9  # REECA1 PIV integrator (V control, QFLAG = 1)
WS_PVF = 10  # REPCA1 s0: regulated-voltage filter (Tfltr)
WS_PQF = 11  # REPCA1 s1: branch Q filter (Tfltr)
WS_PQI = 12  # REPCA1 s2: Q/V PI integrator
WS_PLL = 13  # REPCA1 s3: lead-lag (Tft, Tfv) state
WS_PPF = 14  # REPCA1 s4: branch P filter (Tp)
WS_PPI = 15  # REPCA1 s5: P/f PI integrator
WS_PPO = 16  # REPCA1 s6: P output lag (Tg)
WS_WT = 17  # WTDTA1: turbine speed, pu
WS_WG = 18  # WTDTA1: generator speed, pu
WS_TSH = 19  # WTDTA1: shaft torque, pu
WS_TPIC = 20  # WTPTA1 PIc integrator (power compensation), deg
WS_TPIW = 21  # WTPTA1 PIw integrator (speed), deg
WS_THETA = 22  # WTPTA1 output lag: pitch angle, deg (limits thmin/thmax, rate dthmin/dthmax)
WS_QPF = 23  # WTTQA1 s1: electrical power filter (Tp)
WS_WREF = 24  # WTTQA1 s2: speed reference filter (Twref)
WS_QPI = 25  # WTTQA1 PI integrator (torque), pu
NWS = 26
# --- discrete memory (zero derivative; changed by wecc_update) ---------------------------------------------------
WM_DIP = 26  # voltage-dip flag at the last accepted step (0/1)
WM_HLD = 27  # time left of the Thld extension of the dip (REECA1 fThld), s; <= 0: off
WM_HLD2 = 28  # time left of the Thld2 extension (REECA1 fThld2: the Ipmax hold), s
WM_IPMAXH = 29  # Ipmax held through the Thld2 extension (REECA1 Ipmaxh)
WM_EHLD = 30  # REPCA1 error held while V < Vfrz (eHld)
WM_SPARE = 31
assert NS_WECC == 32

STATE_NAMES = (
    "Ip", "Iq", "V_lvpl", "V_ree", "Pe_ree", "PIQ", "Iq_filt", "Pref_filt", "Pord", "PIV",
    "V_rep", "Qline_f", "PI_q", "leadlag", "Pline_f", "PI_p", "Pext",
    "w_t", "w_g", "T_shaft", "PIc", "PIw", "theta", "Pe_trq", "w_ref", "PI_trq",
    "dip", "hold_left", "hold2_left", "Ipmax_h", "e_hold", "spare",
)  # fmt: skip

# --- parameters (system base is applied by the assembly: all values here on the plant base) ---------------------
(
    WP_TG, WP_RRPWR, WP_BRKPT, WP_ZEROX, WP_LVPL1, WP_LVPLSW, WP_VOLIM, WP_LVPNT1, WP_LVPNT0, WP_IOLIM,
    WP_TFLTR_GC, WP_KHV, WP_IQRMAX, WP_IQRMIN,
    WP_PFFLAG, WP_VFLAG, WP_QFLAG, WP_PFLAG, WP_PQFLAG, WP_VDIP, WP_VUP, WP_TRV, WP_DBD1, WP_DBD2, WP_KQV,
    WP_IQH1, WP_IQL1, WP_VREF0, WP_IQFRZ, WP_THLD, WP_THLD2, WP_TP_EC, WP_QMAX, WP_QMIN, WP_VMAX, WP_VMIN,
    WP_KQP, WP_KQI, WP_KVP, WP_KVI, WP_VREF1, WP_TIQ, WP_DPMAX, WP_DPMIN, WP_PMAX, WP_PMIN, WP_IMAX, WP_TPORD,
    WP_VQ1, WP_IQ1, WP_VQ2, WP_IQ2, WP_VQ3, WP_IQ3, WP_VQ4, WP_IQ4,
    WP_VP1, WP_IP1, WP_VP2, WP_IP2, WP_VP3, WP_IP3, WP_VP4, WP_IP4,
    WP_VCFLAG, WP_REFFLAG, WP_FFLAG, WP_PLFLAG, WP_TFLTR_PC, WP_KP, WP_KI, WP_TFT, WP_TFV, WP_VFRZ, WP_RC, WP_XC,
    WP_KC, WP_EMAX, WP_EMIN, WP_PDBD1, WP_PDBD2, WP_QMAX_PC, WP_QMIN_PC, WP_KPG, WP_KIG, WP_TP_PC, WP_FDBD1,
    WP_FDBD2, WP_FEMAX, WP_FEMIN, WP_PMAX_PC, WP_PMIN_PC, WP_TG_PC, WP_DDN, WP_DUP, WP_FREEZE,
    WP_H2T, WP_H2G, WP_KSHAFT, WP_DSHAFT, WP_DAMP, WP_W0,
    WP_KA, WP_THETA0,
    WP_KIW, WP_KPW, WP_KIC, WP_KPC, WP_KCC, WP_TP_PT, WP_THMAX, WP_THMIN, WP_DTHMAX, WP_DTHMIN,
    WP_KIP, WP_KPP, WP_TP_TQ, WP_TWREF, WP_TEMAX, WP_TEMIN, WP_TFLAG,
    WP_P1, WP_SP1, WP_P2, WP_SP2, WP_P3, WP_SP3, WP_P4, WP_SP4,
    # operating point (set by the steady state)
    WP_PE0, WP_QREF0, WP_PREF0, WP_VREF_PC, WP_QLINE0, WP_PLINE0, WP_WREF0, WP_DQREF,
    # network interface: plant MVA / system MVA, the measured branch's series impedance (system pu)
    WP_SRATIO, WP_LINE_R, WP_LINE_X,
    # REGCA1's command offset when LVG < 1 at the initial voltage (ANDES: Ipcmd0 / LVG - Ipcmd0, else 0)
    WP_IP_OFFSET,
    # linearisation only: a limit within this of the operating point counts as engaged (0 in simulation)
    WP_KINK_TOL,
    NWP,
) = range(143)  # fmt: skip

KS_TRACK = 2.0  # ANDES's tracking gain of the PI back-calculation (REECA1 kqs/kvs, REPCA1 kqs/ksg)
T_PFILT = 0.02  # REECA1 Pref filter time constant, s (ANDES config tpfilt)


#: which states are memory slots (not dynamics: left out of linearisation)
STATE_MASK = np.array([True] * NWS + [False] * (NS_WECC - NWS))
#: length of the chain's algebra buffer (:func:`.chain.wecc_algebra`)
N_ALG = 19
