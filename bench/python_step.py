"""Binding overhead of the per-frame solvers: the same loop from Python and from C++, in one process.

    PYTHONPATH=build/python python3 bench/python_step.py [--frames N] [--repeats R]

For PoseFitter.step and InverseDynamicsSolver.step it times a Python loop over the CMU walk's frames
and the library's own C++ loop over the same frames (hdm._hdm._cpp_*_loop_seconds, no Python between
steps), best of R runs each, interleaved, and prints frames per second and the ratio.
"""

import argparse
import pathlib
import time

import hdm
from hdm import _hdm

TRIAL = pathlib.Path(__file__).resolve().parents[1] / "data" / "trials" / "cmu-02_01-walk.c3d"


def python_fit(model, trial, frames):
    fitter = hdm.PoseFitter(model, trial.labels, trial.rate_hz)
    markers = trial.markers
    fitter.start(markers[0])
    t0 = time.perf_counter()
    for k in range(1, frames):
        fitter.step(markers[k])
    return time.perf_counter() - t0


def python_id(model, track, steps):
    poses = [track.pose(k) for k in range(steps + 1)]
    velocities = [track.pelvis_velocity(k + 1) for k in range(steps)]
    solver = hdm.InverseDynamicsSolver(model)
    solver.start(poses[0], poses[1], track.rate_hz)
    t0 = time.perf_counter()
    for k in range(steps):
        v, w = velocities[k]
        solver.step(poses[k + 1], v, w)
    return time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--frames", type=int, default=342)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    trial = hdm.read(str(TRIAL))
    frames = min(args.frames, trial.frames)
    model = hdm.Model.default(mass_kg=70)
    track = hdm.fit(model, trial)
    steps = frames - 1
    rows = []
    best = {"fit_py": 1e9, "fit_cpp": 1e9, "id_py": 1e9, "id_cpp": 1e9}
    for _ in range(args.repeats):
        best["fit_py"] = min(best["fit_py"], python_fit(model, trial, frames))
        best["fit_cpp"] = min(best["fit_cpp"], _hdm._cpp_fit_loop_seconds(model, trial, frames=frames))
        best["id_py"] = min(best["id_py"], python_id(model, track, steps))
        best["id_cpp"] = min(best["id_cpp"], _hdm._cpp_id_loop_seconds(model, track, steps=steps))
    for name, n in (("PoseFitter.step", frames - 1), ("InverseDynamicsSolver.step", steps)):
        key = "fit" if name.startswith("Pose") else "id"
        py, cpp = best[key + "_py"], best[key + "_cpp"]
        rows.append((name, n / cpp, n / py, 1e6 * (py - cpp) / n, py / cpp))
    print(f"{'step':28s} {'C++ fps':>10s} {'Python fps':>11s} {'overhead/step':>14s} {'Python/C++':>11s}")
    for name, fc, fp, us, ratio in rows:
        print(f"{name:28s} {fc:10.0f} {fp:11.0f} {us:11.1f} us {ratio:11.3f}")


if __name__ == "__main__":
    main()
