"""Memory layout of the compiled engine: state slots and parameter columns per device family.

Every device owns its family's width of consecutive state slots (a machine ``NS_MACH``, its exciter ``NS_EXC``,
...); a slot that its model does not use stays at zero with zero derivative and is masked out of the linearisation.
Model type codes are shared by every system of a batch (the batch varies parameters and events, not structure). The
family table (end of the module) places every device family's states."""

from collections import namedtuple

from ..jit import njit

#: the device families' arrays one system's compiled passes read (the kernel builds it once per network in force,
#: :func:`..engine.kernel._advance_one`): the DFIG and STATCOM parameters and active-bus indices, the network
#: solution's float and complex work arrays, the family table, the PODs' (index map, parameters of the network in
#: force, output scratch), the WECC plants' parameters and index map, the IEEESTs' index map and parameters, the
#: per-machine PSS output scratch, the BusFreqs' index map and parameters, each machine's connection (1.0, 0.0 when
#: tripped) and the per-machine control map. A field a pass does not read may hold a placeholder of its type.
DeviceArrays = namedtuple(
    "DeviceArrays",
    "dfig_params statcom_params dfig_a stat_a ws wsc fam pod_a podp y_pod wecc_params wecc_a ieeest_a ieeestp y_pss "
    "busfreq_a busfreq_params gen_on mctl",
)
#: the machines' arrays one system's compiled passes read (:func:`..engine.kernel._advance_one` builds it once): the
#: machine, exciter, PSS and governor model codes and parameters (system base), the machines' and the
#: voltage-dependent loads' active-bus positions and the loads' parameters
MachineArrays = namedtuple(
    "MachineArrays", "mtype etype ptype gtype machine_params exciter_params pss_params governor_params gen_a nl_a nlp"
)

# --- model type codes -------------------------------------------------------------------------------------------
#: machine model codes (the machine family's; each control family declares its own codes, e.g. exciters.ET_*)
MT_GENROU, MT_GENCLS = 0, 1

# --- state slots per machine: the machine family (models/machines.py); its controls are families of their own -----
S_DELTA, S_OMEGA, S_E1Q, S_E1D, S_E2D, S_E2Q = 0, 1, 2, 3, 4, 5
NS_MACH = 6

#: columns of the per-machine control map ``mctl`` (ng, 3) int64: the device index of the machine's exciter, lead-lag
#: PSS and governor in their families, -1 for none (:func:`control_state`)
MC_EXC, MC_PSS, MC_GOV = 0, 1, 2

# --- machine parameters (system base) --------------------------------------------------------------------------
(
    MP_M,
    MP_D,
    MP_RA,
    MP_XL,
    MP_XD,
    MP_XQ,
    MP_XD1,
    MP_XQ1,
    MP_XD2,
    MP_XQ2,
    MP_TD10,
    MP_TD20,
    MP_TQ10,
    MP_TQ20,
    MP_SATA,
    MP_SATB,
    MP_WB,
    MP_GD1,
    MP_GQ1,
    MP_GD2,
    MP_GQ2,
    MP_GQD,
    MP_TM0,
    MP_VF0,
) = range(24)
# derived (filled by synchronous.derive_parameters): Norton admittance, reciprocals of time constants and inertia
MP_YRE, MP_YIM, MP_ITD10, MP_ITD20, MP_ITQ10, MP_ITQ20, MP_IM = range(24, 31)
NMP = 31

# --- nonlinear (non-impedance) load parameters -------------------------------------------------------------------
LP_PI, LP_QI, LP_PP, LP_QP, LP_V0, LP_VBRK = range(6)
NLP = 6

