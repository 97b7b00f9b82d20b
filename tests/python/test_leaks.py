"""No leaks over 1,000 calls: Python's own allocations (tracemalloc) and the process's RSS."""

import gc
import tracemalloc

import numpy as np

import hdm


def rss_kb() -> int:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise AssertionError("no VmRSS in /proc/self/status")


def calls(trial, model, fitter, i):
    t = hdm.Trial.from_arrays(trial.markers[:5], trial.labels, trial.rate_hz)
    _ = t.markers.sum()
    p = hdm.Params.default()
    p["contact.friction"] = 0.5 + (i % 10) * 0.01
    _ = p.to_dict()
    frame = fitter.step(trial.markers[1 + i % 100])
    _ = frame.q, frame.distance, frame.model_markers
    pose = model.pose(frame.q)
    _ = model.forward_kinematics(pose.q)
    try:
        hdm.Trial.from_arrays(np.zeros((2, 3, 3)), ["a"], 10)
    except hdm.InputError:
        pass


def test_no_leak_over_1000_calls(cmu_trial):
    model = hdm.Model.default()
    fitter = hdm.PoseFitter(model, cmu_trial.labels, cmu_trial.rate_hz)
    fitter.start(cmu_trial.markers[0])
    for i in range(200):  # warm up: caches, the allocator's pools
        calls(cmu_trial, model, fitter, i)
    gc.collect()
    tracemalloc.start()
    before_py = tracemalloc.get_traced_memory()[0]
    before_rss = rss_kb()
    for i in range(1000):
        calls(cmu_trial, model, fitter, i)
    gc.collect()
    after_py = tracemalloc.get_traced_memory()[0]
    tracemalloc.stop()
    after_rss = rss_kb()
    grown_py = after_py - before_py
    grown_rss = after_rss - before_rss
    print(f"1000 calls: Python heap {grown_py} B, RSS {grown_rss} kB")
    # A leak of one 5-frame trial per call (5 x 41 x 3 doubles) would be 4.9 MB; of a frame's arrays, 1 MB.
    assert grown_py < 100_000, grown_py
    assert grown_rss < 2_000, grown_rss
