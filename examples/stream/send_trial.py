"""Send marker frames to `hdm stream` in hdm's packet format (docs/stream.md): the bridge a lab writes
around its motion-capture SDK. Here the frames come from a C3D file; replace read_frames() with the
SDK's callback (Vicon DataStream, Qualisys RT, OptiTrack NatNet, PhaseSpace OWL).

    python3 examples/stream/send_trial.py TRIAL.c3d udp://127.0.0.1:9870 [--rate 120]
    python3 examples/stream/send_trial.py TRIAL.c3d zmq+tcp://127.0.0.1:9870
"""
import argparse, socket, struct, time

import hdm  # only to read the file; a live bridge needs no hdm


def labels_packet(labels):
    return b"HDMF" + bytes([1, 2, 0, 0]) + struct.pack("<I", len(labels)) + b"".join(l.encode() + b"\0" for l in labels)


def frame_packet(number, capture_us, markers):  # markers: n x 3 in metres, z up, NaN = missing
    head = b"HDMF" + bytes([1, 1, 0, 0]) + struct.pack("<QqI", number, capture_us, len(markers))
    return head + struct.pack(f"<{3 * len(markers)}f", *[float(c) for m in markers for c in m])


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("trial"), p.add_argument("to"), p.add_argument("--rate", type=float), p.add_argument("--frames", type=int)
    a = p.parse_args()
    trial = hdm.read(a.trial)
    rate = a.rate or trial.rate_hz
    host, port = a.to.split("://")[1].rsplit(":", 1)
    if a.to.startswith("udp://"):
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        send = lambda b: sock.sendto(b, (host, int(port)))
    else:
        import zmq
        pub = zmq.Context().socket(zmq.PUB)
        pub.bind(f"tcp://{host}:{port}")
        time.sleep(0.3)  # let subscribers connect
        send = pub.send
    send(labels_packet(trial.labels))
    start = time.perf_counter()
    for k in range(a.frames or trial.frames):
        time.sleep(max(0.0, start + k / rate - time.perf_counter()))
        send(frame_packet(k, int(1e6 * k / rate), trial.markers[k % trial.frames]))


if __name__ == "__main__":
    main()
