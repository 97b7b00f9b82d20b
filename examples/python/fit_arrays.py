"""Fit a trial made from numpy arrays: a known motion of the model's own markers, recovered.

    python3 examples/python/fit_arrays.py

The markers are the default model's, placed by forward kinematics of a motion defined here (knees and
elbows bending, the pelvis walking forward), with 1 mm of noise. The fit never sees the angles; the
script prints how far the fitted ones are from them.
"""

import numpy as np

import hdm


def main() -> None:
    model = hdm.Model.default(mass_kg=70)
    rate = 120.0
    frames = 240
    t = np.arange(frames) / rate
    names = model.dof_names
    truth = np.zeros((frames, model.dof_count))
    bend = 0.5 * (1 - np.cos(2 * np.pi * t))  # 0 .. 1 once a second
    for side in ("l", "r"):
        truth[:, names.index(f"knee_flexion_{side}")] = 0.8 * bend
        truth[:, names.index(f"elbow_flexion_{side}")] = 1.0 * bend
    ref = model.reference_pose()
    rng = np.random.default_rng(1)
    markers = np.empty((frames, len(model.markers), 3))
    for k in range(frames):
        pose = model.pose(truth[k], ref.root_position + np.array([0.0, 0.5 * t[k], 0.0]), ref.root_orientation)
        markers[k] = model.marker_positions(pose) + rng.normal(scale=0.001, size=(len(model.markers), 3))
    trial = hdm.Trial.from_arrays(markers, model.markers, rate)

    track = hdm.fit(model, trial, contacts=False)
    assert track.marker_rms_m is not None  # a fitted track has the marker figures
    err = track.q - truth
    rms_deg = np.degrees(np.sqrt(np.mean(err**2, axis=0)))
    print(f"{trial.frames} frames of {len(trial.labels)} markers: marker RMS {1000 * track.marker_rms_m:.2f} mm")
    for dof in ("knee_flexion_l", "knee_flexion_r", "elbow_flexion_l", "elbow_flexion_r"):
        print(f"  {dof:18s} RMS error {rms_deg[names.index(dof)]:.2f} deg")
    print(f"  every DOF: median RMS error {np.median(rms_deg):.2f} deg, largest {rms_deg.max():.2f} deg ({names[int(rms_deg.argmax())]})")


if __name__ == "__main__":
    main()
