"""The body model: names, save and load, forward kinematics against the fit's own marker points."""

import numpy as np
import pytest

import hdm


def test_default_model_is_the_papers_body():
    m = hdm.Model.default()
    assert len(m.segments) == 21 and m.dof_count == 48 and len(m.dof_names) == 48
    assert len(m.markers) == 41  # cmu41
    assert m.dof_ranges.shape == (48, 2) and (m.dof_ranges[:, 0] <= m.dof_ranges[:, 1]).all()
    assert sum(len(d) for d in m.joint_dofs) == 48
    heavy = hdm.Model.default(mass_kg=90)
    assert heavy.mass_kg == pytest.approx(90) and heavy.segment_masses.sum() == pytest.approx(90)
    pig = hdm.Model.default(markerset="plug-in-gait")
    assert "LASI" in pig.markers


def test_save_and_load_round_trip(tmp_path):
    m = hdm.Model.default(mass_kg=63)
    path = str(tmp_path / "m.toml")
    m.save(path)
    back = hdm.Model.load(path)
    assert back.path == path
    assert back.segments == m.segments and back.dof_names == m.dof_names
    np.testing.assert_allclose(back.segment_masses, m.segment_masses, rtol=1e-12)


def test_model_errors(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('format = "hdm-model"\nversion = 1\n[[segment]]\nname = 3\n')
    with pytest.raises(hdm.ModelError, match="bad.toml"):
        hdm.Model.load(str(bad))
    with pytest.raises(hdm.ModelError, match="no-such-set"):
        hdm.Model.default(markerset="no-such-set")


def test_forward_kinematics_places_the_fitted_markers(cmu_analysis):
    # The fit reports its model markers by forward kinematics of the fitted angles (the library's own
    # path); Model.marker_positions and forward_kinematics of the same pose must give them again.
    model, track = cmu_analysis.model, cmu_analysis.track
    for k in (0, 100, len(track) - 1):
        pose = track.pose(k)
        placed = model.marker_positions(pose)
        used = [model.markers.index(n) for n in track.marker_names]
        np.testing.assert_allclose(placed[used], track.model_markers[k], atol=1e-12)
        p, R = model.forward_kinematics(pose.q, pose.root_position, pose.root_orientation)
        assert p.shape == (21, 3) and R.shape == (21, 3, 3)
        np.testing.assert_allclose(np.einsum("sij,sik->sjk", R, R), np.broadcast_to(np.eye(3), (21, 3, 3)), atol=1e-12)
    P, RR = model.forward_kinematics_track(track)
    assert P.shape == (len(track), 21, 3)
    p, _ = model.forward_kinematics(track.pose(7).q, track.root[7, :3], track.root[7, 3:])
    np.testing.assert_allclose(P[7], p, atol=1e-14)


def test_pose_checks_its_arguments():
    m = hdm.Model.default()
    with pytest.raises(hdm.InputError, match=r"\(48,\)"):
        m.pose(np.zeros(47))
    with pytest.raises(hdm.InputError, match="finite"):
        m.pose(np.full(48, np.nan))
    with pytest.raises(hdm.InputError, match="quaternion"):
        m.pose(root_orientation=[0, 0, 0, 0])
    ref = m.reference_pose()
    assert np.array_equal(ref.q, np.zeros(48))
    assert ref.root_orientation.tolist() == [1.0, 0.0, 0.0, 0.0]
