"""The wind-grid-sim command line."""

import re

import numpy as np
import pytest

from wind_grid_envs.sim import Simulation, SimulationError, build_system
from wind_grid_envs.sim.cli import main
from wind_grid_envs.sim.network.events import parse_fault_spec


def test_cli_lists_cases(capsys):
    assert main(["cases"]) == 0
    out = capsys.readouterr().out
    assert "kundur_andes" in out and "kundur_book" in out and "manual_excitation" in out


def test_cli_run_writes_andes_named_columns(tmp_path, capsys):
    out = tmp_path / "traj.csv"
    rc = main(
        [
            "run",
            "kundur_andes",
            "--tf",
            "2",
            "--step",
            "0.002",
            "--fault",
            "8:1.0:1.1:0:1e-4",
            "--trip",
            "Line_8:1.1",
            "--out",
            str(out),
        ]
    )
    assert rc == 0
    header = out.read_text().splitlines()[0].split(",")
    ref = __import__("pathlib").Path(__file__).parent / "data" / "traj_kundur_full_fault8_h0.002.csv"
    ref_header = ref.read_text().splitlines()[0].split(",")
    # the ANDES reference columns, in their order, then derived extras (the G1-G3 rotor-angle difference)
    assert header[: len(ref_header)] == ref_header
    assert header[len(ref_header) :] == ["delta_G1_G3_rad"]
    data = np.genfromtxt(out, delimiter=",", names=True)
    # 1001 samples of the 2 ms grid, and the instants 1.0 and 1.1 s once more after their events
    assert len(data) == 1003 and np.all(np.isfinite(data["omega_G1"]))
    assert data["V_B8"][data["t"] == 1.05][0] < 0.01
    assert "status: ok" in capsys.readouterr().out


def test_cli_fault_in_ohms_and_reclose(tmp_path):
    out = tmp_path / "t.csv"
    rc = main(
        [
            "run",
            "kundur_book",
            "--tf",
            "1.5",
            "--fault",
            "9:0.5:0.6:0.529:0:ohm",
            "--trip",
            "L8-9a:0.6",
            "--reclose",
            "L8-9a:1.0",
            "--record-dt",
            "0.01",
            "--out",
            str(out),
        ]
    )
    assert rc == 0
    data = np.genfromtxt(out, delimiter=",", names=True)
    assert len(data) == 151 + 3  # the 10 ms grid, and 0.5, 0.6 and 1.0 s again after their events


