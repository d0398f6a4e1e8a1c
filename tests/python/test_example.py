"""The example script runs (small sizes) and writes its plot; PePPcEr improves on the arm."""

import os
import runpy
import sys

import lsps  # noqa: F401  (the module under test must import first)

EXAMPLE = os.path.join(os.environ.get("LSPS_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", "..")),
                       "python", "examples", "arm_curves.py")


def test_example_trains_and_plots(tmp_path, capsys):
    out = tmp_path / "curves.png"
    sys.argv = [EXAMPLE, "--seeds", "2", "--iterations", "15", "--rollouts", "15", "--joints", "6",
                "--out", str(out)]
    try:
        runpy.run_path(EXAMPLE, run_name="__main__")
    except SystemExit as e:
        assert e.code == 0
    assert out.stat().st_size > 10000
    text = capsys.readouterr().out
    line = [l for l in text.splitlines() if l.startswith("peppcer")][0]
    start, end = float(line.split("start")[1].split()[0]), float(line.split("end")[1].split()[0])
    assert end < 0.7 * start, line
