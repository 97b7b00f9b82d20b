"""A per-frame loop, as a live experiment runs it: fit each frame, step inverse dynamics, print joint power.

    python3 examples/python/live_power.py [TRIAL.c3d] [--model subject.toml] [--frames N]

The frames come from a file here, one at a time, as a marker stream would deliver them. Everything is
causal: each frame's pose and torques depend only on the frames before it (no filter, no look-ahead;
the pelvis velocity is the backward difference).
"""

import argparse
import pathlib
import time

import numpy as np

import hdm

HERE = pathlib.Path(__file__).resolve().parent
DEFAULT_TRIAL = HERE.parents[1] / "data" / "trials" / "cmu-02_01-walk.c3d"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("trial", nargs="?", default=str(DEFAULT_TRIAL))
    parser.add_argument("--model", help="a subject model (hdm calibrate -o subject.toml); default: the default body at 70 kg")
    parser.add_argument("--frames", type=int, default=240, help="frames to process")
    parser.add_argument("--every", type=int, default=24, help="print every N frames")
    args = parser.parse_args()

    trial = hdm.read(args.trial)
    model = hdm.Model.load(args.model) if args.model else hdm.Model.default(mass_kg=70)
    fitter = hdm.PoseFitter(model, trial.labels, trial.rate_hz)
    solver = hdm.InverseDynamicsSolver(model)  # the default support: distributed
    joints = model.joints
    show = [j for j in ("hip_l", "knee_l", "ankle_l", "hip_r", "knee_r", "ankle_r") if j in joints]
    work = np.zeros(len(joints))
    dt = 1.0 / trial.rate_hz

    previous = fitter.start(trial.markers[0]).pose
    current = fitter.step(trial.markers[1]).pose
    solver.start(previous, current, trial.rate_hz)
    print("frame  " + "  ".join(f"{j:>8s}" for j in show) + "   (joint power, W)   positive work so far (J)")
    t0 = time.perf_counter()
    n = min(args.frames, trial.frames)
    for k in range(2, n):
        pose = fitter.step(trial.markers[k]).pose  # the frame that just arrived
        frame = solver.step(pose)  # torques of the step into it
        power = frame.joint_power
        work += np.clip(power, 0, None) * dt
        if k % args.every == 0:
            print(f"{k:5d}  " + "  ".join(f"{power[joints.index(j)]:8.1f}" for j in show) + f"   {work.sum():8.1f}")
    per_frame_ms = 1000 * (time.perf_counter() - t0) / max(n - 2, 1)
    print(f"{n - 2} frames, {per_frame_ms:.2f} ms a frame (fit + inverse dynamics)")


if __name__ == "__main__":
    main()
