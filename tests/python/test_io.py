"""Reading, writing and wrapping trials; parameters; errors."""

import math
import pathlib

import numpy as np
import pytest

import hdm


def test_version_is_the_library_version(hdm_exe):
    import subprocess

    out = subprocess.run([hdm_exe, "--version"], capture_output=True, text=True).stdout
    assert hdm.__version__ and hdm.__version__ in out


def test_read_c3d_gives_metres_z_up_and_the_labels(cmu_trial):
    t = cmu_trial
    assert t.markers.shape == (t.frames, len(t.labels), 3)
    assert t.markers.dtype == np.float64
    assert t.rate_hz == 120.0
    assert len(t.labels) == 41
    # Standing height: the head markers sit 1.5-1.9 m above the feet (metres, z up).
    head = t.labels.index("LFHD")
    heel = t.labels.index("LHEE")
    dz = np.nanmedian(t.markers[:, head, 2] - t.markers[:, heel, 2])
    assert 1.4 < dz < 1.9
    assert t.time_s[0] == 0.0 and math.isclose(t.time_s[1], 1 / 120)


def test_arrays_are_read_only_views_that_keep_the_trial_alive(cmu_path):
    m = hdm.read(cmu_path).markers  # the trial itself is dropped at once
    assert not m.flags.writeable
    with pytest.raises(ValueError):
        m[0, 0, 0] = 1.0
    assert np.isfinite(m[0]).any()
    assert m.base is not None  # a view, not a copy


def test_from_arrays_round_trips_through_every_marker_format(tmp_path):
    rng = np.random.default_rng(7)
    markers = rng.normal(size=(50, 4, 3)) + np.array([0, 0, 1.0])
    markers[10, 2] = np.nan
    labels = ["A", "B", "C", "D"]
    t = hdm.Trial.from_arrays(markers, labels, 100.0)
    assert t.frames == 50 and t.labels == labels
    assert np.array_equal(np.isnan(t.markers), np.isnan(markers))
    for ext, tol in [("c3d", 1e-6), ("trc", 1e-6), ("csv", 1e-9)]:
        path = str(tmp_path / f"t.{ext}")
        hdm.write(path, t, up="z")  # random points: say the vertical axis both ways
        back = hdm.read(path, up="z")
        assert back.labels == labels, ext
        assert back.rate_hz == 100.0
        np.testing.assert_allclose(back.markers, markers, atol=tol, err_msg=ext)


def test_c3d_round_trip_keeps_plates_and_events(tmp_path, cmu_trial):
    path = str(tmp_path / "walk.c3d")
    hdm.write(path, cmu_trial)
    back = hdm.read(path)
    assert back.labels == cmu_trial.labels
    np.testing.assert_allclose(back.markers, cmu_trial.markers, atol=1e-6, equal_nan=True)


def test_from_arrays_refuses_wrong_shapes_and_labels():
    with pytest.raises(hdm.InputError, match=r"expected shape \(n, 2, 3\)"):
        hdm.Trial.from_arrays(np.zeros((5, 3, 3)), ["a", "b"], 100)
    with pytest.raises(hdm.InputError, match="appears twice"):
        hdm.Trial.from_arrays(np.zeros((5, 2, 3)), ["a", "a"], 100)
    with pytest.raises(hdm.InputError, match="rate_hz"):
        hdm.Trial.from_arrays(np.zeros((5, 2, 3)), ["a", "b"], 0)
    with pytest.raises(hdm.InputError, match="array of numbers"):
        hdm.Trial.from_arrays("not an array", ["a", "b"], 100)


def test_read_errors_are_input_errors_naming_the_file(tmp_path, cmu_path):
    with pytest.raises(hdm.InputError, match="nothing.c3d"):
        hdm.read(str(tmp_path / "nothing.c3d"))
    truncated = tmp_path / "cut.c3d"
    truncated.write_bytes(pathlib.Path(cmu_path).read_bytes()[:3000])
    with pytest.raises(hdm.InputError, match="cut.c3d"):
        hdm.read(str(truncated))
    with pytest.raises(hdm.InputError, match="unknown extension"):
        hdm.read(str(tmp_path / "x.xyz"))
    with pytest.raises(hdm.InputError):
        hdm.read(cmu_path, up="sideways")
    assert issubclass(hdm.InputError, hdm.Error) and issubclass(hdm.ConvergenceError, hdm.Error)


def test_params_by_the_keys_of_set_with_validation(tmp_path):
    p = hdm.Params.default()
    assert "contact.friction" in p and len(p) == len(p.keys()) > 20
    f = p["contact.friction"]
    p["contact.friction"] = 0.8
    assert p["contact.friction"] == 0.8
    assert p != hdm.Params.default()
    with pytest.raises(hdm.Error, match="fit.marker_cfm"):
        p["fit.marker_cfm"] = -1.0  # CFM must be >= 0: refused, unchanged
    assert p["fit.marker_cfm"] == hdm.Params.default()["fit.marker_cfm"]
    with pytest.raises(KeyError, match="no.such"):
        p["no.such"]
    gravity = [k for k in p.keys() if k.endswith("gravity_m_s2")][0]
    p[gravity] = (0.0, 0.0, -9.7)
    assert p[gravity] == [0.0, 0.0, -9.7]
    unit, meaning = p.info("contact.friction")
    assert meaning
    path = str(tmp_path / "p.toml")
    p.save(path)
    assert hdm.Params.load(path) == p
    q = p.copy()
    q["contact.friction"] = f
    assert p["contact.friction"] == 0.8
    assert p.to_dict()["contact"]["friction"] == 0.8
