"""Files from Python: ``SimResult.to_mcap`` and the report's writes follow the
output rules of ``fullcar run -o`` (devices, FIFOs and symlinks are never
replaced, read-only and foreign files are refused), and every loader reads
only regular files of bounded size (a FIFO is refused without blocking).

Devices are private ``mknod`` copies in ``tmp_path``, never the real ``/dev``
entries.
"""

import os
import stat
import subprocess
import threading

import pytest

import fullcar
from fullcar.report.common import write_atomic, write_bytes

SHORT = """name = "short"
[road]
kind = "bump"
height_m = 0.05
start_s = 0.1
width_s = 0.1
speed_mps = 10.0
[controller]
kind = "passive"
[sim]
duration_s = 0.3
log_rate_hz = 50.0
"""


@pytest.fixture(scope="module")
def run():
    return fullcar.simulate("single-bump-up")


def private_null(path):
    """A private copy of the null device at ``path``, or a skip where mknod is not permitted."""
    try:
        os.mknod(path, 0o666 | stat.S_IFCHR, os.makedev(1, 3))
        os.chmod(path, 0o666)
        with open(path, "wb"):
            pass
    except (PermissionError, OSError) as e:
        pytest.skip(f"mknod of a null device is not permitted here: {e}")
    return path


def in_thread(f, timeout=30):
    """The result (or exception) of ``f()``, failing if it blocks longer than ``timeout``."""
    box = {}

    def target():
        try:
            box["value"] = f()
        except BaseException as e:  # noqa: BLE001 - handed back to the test
            box["error"] = e

    t = threading.Thread(target=target, daemon=True)
    t.start()
    t.join(timeout)
    assert not t.is_alive(), f"blocked for more than {timeout} s"
    if "error" in box:
        raise box["error"]
    return box.get("value")


def test_to_mcap_into_a_private_null_device_leaves_it_a_device(run, tmp_path):
    dev = private_null(str(tmp_path / "null"))
    run.to_mcap(dev, log_rate_hz=10)
    assert stat.S_ISCHR(os.lstat(dev).st_mode), "the device was replaced by a regular file"
    assert [p for p in os.listdir(tmp_path) if ".fullcar-tmp-" in p] == []


def test_to_mcap_through_a_symlink_writes_its_target(run, tmp_path):
    (tmp_path / "real").mkdir()
    link = tmp_path / "link.mcap"
    os.symlink("real/run.mcap", link)
    run.to_mcap(link, log_rate_hz=10)
    assert os.path.islink(link)
    data = (tmp_path / "real" / "run.mcap").read_bytes()
    assert data[1:5] == b"MCAP"
    log = fullcar.read_mcap(link, topics=["/body"])
    assert len(log["/body"]["heave"]) > 0


def test_to_mcap_into_a_fifo_streams_to_its_reader(run, tmp_path):
    fifo = str(tmp_path / "pipe")
    os.mkfifo(fifo)
    with pytest.raises(fullcar.FullcarError, match="a FIFO that no process reads"):
        in_thread(lambda: run.to_mcap(fifo, log_rate_hz=10))
    # A read-write descriptor keeps a writer until the write is done, so the reader sees its end only then.
    hold = os.open(fifo, os.O_RDWR)
    reader = os.open(fifo, os.O_RDONLY)
    chunks = []
    t = threading.Thread(target=lambda: chunks.extend(iter(lambda: os.read(reader, 1 << 16), b"")), daemon=True)
    t.start()
    in_thread(lambda: run.to_mcap(fifo, log_rate_hz=10))
    os.close(hold)
    t.join(30)
    os.close(reader)
    data = b"".join(chunks)
    assert data[1:5] == b"MCAP" and data.endswith(b"MCAP0\r\n")
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)


def test_to_mcap_refuses_read_only_files_directories_and_the_scenario(run, tmp_path):
    ro = tmp_path / "ro.mcap"
    ro.write_text("keep")
    ro.chmod(0o444)
    with pytest.raises(ValueError, match="may not write it in place: mode 444"):
        run.to_mcap(ro)
    assert ro.read_text() == "keep"
    with pytest.raises(ValueError, match="it is a directory"):
        run.to_mcap(tmp_path)
    scen = tmp_path / "s.toml"
    scen.write_text(SHORT)
    r = fullcar.simulate(str(scen))
    with pytest.raises(ValueError, match="it is the scenario file"):
        r.to_mcap(scen)
    assert scen.read_text() == SHORT


def test_report_writes_follow_the_same_rules(tmp_path):
    dev = private_null(str(tmp_path / "null"))
    write_bytes(dev, b"x" * 1000)
    assert stat.S_ISCHR(os.lstat(dev).st_mode)
    (tmp_path / "real.md").write_text("old")
    os.symlink("real.md", tmp_path / "reproduction.md")
    write_atomic(tmp_path / "reproduction.md", "new")
    assert os.path.islink(tmp_path / "reproduction.md")
    assert (tmp_path / "real.md").read_text() == "new"
    ro = tmp_path / "ro.md"
    ro.write_text("keep")
    ro.chmod(0o444)
    with pytest.raises(ValueError, match="may not write it in place"):
        write_atomic(ro, "x")
    assert ro.read_text() == "keep"


def test_loaders_refuse_fifos_without_blocking_and_oversize_files(tmp_path):
    fifo = str(tmp_path / "s.toml")
    os.mkfifo(fifo)
    with pytest.raises(ValueError, match="is a FIFO, not a regular file"):
        in_thread(lambda: fullcar.simulate(fifo))
    with pytest.raises(ValueError, match="is a FIFO, not a regular file"):
        in_thread(lambda: fullcar.vehicle_params(fifo))
    with pytest.raises(ValueError, match="is a FIFO, not a regular file"):
        in_thread(lambda: fullcar.read_mcap(fifo))
    road = tmp_path / "road.toml"
    os.mkfifo(tmp_path / "road.csv")
    road.write_text('[road]\nkind = "csv"\npath = "road.csv"\nspeed_mps = 10.0\n')
    with pytest.raises(ValueError, match="road.csv: is a FIFO"):
        in_thread(lambda: fullcar.simulate(str(road)))
    big = tmp_path / "big.toml"
    with open(big, "wb") as f:
        f.truncate(4 * 1024 * 1024 + 1)  # sparse: refused from its size, nothing read
    with pytest.raises(ValueError, match="more than the 4 MiB"):
        fullcar.simulate(str(big))
    big_mcap = tmp_path / "big.mcap"
    with open(big_mcap, "wb") as f:
        f.truncate(4 * 1024 ** 3 + 1)
    with pytest.raises(ValueError, match="more than the 4 GiB"):
        fullcar.read_mcap(big_mcap)


def test_a_cli_output_that_is_a_private_null_device_stays_a_device(tmp_path):
    exe = os.environ.get("FULLCAR_BIN")
    if not exe:
        pytest.skip("FULLCAR_BIN not set (scripts/test.sh sets it)")
    dev = private_null(str(tmp_path / "null"))
    subprocess.run([exe, "run", "single-bump-up", "-o", dev, "--summary-json", dev, "-q"], check=True)
    assert stat.S_ISCHR(os.lstat(dev).st_mode)
