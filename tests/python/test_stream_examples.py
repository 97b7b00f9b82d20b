"""examples/stream: the 30-line Python sender into hdm stream over UDP, and the effort trigger on
hdm stream's ZeroMQ records (loopback only, bounded in time)."""

import json
import os
import pathlib
import socket
import subprocess
import sys
import time

SOURCE = pathlib.Path(os.environ.get("HDM_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
EXAMPLES = SOURCE / "examples" / "stream"
WALK = str(SOURCE / "data" / "trials" / "cmu-02_01-walk.c3d")


def free_port(kind=socket.SOCK_DGRAM) -> int:
    with socket.socket(socket.AF_INET, kind) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_python_sender_into_hdm_stream(tmp_path, hdm_exe):
    port = free_port()
    out = tmp_path / "out.jsonl"
    stream = subprocess.Popen([hdm_exe, "stream", "--mass", "70", "--rate", "120", "--in", f"udp://127.0.0.1:{port}", "--out",
                               f"jsonl:{out}", "--idle-timeout", "2"], stderr=subprocess.PIPE, text=True)
    time.sleep(0.5)
    send = subprocess.run([sys.executable, str(EXAMPLES / "send_trial.py"), WALK, f"udp://127.0.0.1:{port}", "--frames", "120"],
                          capture_output=True, text=True, timeout=60)
    assert send.returncode == 0, send.stderr
    _, err = stream.communicate(timeout=60)
    assert stream.returncode == 0, err
    records = [json.loads(line) for line in out.read_text().splitlines()]
    assert records[0]["type"] == "header" and len(records) == 121, err
    assert [r["frame"] for r in records[1:]] == list(range(120))


def test_effort_trigger_fires_on_arm_work(tmp_path, hdm_exe):
    port = free_port(socket.SOCK_STREAM)
    trigger = subprocess.Popen([sys.executable, str(EXAMPLES / "effort_trigger.py"), f"zmq+tcp://127.0.0.1:{port}", "--window", "1",
                                "--threshold", "2", "--max-triggers", "1", "--timeout", "15"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    stream = subprocess.Popen([hdm_exe, "stream", "--mass", "70", "--in", f"replay:{WALK}?loop", "--out", f"zmq+tcp://127.0.0.1:{port}",
                               "--max-frames", "480"], stderr=subprocess.PIPE, text=True)
    out, err = trigger.communicate(timeout=60)
    stream.communicate(timeout=60)
    assert trigger.returncode == 0, err
    assert "trigger 1 at frame" in out, out + err
