"""The Python calls give the CLI's numbers on CMU 02_01, exactly, and every stage run alone gives
hdm.analyze's numbers."""

import json
import os
import pathlib
import re

import numpy as np
import pytest

import hdm
from conftest import run_hdm

# Wall-clock figures differ from run to run; everything else must be equal.
VOLATILE = {"stages", "total_seconds"}


def strip(summary: dict) -> dict:
    out = {k: v for k, v in summary.items() if k not in VOLATILE}
    # The calibration's notes end with each round's wall time ("..., 0.28 s").
    out["diagnostics"] = [
        {**d, "message": re.sub(r", [0-9.]+ s$", "", d["message"])} if d["code"] == "size_update" else d for d in summary["diagnostics"]
    ]
    return out


@pytest.fixture(scope="module")
def cli_dir(tmp_path_factory, hdm_exe, cmu_path):
    out = tmp_path_factory.mktemp("cli") / "walk"
    r = run_hdm(hdm_exe, "analyze", cmu_path, "--mass", "70", "-o", str(out))
    assert r.returncode == 0, r.stderr
    return out


@pytest.fixture(scope="module")
def py_dir(tmp_path_factory, cmu_analysis):
    out = tmp_path_factory.mktemp("py") / "walk"
    cmu_analysis.write(str(out))
    return out


def read_table(path: pathlib.Path) -> tuple[list[str], np.ndarray]:
    lines = path.read_text().splitlines()
    start = lines.index("endheader") + 1
    columns = lines[start].split("\t")
    return columns, np.array([[float(x) for x in line.split("\t")] for line in lines[start + 1 :]])


def test_summary_equals_the_clis_summary_json(cli_dir, cmu_analysis):
    cli = json.loads((cli_dir / "summary.json").read_text())
    py = cmu_analysis.summary
    assert set(cli) == set(py)
    assert strip(py) == strip(cli)
    assert set(py["stages"]) == set(cli["stages"])
    assert py["support"] == "distributed" and py["strides"] == 3


@pytest.mark.parametrize(
    "name", ["ik/angles.mot", "ik/root_pose.csv", "id/joint_torques.sto", "id/grf.mot", "id/residuals.sto", "power.sto", "gait_cycle.csv",
             "subject.toml"]
)
def test_files_written_from_python_equal_the_clis_byte_for_byte(cli_dir, py_dir, name):
    assert (py_dir / name).read_bytes() == (cli_dir / name).read_bytes(), name


def test_arrays_equal_the_clis_files(cli_dir, cmu_analysis):
    columns, table = read_table(cli_dir / "id" / "joint_torques.sto")
    d = cmu_analysis.dynamics
    assert columns[1:] == [n + "_moment" for n in d.dof_names]
    np.testing.assert_allclose(table[:, 0], d.time_s, rtol=1e-8, atol=1e-12)
    # The files hold 9 significant digits.
    np.testing.assert_allclose(table[:, 1:], d.tau, rtol=5.01e-9)  # the file holds 9 significant digits
    g = cmu_analysis.summary["mean_vertical_grf_over_weight"]
    weight = cmu_analysis.model.mass_kg * 9.81
    assert d.grf.shape == (len(d.foot_names), len(d.time_s), 3)
    assert d.grf[:, :, 2].sum(axis=0).mean() / weight == pytest.approx(g, rel=2e-3)


def test_each_stage_alone_gives_analyzes_numbers(cmu_trial, cmu_analysis):
    model = cmu_analysis.model
    track = hdm.fit(model, cmu_trial)
    assert np.array_equal(track.q, cmu_analysis.track.q)
    assert np.array_equal(track.root, cmu_analysis.track.root)
    assert track.marker_rms_m == cmu_analysis.summary["marker_rms_m"]
    d = hdm.inverse_dynamics(model, track, trial=cmu_trial)
    assert np.array_equal(d.tau, cmu_analysis.dynamics.tau)
    assert np.array_equal(d.grf, cmu_analysis.dynamics.grf, equal_nan=True)
    assert d.summary["mean_vertical_grf_over_weight"] == cmu_analysis.summary["mean_vertical_grf_over_weight"]
    e = hdm.energetics(model, d)
    assert np.array_equal(e.joint_power, cmu_analysis.energetics.joint_power)
    assert e.work["total"] == cmu_analysis.energetics.work["total"]


def test_calibrate_equals_hdm_calibrate(tmp_path, hdm_exe, cmu_path, cmu_trial):
    out = tmp_path / "subject.toml"
    r = run_hdm(hdm_exe, "calibrate", cmu_path, "--mass", "70", "-o", str(out))
    assert r.returncode == 0, r.stderr
    model, report = hdm.calibrate(cmu_trial, mass_kg=70)
    saved = tmp_path / "py.toml"
    model.save(str(saved))
    assert saved.read_text() == out.read_text()
    cli = json.loads((tmp_path / "subject_calibration.json").read_text())
    for key in ("marker_rms_m", "mass_kg", "markerset", "segment_lengths_m", "scale_factors"):
        assert report[key] == cli[key], key


def test_a_subject_model_path_is_used_as_it_is(tmp_path, cmu_trial, cmu_analysis):
    path = tmp_path / "subject.toml"
    cmu_analysis.model.save(str(path))
    again = hdm.analyze(cmu_trial, model=str(path), replay=False)
    assert again.calibration is None
    assert np.array_equal(again.track.q, cmu_analysis.track.q)
