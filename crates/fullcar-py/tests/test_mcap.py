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


def test_simresult_round_trip_through_mcap(tmp_path):
    import numpy as np

    import fullcar

    r = fullcar.simulate("double-bump-up", controller="lqr")
    p = tmp_path / "r.mcap"
    r.to_mcap(p)
    log = fullcar.read_mcap(p)
    assert {"/road", "/body", "/corners", "/actuator", "/controller", "/outputs", "/tf", "/scene"} <= set(log)
    found = {}
    for topic, fields in log.items():
        for name, values in fields.items():
            if name in r.signals:
                found[name] = values
    assert set(found) == set(r.signals), set(r.signals) ^ set(found)
    for name, values in found.items():
        # JSON numbers are written with shortest round-trip formatting: exact.
        assert np.array_equal(values, r.signals[name]), name
    assert np.array_equal(log["/body"]["time_s"], r.time)
    assert len(log["/tf"]["messages"]) == len(r.time)
    meta = fullcar.mcap_metadata(p)
    assert meta["scenario"]["controller"] == "lqr"
    # The summary recomputed from the signals is the engine's summary.
    assert float(meta["summary"]["heave_accel.wk_rms"]) == r.metrics["heave_accel"]["wk_rms"]


def test_to_mcap_decimates_and_reads_with_the_mcap_package(tmp_path):
    import fullcar

    r = fullcar.simulate("single-bump-up")
    p = tmp_path / "r.mcap"
    r.to_mcap(p, log_rate_hz=100)
    with open(p, "rb") as f:
        n = sum(1 for _s, c, _m in mcap_reader.make_reader(f).iter_messages() if c.topic == "/body")
    assert n == (len(r.time) - 1) // 10 + 1
    log = fullcar.read_mcap(p, topics=["/body"])
    assert set(log) == {"/body"}
    assert (log["/body"]["heave"] == r.signals["heave"][::10]).all()


def test_mcap_errors_are_value_errors(tmp_path):
    import numpy as np

    import fullcar

    bad = tmp_path / "not.mcap"
    bad.write_bytes(b"this is not an mcap file")
    with pytest.raises(ValueError):
        fullcar.read_mcap(bad)
    with pytest.raises(ValueError):
        fullcar.read_mcap(tmp_path / "missing.mcap")
    r = fullcar.simulate("single-bump-up")
    r.signals["heave"] = r.signals["heave"].copy()
    r.signals["heave"][3] = np.nan
    with pytest.raises(ValueError, match="finite"):
        r.to_mcap(tmp_path / "nan.mcap")
    del r.signals["heave"]
    with pytest.raises(ValueError, match="heave"):
        r.to_mcap(tmp_path / "missing-signal.mcap")
    assert not list(tmp_path.glob("*nan*")) and not list(tmp_path.glob("missing-signal*"))
    with pytest.raises(ValueError):
        fullcar.SimResult("x", "lqr", r.time, {}, {}).to_mcap(tmp_path / "nosource.mcap")


def test_tf_and_scene_messages_validate_against_foxglove_schemas(tmp_path):
    """Every `/tf` and `/scene` message validates against the schema the log
    carries, and that schema is Foxglove's published one (vendored unchanged:
    its `$comment` names the generator)."""
    jsonschema = pytest.importorskip("jsonschema")
    import fullcar

    r = fullcar.simulate("single-bump-up", controller="passive")
    p = tmp_path / "r.mcap"
    r.to_mcap(p, log_rate_hz=20)
    checked = {}
    with open(p, "rb") as f:
        for schema, channel, message in mcap_reader.make_reader(f).iter_messages():
            if channel.topic not in ("/tf", "/scene"):
                continue
            s = json.loads(schema.data)
            assert s["$comment"] == "Generated by https://github.com/foxglove/foxglove-sdk"
            assert s["title"] == schema.name
            validator = checked.get(channel.topic) or jsonschema.validators.validator_for(s)(s)
            checked[channel.topic] = validator
            validator.validate(json.loads(message.data))
    assert set(checked) == {"/tf", "/scene"}
