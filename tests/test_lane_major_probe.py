"""The lane-major layout probe (benchmarks/studies/lane_major_probe.py) computes the engine's network part bit for
bit."""

from benchmarks.studies import lane_major_probe


def test_the_lane_major_probe_gives_the_engines_bits(capsys):
    rows = lane_major_probe.main(["--batch", "5"])
    assert "the same bits: True" in capsys.readouterr().out
    assert len(rows) == 1 and rows[0][2].endswith("x")
