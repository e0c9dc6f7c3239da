"""A log with a filler tail (power loss): time and peak memory against the unpadded log.

Builds a simulated 400 Hz SystemID log (minirotor.flight.sysid_log), pads copies with 8 MiB and 200 MiB of
zeros (sparse files), 200 MiB of 0xFF (erased NAND flash) and of 0x01, and opens each in a fresh
subprocess (``open_dataflash`` and ``message_table``, what ``minirotor inspect`` does), reporting wall time
and the peak resident memory (``VmHWM``).  With ``MINIROTOR_REAL_DATA`` set, the real PX4 log
``px4_s250_quad_flight.ulg`` padded with 200 MiB of 0xFF is opened too (``open_ulog``).  A second column
times one read of the file (``cat > /dev/null``), the "one scan of the padding" of issue 11.
Run: ``python benchmarks/bench_padded_log.py``.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from minirotor.flight.sysid_log import write_sysid_log  # noqa: E402

PROBE = """
import resource, sys, time, warnings
warnings.simplefilter("ignore")
t = time.perf_counter()
from minirotor.flight.dataflash import message_table, open_dataflash
t0 = time.perf_counter()
log = open_dataflash(sys.argv[1]); message_table(log)
hwm = next(int(line.split()[1]) for line in open("/proc/self/status") if line.startswith("VmHWM:"))
print(f"{time.perf_counter() - t0:.3f} {hwm // 1024}")
"""


PROBE_ULOG = PROBE.replace("from minirotor.flight.dataflash import message_table, open_dataflash",
                           "from minirotor.flight.ulog import open_ulog").replace(
    "log = open_dataflash(sys.argv[1]); message_table(log)", "log = open_ulog(sys.argv[1])")


def measure(path: Path, probe: str = PROBE) -> tuple[float, int]:
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    out = subprocess.run([sys.executable, "-c", probe, str(path)], env=env, capture_output=True, text=True,
                         check=True).stdout.split()
    return float(out[0]), int(out[1])


def pad(src: Path, dst: Path, filler: int, mib: int) -> Path:
    """``src`` followed by ``mib`` MiB of the byte ``filler`` (written out: only zeros can be sparse)."""
    block = bytes([filler]) * (1 << 20)
    with dst.open("wb") as f:
        f.write(src.read_bytes())
        for _ in range(mib):
            f.write(block)
    return dst


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(tmp) / "sysid.bin"
        write_sysid_log(base, np.random.default_rng(0))
        rows = [("unpadded", base)]
        for mib in (8, 200):
            padded = Path(tmp) / f"pad{mib}.bin"
            padded.write_bytes(base.read_bytes())
            with padded.open("r+b") as f:
                f.truncate(base.stat().st_size + (mib << 20))
            rows.append((f"+{mib} MiB zeros", padded))
        for filler in (0xFF, 0x01):
            rows.append((f"+200 MiB {filler:#04x}", pad(base, Path(tmp) / f"pad{filler}.bin", filler, 200)))
        real = Path(os.environ.get("MINIROTOR_REAL_DATA", ROOT.parent / "shared" / "data" / "real"))
        ulog = real / "px4_s250_quad_flight.ulg"
        if ulog.is_file():
            rows.append(("ULog unpadded", ulog))
            rows.append(("ULog +200 MiB 0xff", pad(ulog, Path(tmp) / "pad.ulg", 0xFF, 200)))
        print(f"log {base.stat().st_size / 2**20:.2f} MiB")
        for label, path in rows:
            seconds, peak = measure(path, PROBE_ULOG if path.suffix == ".ulg" else PROBE)
            t0 = time.perf_counter()
            subprocess.run(["cat", str(path)], stdout=subprocess.DEVNULL, check=True)
            scan = time.perf_counter() - t0
            print(f"{label:>16}: {seconds:.3f} s, peak {peak} MB (one read of the file: {scan:.3f} s)")


if __name__ == "__main__":
    main()
