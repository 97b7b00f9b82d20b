"""The GIL is released while hdm computes: threads run trials in parallel, with the results of a
sequential run."""

import concurrent.futures
import threading
import time

import numpy as np

import hdm


def fit_once(model, trial):
    return hdm.fit(model, trial, last=239)


def test_the_gil_is_released_during_a_fit(cmu_trial):
    model = hdm.Model.default()
    done = threading.Event()
    ticks = 0

    def work():
        fit_once(model, cmu_trial)
        done.set()

    t = threading.Thread(target=work)
    t.start()
    while not done.is_set():
        ticks += 1  # runs only while the fit has let go of the GIL
        time.sleep(0.001)
    t.join()
    # A fit that held the GIL would let this loop run once or twice at most.
    assert ticks > 20, ticks


def test_threads_give_the_sequential_results_and_a_speed_up(cmu_trial):
    model = hdm.Model.default()
    t0 = time.perf_counter()
    sequential = [fit_once(model, cmu_trial) for _ in range(4)]
    t_seq = time.perf_counter() - t0
    t0 = time.perf_counter()
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        parallel = list(pool.map(lambda _: fit_once(model, cmu_trial), range(4)))
    t_par = time.perf_counter() - t0
    for a, b in zip(sequential, parallel):
        assert np.array_equal(a.q, b.q)
    # Printed, not asserted (a wall-clock ratio depends on what else the machine runs).
    print(f"4 fits of 240 frames: sequential {t_seq:.2f} s, 2 threads {t_par:.2f} s, speed-up {t_seq / t_par:.2f}x")


def test_parallel_analyses_and_solvers_in_threads(cmu_trial):
    model = hdm.Model.default()

    def loop(n):
        fitter = hdm.PoseFitter(model, cmu_trial.labels, cmu_trial.rate_hz)
        q = [fitter.start(cmu_trial.markers[0]).q]
        for k in range(1, n):
            q.append(fitter.step(cmu_trial.markers[k]).q)
        return np.array(q)

    with concurrent.futures.ThreadPoolExecutor(max_workers=3) as pool:
        results = list(pool.map(loop, [60, 60, 60]))
    assert np.array_equal(results[0], results[1]) and np.array_equal(results[1], results[2])


def test_ctrl_c_interrupts_a_long_call(cmu_trial):
    import _thread

    timer = threading.Timer(0.3, _thread.interrupt_main)
    timer.start()
    try:
        hdm.analyze(cmu_trial, mass_kg=70)
    except KeyboardInterrupt:
        interrupted = True
    else:
        interrupted = False
    finally:
        timer.cancel()
    assert interrupted
    # The module is still usable afterwards.
    assert hdm.fit(hdm.Model.default(), cmu_trial, last=5).frames == 6
