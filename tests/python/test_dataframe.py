"""to_dataframe with pandas (optional: Debian python3-pandas): the same numbers, indexed by time."""

import numpy as np
import pandas as pd

import hdm


def test_dataframes_hold_the_arrays(cmu_analysis):
    track = cmu_analysis.track
    df = track.to_dataframe()
    assert isinstance(df, pd.DataFrame) and df.index.name == "time_s"
    assert list(df.columns[:48]) == track.dof_names and df.shape == (len(track), 48 + 7)
    assert np.array_equal(df[track.dof_names].to_numpy(), track.q)

    d = cmu_analysis.dynamics
    dd = d.to_dataframe()
    assert np.array_equal(dd.index.to_numpy(), d.time_s)
    assert np.array_equal(dd["knee_flexion_l_moment"].to_numpy(), d.tau[:, d.dof_names.index("knee_flexion_l")])
    foot = d.foot_names[0]
    assert np.array_equal(dd[f"{foot}_force_z"].to_numpy(), d.grf[0, :, 2])

    e = cmu_analysis.energetics
    de = e.to_dataframe()
    assert np.array_equal(de["total_power"].to_numpy(), e.total_power)
    assert np.array_equal(de["knee_l_power"].to_numpy(), e.joint_power[:, e.joint_names.index("knee_l")])

    a = cmu_analysis.to_dataframe()
    assert len(a) == len(d.time_s)
    assert np.array_equal(a["knee_flexion_l_angle"].to_numpy(), d.track.q[: len(d.time_s), d.dof_names.index("knee_flexion_l")])
    assert "knee_flexion_l_moment" in a and "total_power" in a
