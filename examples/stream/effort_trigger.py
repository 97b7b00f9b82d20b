"""Fire when the arms' work over a sliding window passes a threshold: the pattern of an
effort-contingent VR experiment (the paper's reaching and tracing tasks).

    hdm stream --model subject.toml --in udp://0.0.0.0:9870 --out zmq+tcp://127.0.0.1:9871 &
    python3 examples/stream/effort_trigger.py zmq+tcp://127.0.0.1:9871 --window 1.0 --threshold 5

It subscribes to hdm stream's records (docs/stream.md), keeps the positive work of the shoulder, elbow
and wrist joints (cumulative, `work_positive_j`) over the last `window` seconds of capture time, and
prints a trigger line (where an experiment would change its stimulus) when it passes `threshold` J,
then waits `refractory` seconds before it can fire again.
"""
import argparse
import collections
import json
import sys
import time

import zmq

ARM = ("shoulder", "elbow", "wrist")


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("source", help="hdm stream's --out zmq+tcp://HOST:PORT")
    p.add_argument("--window", type=float, default=1.0, help="sliding window (s)")
    p.add_argument("--threshold", type=float, default=5.0, help="arm work over the window that fires (J)")
    p.add_argument("--refractory", type=float, default=1.0, help="quiet time after a trigger (s)")
    p.add_argument("--max-triggers", type=int, default=0, help="stop after this many (0: never)")
    p.add_argument("--timeout", type=float, default=0.0, help="stop when no record comes for this long (s; 0: never)")
    a = p.parse_args()

    sub = zmq.Context().socket(zmq.SUB)
    sub.setsockopt_string(zmq.SUBSCRIBE, "")
    sub.connect("tcp://" + a.source.split("://", 1)[1])
    arm = []
    history = collections.deque()  # (capture time s, cumulative arm work J)
    last_fire = -1e9
    fired = 0
    while True:
        if a.timeout and not sub.poll(int(1000 * a.timeout)):
            print(f"no record for {a.timeout} s; {fired} triggers", file=sys.stderr)
            return 0
        record = json.loads(sub.recv())
        if record["type"] == "header":  # at the start and once a second: the names
            arm = [i for i, name in enumerate(record["joint_names"]) if name.startswith(ARM)]
            continue
        if not arm:
            continue  # joined before the first header came
        t = record["capture_time_us"] * 1e-6
        work = sum(record["work_positive_j"][i] for i in arm)
        if history and (work < history[-1][1] or t < history[-1][0]):
            history.clear()  # the stream started again: its work counts from zero
        history.append((t, work))
        while history and history[0][0] < t - a.window:
            history.popleft()
        in_window = work - history[0][1]
        if in_window > a.threshold and t - last_fire >= a.refractory:
            last_fire = t
            fired += 1
            latency_ms = (time.monotonic_ns() // 1000 - record["publish_time_us"]) / 1000
            print(f"trigger {fired} at frame {record['frame']} (t = {t:.3f} s): arm work {in_window:.2f} J over the last {a.window} s "
                  f"(record {latency_ms:.2f} ms old)", flush=True)
            if a.max_triggers and fired >= a.max_triggers:
                return 0


if __name__ == "__main__":
    sys.exit(main())
