"""The examples in examples/python run, and say what they should."""

import os
import pathlib
import re
import subprocess
import sys

SOURCE = pathlib.Path(os.environ.get("HDM_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
EXAMPLES = SOURCE / "examples" / "python"


def run(name, *args, cwd=None):
    r = subprocess.run([sys.executable, str(EXAMPLES / name), *args], capture_output=True, text=True, cwd=cwd)
    assert r.returncode == 0, r.stdout + r.stderr
    return r.stdout


def test_gait_knee_plot_writes_a_png(tmp_path):
    png = tmp_path / "knee.png"
    out = run("gait_knee_plot.py", "-o", str(png))
    assert "3 strides" in out
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000


def test_fit_arrays_recovers_the_known_motion():
    out = run("fit_arrays.py")
    errors = {m.group(1): float(m.group(2)) for m in re.finditer(r"(\w+_flexion_[lr])\s+RMS error ([0-9.]+) deg", out)}
    assert len(errors) == 4, out
    # The knees and elbows bend 46 and 57 degrees; the fit, from markers with 1 mm noise, is within 2.
    assert max(errors.values()) < 2.0, out


def test_live_power_prints_joint_power_per_frame():
    out = run("live_power.py", "--frames", "120", "--every", "20")
    rows = [line for line in out.splitlines() if re.match(r"\s*\d+\s+-?\d", line)]
    assert len(rows) == 5, out
    assert "ms a frame" in out