# --- engine status codes ---------------------------------------------------------------------------------------
ST_OK, ST_LOST_SYNC, ST_NONFINITE, ST_NETWORK, ST_WIND = 0, 1, 2, 3, 4
STATUS_TEXT = {
    ST_OK: "ok",
    ST_LOST_SYNC: "loss of synchronism (rotor-angle spread above the limit)",
    ST_NONFINITE: "non-finite state",
    ST_NETWORK: "network solution did not converge (voltage collapse)",
    ST_WIND: "wind-turbine generator speed outside 0.3-2.0 pu",
}

# --- DFIG wind farm: state slots ---------------------------------------------------------------------------------
(D_ERE, D_EIM, D_WT, D_WG, D_TW, D_PLL, D_PLLI, D_XP, D_XQ, D_XIRD, D_XIRQ, D_VDC, D_XVDC, D_IGD, D_IGQ, D_XIGD,
 D_XIGQ, D_BETA, D_XBETA) = range(19)  # fmt: skip
NS_DFIG = 19
DFIG_STATE_NAMES = (
    "e1_re", "e1_im", "w_turbine", "w_gen", "twist", "pll_angle", "pll_int", "p_int", "q_int", "ird_int", "irq_int",
    "vdc", "vdc_int", "igd", "igq", "igd_int", "igq_int", "pitch", "pitch_int",
)  # fmt: skip

# --- DFIG parameters (farm base unless stated) ---------------------------------------------------------------------
(DP_SRATIO, DP_RS, DP_XP, DP_LS, DP_LM, DP_LR, DP_RR, DP_WB, DP_YRE, DP_YIM, DP_HT, DP_HG, DP_KSH, DP_DSH,
 DP_PAERO_K, DP_OMB_R, DP_VW, DP_KOPT, DP_PMAX, DP_C1, DP_C2, DP_C3, DP_C4, DP_C5, DP_C6, DP_KP_PLL, DP_KI_PLL,
 DP_KP_P, DP_KI_P, DP_KP_Q, DP_KI_Q, DP_QREF, DP_DQREF, DP_KP_IR, DP_KI_IR, DP_IRMAX, DP_VRMAX, DP_HDC, DP_VDCREF,
 DP_KP_DC, DP_KI_DC, DP_LG, DP_RG, DP_KP_IG, DP_KI_IG, DP_IGMAX, DP_WMAX, DP_KP_B, DP_KI_B, DP_TB, DP_BRATE,
 DP_BMAX, DP_WBSH) = range(53)  # fmt: skip
NDP = 53
# DFIG signals (dfig_eval's sig): see dfig.py
(DS_PE, DS_QE, DS_PS, DS_QS, DS_PG, DS_IR, DS_TEM, DS_TM, DS_PREF, DS_IRD, DS_IRQ, DS_V, DS_PROT, DS_WR, DS_BETA,
 DS_VDC) = range(16)  # fmt: skip
NDS = 16

# --- STATCOM: state slots, parameters, signals ---------------------------------------------------------------------
SC_PLL, SC_PLLI, SC_VM, SC_XAC, SC_XDC, SC_ID, SC_IQ, SC_VDC = range(8)
NS_STAT = 8
STAT_STATE_NAMES = ("pll_angle", "pll_int", "v_meas", "vac_int", "vdc_int", "id", "iq", "vdc")
(SP_SRATIO, SP_WB, SP_KP_PLL, SP_KI_PLL, SP_TM, SP_KP_AC, SP_KI_AC, SP_DROOP, SP_VREF0, SP_DVREF, SP_KP_DC,
 SP_KI_DC, SP_TI, SP_IMAX, SP_HDC, SP_VDCREF, SP_GLOSS) = range(17)  # fmt: skip
NSP = 17
SS_P, SS_Q, SS_ID, SS_IQ, SS_V, SS_VDC, SS_VERR = range(7)
NSS = 7

