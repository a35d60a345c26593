"""An MCAP written by `fullcar run -o` reads back with the independent `mcap` package."""

import json
import os
import subprocess

import pytest

mcap_reader = pytest.importorskip("mcap.reader")


def test_cli_mcap_reads_back(tmp_path):
    exe = os.environ.get("FULLCAR_BIN")
    if not exe:
        pytest.skip("FULLCAR_BIN not set (scripts/test.sh sets it)")
    out = tmp_path / "run.mcap"
    summary = tmp_path / "s.json"
    subprocess.run([exe, "run", "single-bump-up", "-o", str(out), "--summary-json", str(summary), "-q"], check=True)
    metrics = json.loads(summary.read_text())["metrics"]
    counts, last, heave_peak = {}, {}, 0.0
    with open(out, "rb") as f:
        reader = mcap_reader.make_reader(f)
        meta = {m.name for m in reader.iter_metadata()}
        for schema, channel, message in reader.iter_messages():
            if schema.encoding == "jsonschema":
                s = json.loads(schema.data)
                assert s.get("type") == "object", schema.name
            topic = channel.topic
            counts[topic] = counts.get(topic, 0) + 1
            assert message.log_time > last.get(topic, -1), f"{topic}: log time not increasing"
            last[topic] = message.log_time
            if topic == "/body":
                heave_peak = max(heave_peak, abs(json.loads(message.data)["heave"]))
    # 8 s at 100 Hz, t = 0 included.
    for topic in ["/road", "/body", "/corners", "/actuator"]:
        assert counts[topic] == 801, (topic, counts)
    assert {"scenario", "vehicle", "summary"} <= meta
    # Logged at 100 Hz, so the logged peak is at most the full-rate one and close to it.
    assert heave_peak <= metrics["heave"]["peak_abs"] + 1e-15
    assert heave_peak >= 0.99 * metrics["heave"]["peak_abs"]
