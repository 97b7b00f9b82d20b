"""hdm.LiveAnalyzer: hdm stream's live analysis in-process gives the CLI stream's records exactly."""

import json

import numpy as np
import pytest

import hdm
from conftest import run_hdm


def test_live_analyzer_equals_hdm_stream(tmp_path, hdm_exe, cmu_path, cmu_trial):
    out = tmp_path / "stream.jsonl"
    r = run_hdm(hdm_exe, "stream", "--mass", "70", "--in", f"replay:{cmu_path}?fast", "--queue", "1000", "--out", f"jsonl:{out}")
    assert r.returncode == 0, r.stderr
    cli = [json.loads(line) for line in out.read_text().splitlines() if '"type":"frame"' in line]
    live = hdm.LiveAnalyzer(hdm.Model.default(mass_kg=70), cmu_trial.labels, cmu_trial.rate_hz)
    # The wire carries float32 metres: the same rounding here.
    markers = cmu_trial.markers.astype(np.float32).astype(np.float64)
    records = [live.push(markers[k]) for k in range(cmu_trial.frames)] + live.flush()
    assert len(records) == len(cli) == cmu_trial.frames
    for a, b in zip(records, cli):
        assert a["frame"] == b["frame"]
        assert a["q"].tolist() == b["q"]
        assert a["tau"].tolist() == b["tau"]
        assert a["total_positive_work_j"] == b["total_positive_work_j"]
    assert records[0]["has_dynamics"] is False and records[-1]["has_dynamics"] is True
    assert live.gaps == 0


def test_live_analyzer_delay_and_errors(cmu_trial):
    live = hdm.LiveAnalyzer(hdm.Model.default(), cmu_trial.labels, cmu_trial.rate_hz, delay_frames=2)
    assert live.push(cmu_trial.markers[0]) is None and live.push(cmu_trial.markers[1]) is None
    assert live.push(cmu_trial.markers[2])["frame"] == 0
    assert len(live.flush()) == 2
    with pytest.raises(hdm.InputError, match=r"\(41, 3\)"):
        live.push(np.zeros((3, 3)))
    with pytest.raises(hdm.Error, match="delay"):
        hdm.LiveAnalyzer(hdm.Model.default(), cmu_trial.labels, 120, delay_frames=-1)