# --- POD (power-oscillation damper on a converter's supplementary input, sim/models/pod.py) ---------------------------
# state slots: washout, lead-lag 1, lead-lag 2 (a bypassed stage's slot stays at 0 and is masked)
S_POD_W, S_POD_L1, S_POD_L2 = range(3)
NS_POD = 3
POD_STATE_NAMES = ("pod_w", "pod_ll1", "pod_ll2")
# input kinds: tie active power (sum of the tie circuits at their from-area end), bus-voltage magnitude, a farm's
# electrical active power (farm base)
PI_TIE_P, PI_VBUS, PI_FARM_P = 0, 1, 2
# output targets: a farm's Delta Q_ref (pu of the farm rating), a STATCOM's Delta V_ref (pu)
PO_FARM_DQ, PO_STATCOM_DV = 0, 1
#: most tie circuits one POD input sums
POD_MAX_TIE = 4
# integer row per POD: input kind, input index (active bus or farm), output kind, output index, tie circuits,
# then (measured-end active bus, other-end active bus) per tie circuit
PA_IN, PA_IN_IDX, PA_OUT, PA_OUT_IDX, PA_NTIE, PA_TIE0 = range(6)
NPODA = PA_TIE0 + 2 * POD_MAX_TIE
# parameters per POD and network topology: gain (pu of the output per pu of the input), time constants (s),
# output limit (pu of the output), input scale (system pu -> pu of the input base), pre-fault input (pu of the
# input base); derived 1/TW, 1/T2, 1/T4 (0: bypassed), T1/T2, T3/T4 (1: bypassed); then per tie circuit the
# measured-end admittances y_mm, y_mo (re, im), zero when the circuit is out in that topology
(PD_K, PD_TW, PD_T1, PD_T2, PD_T3, PD_T4, PD_LIMIT, PD_SCALE, PD_U0, PD_ITW, PD_IT2, PD_IT4, PD_R12,
 PD_R34) = range(14)  # fmt: skip
PD_TIE0 = 14
NPODP = PD_TIE0 + 4 * POD_MAX_TIE

# -- the family order ---------------------------------------------------------------------------------------------
#: the device families by name, in the order of their states in the state vector (each family module declares the
#: rest, :mod:`.registry`). kernel.derivs evaluates a controller before the devices it feeds: the PSSs (IEEEST,
#: lead-lag), then the exciters and governors, then the machines; the PODs before the farms and STATCOMs whose
#: references they move; BusFreq, a measurement, last. The exciter, PSS and governor families follow each other in
#: the order of the control map's columns (:func:`control_state`)
FAMILY_ORDER = ("machine", "exciter", "pss", "governor", "dfig", "statcom", "pod", "wecc", "ieeest", "busfreq")
(F_MACHINE, F_EXCITER, F_PSS, F_GOVERNOR, F_DFIG, F_STATCOM, F_POD, F_WECC, F_IEEEST,
 F_BUSFREQ) = (FAMILY_ORDER.index(n) for n in FAMILY_ORDER)  # fmt: skip
N_FAMILIES = len(FAMILY_ORDER)
#: states per WECC type-3 plant (models/wecc/indices.py: 26 continuous states and 6 discrete memory slots)
NS_WECC = 32
#: states per IEEEST PSS (models/ieeest.py) and per BusFreq measurement (models/busfreq.py)
NS_IEEEST = 7
NS_BUSFREQ = 2
#: columns of the family table (one row per family, by number; :func:`.registry.family_table`): devices, the first
#: device's first state, states per device
FT_COUNT, FT_STATE0, FT_WIDTH = range(3)


@njit
def first_state(fam, f, j):
    """The first state of device ``j`` of family ``f`` in the family table ``fam`` (usable from Python too)."""
    return fam[f, FT_STATE0] + j * fam[f, FT_WIDTH]


@njit
def control_state(fam, mctl, k, c):
    """The first state of machine ``k``'s control ``c`` (MC_EXC, MC_PSS, MC_GOV), -1 if it has none."""
    j = mctl[k, c]
    if j < 0:
        return -1
    return fam[F_EXCITER + c, FT_STATE0] + j * fam[F_EXCITER + c, FT_WIDTH]
