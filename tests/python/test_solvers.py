"""The per-frame solvers: a Python loop over PoseFitter.step and InverseDynamicsSolver.step gives the
whole-trial calls' numbers bit for bit."""

import numpy as np
import pytest

import hdm


def test_pose_fitter_loop_equals_fit(cmu_trial, cmu_analysis):
    model = cmu_analysis.model
    fitter = hdm.PoseFitter(model, cmu_trial.labels, cmu_trial.rate_hz)
    markers = cmu_trial.markers
    q = [fitter.start(markers[0]).q]
    for k in range(1, 120):
        frame = fitter.step(markers[k])
        assert frame.frame == k
        q.append(frame.q)
    np.testing.assert_array_equal(np.array(q), cmu_analysis.track.q[:120])
    assert fitter.frames_done == 120
    assert fitter.marker_names == cmu_analysis.track.marker_names


def test_pose_fitter_takes_float32_and_lists_and_refuses_wrong_shapes(cmu_trial):
    model = hdm.Model.default()
    fitter = hdm.PoseFitter(model, cmu_trial.labels, cmu_trial.rate_hz)
    with pytest.raises(hdm.Error, match="start"):
        fitter.step(cmu_trial.markers[0])
    first = fitter.start(cmu_trial.markers[0].astype(np.float32))
    assert first.q.shape == (48,)
    assert len(first.distance) == len(fitter.marker_names)
    fitter.step(cmu_trial.markers[1].tolist())
    with pytest.raises(hdm.InputError, match=r"\(41, 3\)"):
        fitter.step(np.zeros((40, 3)))
    # Missing markers (NaN) are released, not an error.
    frame = cmu_trial.markers[2].copy()
    frame[:10] = np.nan
    out = fitter.step(frame)
    assert out.flags & 4 and not all(out.tied)


def test_inverse_dynamics_solver_loop_equals_inverse_dynamics(cmu_analysis):
    model = cmu_analysis.model
    d = cmu_analysis.dynamics
    track = d.track  # the poses inverse dynamics ran on (low-passed, on the floor)
    poses = [track.pose(k) for k in range(len(track))]
    solver = hdm.InverseDynamicsSolver(model, like=d)
    solver.start(poses[0], poses[1], track.rate_hz, third=poses[2])  # pose 0's own velocity, as the whole trial starts
    steps = 200
    for k in range(steps):
        # The whole-trial loop's pelvis velocity: the central difference at the next frame.
        v, w = track.pelvis_velocity(k + 1)
        f = solver.step(poses[k + 1], v, w)
        assert f.step == k
        np.testing.assert_array_equal(f.tau, d.tau[k])
        np.testing.assert_array_equal(f.grf, d.grf[:, k])
        assert f.joint_power.shape == (len(d.joint_names),)
    assert solver.steps_done == steps


def test_solver_refuses_bad_use():
    model = hdm.Model.default()
    with pytest.raises(hdm.InputError, match="support"):
        hdm.InverseDynamicsSolver(model, support="gravity")
    s = hdm.InverseDynamicsSolver(model, support="residual")
    with pytest.raises(hdm.Error, match="start"):
        s.step(model.reference_pose())
