"""kundur_book against Kundur (1994) Example 12.6."""

import numpy as np

from wind_grid_envs.sim import build_system
from wind_grid_envs.sim.studies.modal import modal_analysis


def test_manual_excitation_modes_match_the_book():
    """Book, Table 12.8: -0.111 +- j3.43 (inter-area), -0.492 +- j6.82 and -0.506 +- j7.02 (local)."""
    modes = modal_analysis(build_system("kundur_book", variant="manual_excitation"))
    em = modes.electromechanical()
    assert len(em) == 3
    f = modes.freq_hz[em]
    z = modes.damping_ratio[em]
    print("modes:", [f"{modes.eigenvalues[i]:.3f}" for i in em])
    assert 0.52 <= f[0] <= 0.56 and 0.025 <= z[0] <= 0.045
    assert 1.05 <= f[1] <= 1.15 and 1.05 <= f[2] <= 1.15


def test_pss_damps_the_local_modes_with_a_high_gain_exciter():
    """Without transient gain reduction, Kundur's PSS raises local-mode damping well above 10 %."""
    import tomllib

    from wind_grid_envs.sim.case import CASES_DIR, parse_case

    raw = tomllib.loads((CASES_DIR / "kundur_book.toml").read_text())
    for row in raw["st_tgr"]["rows"]:
        row[4] = 0.0  # TA = 0: no transient gain reduction
    no_pss = modal_analysis(build_system(parse_case(raw, variant="no_pss")))
    with_pss = modal_analysis(build_system(parse_case(raw)))
    z0 = no_pss.damping_ratio[no_pss.electromechanical()]
    z1 = with_pss.damping_ratio[with_pss.electromechanical(0.2)]
    assert np.min(z1) > np.min(z0) + 0.05
    assert np.all(z1[-2:] > 0.15)


def test_full_kundur_book_case_is_small_signal_stable(book_system):
    modes = modal_analysis(book_system)
    lam = modes.eigenvalues
    # one zero eigenvalue (absolute rotor-angle reference), everything else in the left half plane
    assert np.sum(np.abs(lam) < 1e-5) == 1
    assert np.all(lam[np.abs(lam) >= 1e-5].real < 0)