def test_cli_eig_writes_modes(tmp_path, capsys):
    out = tmp_path / "modes.csv"
    assert main(["eig", "kundur_andes", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "0.6469" in text
    rows = out.read_text().splitlines()
    assert len(rows) == 53 and rows[0].startswith("k,real,imag,freq_hz,damping_ratio")


def test_cli_reports_bad_input_without_a_traceback(capsys):
    assert main(["run", "kundur_andes", "--fault", "99:1:1.1"]) == 2
    assert "fault on bus 99" in capsys.readouterr().err
    assert main(["run", "kundur_andes", "--fault", "8:1"]) == 2
    assert main(["pflow", "nope"]) == 2


def test_cli_unstable_run_exits_3(tmp_path, capsys):
    rc = main(["run", "kundur_andes", "--tf", "5", "--fault", "5:1.0:1.5", "--out", str(tmp_path / "u.csv")])
    assert rc == 3
    assert "loss of synchronism" in capsys.readouterr().out


def test_cli_plot_draws_the_scenario_figures(tmp_path, capsys):
    for case in ("two_area_wind_s1", "zhangdong"):
        out = tmp_path / f"{case}.png"
        assert (
            main(["plot", case, "--tf", {"two_area_wind_s1": "6.5", "zhangdong": "31"}[case], "--out", str(out)]) == 0
        )
        assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 20_000
    assert "wrote" in capsys.readouterr().out


def test_cli_scenario_and_input_schedules(tmp_path):
    out = tmp_path / "s1.csv"
    rc = main(["run", "two_area_wind_s1", "--scenario", "--tf", "5.3", "--record-dt", "0.01",
               "--dq-ref", "0.1@1.0,0@2.0", "--dv-ref", "0.02@3.0", "--out", str(out)])  # fmt: skip
    assert rc == 0
    d = np.genfromtxt(out, delimiter=",", names=True)
    q = d["Q_W1"] / 10.0002
    assert abs(q[d["t"] == 0.9][0]) < 1e-9 and q[d["t"] == 1.9][0] > 0.09 and abs(q[d["t"] == 2.9][0]) < 0.01
    assert d["V_B9"][d["t"] == 5.05][0] < 0.05  # the case's own fault at B9, 5.0-5.1 s
    assert main(["run", "two_area_wind_s1", "--dq-ref", "abc", "--out", str(out)]) == 2


def test_cli_pflow_prints_the_solution(capsys):
    assert main(["pflow", "kundur_book"]) == 0
    out = capsys.readouterr().out
    assert "converged" in out and "719.09" in out


def test_run_prints_the_largest_speed_deviation_of_the_machines_and_the_step_used(tmp_path, capsys):
    out = tmp_path / "s1.csv"
    assert main(["run", "two_area_wind_s1", "--tf", "1", "--out", str(out)]) == 0  # no fault: a flat start
    text = capsys.readouterr().out
    data = np.genfromtxt(out, delimiter=",", names=True)
    dw = max(np.max(np.abs(data[n] - 1.0)) for n in data.dtype.names if n.startswith("omega_G"))
    printed = float(text.split("max |omega - 1| = ")[1].split(" pu")[0])
    assert printed == pytest.approx(dw, abs=1e-5) and printed < 1e-6  # (it printed 1.254: states of the farm)
    assert "at h = 0.0025 s" in text  # the case's default step (it printed "h = None")


@pytest.mark.parametrize("tf", ["-1", "0", "nan", "inf"])
def test_run_refuses_an_end_time_that_is_not_positive_naming_tf(tmp_path, capsys, tf):
    out = tmp_path / "t.csv"
    assert main(["run", "kundur_andes", "--tf", tf, "--out", str(out)]) == 2
    assert "--tf" in capsys.readouterr().err
    assert not out.exists()


def test_run_and_plot_refuse_a_non_positive_step_or_sampling_interval(tmp_path, capsys):
    assert main(["run", "kundur_andes", "--tf", "1", "--record-dt", "0", "--out", str(tmp_path / "a.csv")]) == 2
    assert "--record-dt" in capsys.readouterr().err
    assert main(["plot", "kundur_andes", "--step", "-0.01", "--out", str(tmp_path / "a.png")]) == 2
    assert "--step" in capsys.readouterr().err


def test_simulation_run_refuses_an_end_time_before_the_current_time():
    sim = Simulation(build_system("kundur_andes"))
    with pytest.raises(SimulationError, match="tf"):
        sim.run(-1.0)
    with pytest.raises(SimulationError, match="record_dt"):
        sim.run(1.0, record_dt=-0.1)


def test_fault_help_gives_every_form_the_parser_accepts(capsys):
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "BUS:T_ON:T_OFF[:R:X[:UNIT[:KIND]]]" in text and "1phg" in text and "ohm" in text
    example = re.search(r"e\.g\. (\d\S*) or (\d\S*);", text).groups()
    faults = [parse_fault_spec(e) for e in example]  # the help's own examples parse
    assert [f.kind for f in faults] == ["3ph", "1phg"]


def test_peak_rotor_current_of_scenario_i_is_the_same_in_the_run_csv_the_plot_and_the_env(tmp_path):
    """The PI-only Scenario I rotor current jumps at the fault and at clearing (the DFIG's stator transients are
    neglected, so it follows the terminal voltage at once) and peaks just after clearing. The env samples every
    20 ms and shows the network after an event at an event instant; the CSV recorded only the pre-event state at
    the instants (then 2.5 ms later, when it had decayed: 1.42 pu), the plot every 10 ms (1.12 pu)."""
    import gymnasium as gym

    import wind_grid_envs  # noqa: F401
    from agents import PIBaseline
    from benchmarks.episodes import post_fault_metrics, run_episode
    from wind_grid_envs.sim.cli import scenario_columns

    out = tmp_path / "s1.csv"
    assert main(["run", "two_area_wind_s1", "--scenario", "--tf", "15", "--out", str(out)]) == 0
    csv_peak = float(np.max(np.genfromtxt(out, delimiter=",", names=True)["Ir_W1"]))
    cols, _ = scenario_columns(build_system("two_area_wind_s1"))
    plot_peak = float(np.max(cols["Ir_W1"]))
    env = gym.make("WindGrid/TwoArea-v0")
    rec = run_episode(env, PIBaseline(env), {"seed": 0})
    env_peak = post_fault_metrics("two_area", rec)["i_rotor_peak_pu"]
    assert csv_peak == pytest.approx(env_peak, abs=1e-9) and plot_peak == pytest.approx(env_peak, abs=1e-9)
    assert 1.6 < env_peak < 1.65  # just after clearing at 5.1 s
    t = cols["t"]
    assert np.count_nonzero(t == 5.1) == 2 and cols["Ir_W1"][t == 5.1][1] == pytest.approx(env_peak, abs=1e-9)


def test_run_writes_each_event_instant_before_and_after_the_event(tmp_path):
    out = tmp_path / "t.csv"
    assert main(["run", "kundur_andes", "--tf", "2", "--step", "0.002", "--fault", "8:1.0:1.1:0:1e-4",
                 "--out", str(out)]) == 0  # fmt: skip
    d = np.genfromtxt(out, delimiter=",", names=True)
    at_fault = np.flatnonzero(d["t"] == 1.0)
    assert len(at_fault) == 2 and np.all(np.diff(d["t"]) >= 0)
    before, after = d["V_B8"][at_fault]
    assert before > 0.9 and after < 0.01  # the pre-event sample (ANDES), then the faulted network
    assert d["omega_G1"][at_fault[0]] == d["omega_G1"][at_fault[1]]  # the states do not jump


def test_warmup_compiles_every_engine_entry_point(capsys):
    from wind_grid_envs.sim.engine import kernel

    assert main(["warmup"]) == 0
    assert "compiled" in capsys.readouterr().out
    for name in ("advance_serial", "advance_parallel", "measure", "measure_serial", "machine_signals",
                 "device_signals", "eval_derivs"):  # fmt: skip
        assert getattr(kernel, name).signatures, name
    from wind_grid_envs.sim.models import pod

    assert pod.pod_inputs.signatures


def test_run_refuses_events_past_tf_machines_by_other_names_and_an_unwritable_out(tmp_path, capsys):
    base = ["run", "kundur_andes", "--tf", "0.5"]
    for extra, message in ((["--fault", "8:3.0:3.1"], "at or after --tf 0.5"),
                           (["--trip-gen", "WIND_2:0.2"], "'WIND_2' is not a machine id"),
                           (["--trip", "Line_0:0.2", "--reclose", "Line_0:0.2"], "both tripped and closed"),
                           (["--out", str(tmp_path)], "cannot write it")):  # fmt: skip
        assert main(base + extra) == 2
        err = capsys.readouterr().err
        assert message in err and "Traceback" not in err, err
    assert not list(tmp_path.iterdir())  # no temporary file left behind


def test_import_refuses_to_overwrite_its_inputs_and_writes_atomically(tmp_path, capsys):
    import shutil
    from pathlib import Path

    data = Path(__file__).parent / "data"
    raw, dyr = tmp_path / "ieee39.raw", tmp_path / "ieee39.dyr"
    shutil.copy(data / "ieee39.raw", raw)
    shutil.copy(data / "ieee39.dyr", dyr)
    before = dyr.read_bytes()
    for out, message in ((dyr, "a case file ends in .toml"), (tmp_path, "a case file ends in .toml")):
        assert main(["import", str(raw), "--dyr", str(dyr), "--out", str(out)]) == 2
        assert message in capsys.readouterr().err
    (tmp_path / "d.toml").mkdir()
    assert main(["import", str(raw), "--out", str(tmp_path / "d.toml")]) == 2
    assert "cannot write it" in capsys.readouterr().err
    assert dyr.read_bytes() == before
    assert main(["import", str(raw), "--out", str(tmp_path / "ok.toml")]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.toml", "ieee39.dyr", "ieee39.raw", "ok.toml"]


def test_a_continued_run_records_from_now_on_and_t_eval_outside_the_run_is_refused():
    sim = Simulation(build_system("kundur_andes"), h=0.005)
    sim.run(1.0, record_dt=0.1)
    tr = sim.run(2.0, record_dt=0.1)
    assert tr.t[0] == pytest.approx(1.0) and len(tr.t) == 11 and int(tr.n_valid[0]) == 11  # no rows before now
    assert Simulation(build_system("kundur_andes")).run(0.03, record_dt=0.004).t[-1] <= 0.03  # none after tf
    for bad in ([1.5, 2.6], [2.0, np.nan, 2.2], [2.0, 3.5]):  # before now, not finite, after tf
        with pytest.raises(SimulationError, match="t_eval must"):
            sim.run(3.0, t_eval=np.array(bad))
