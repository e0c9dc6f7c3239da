"""DataFlash reading: minirotor's vectorised decoder against pymavlink's message loop.

The usual way to get time histories out of a ``.bin`` log is ``pymavlink``'s ``recv_match`` loop, one
Python object per message.  minirotor lets pymavlink index the log once, then decodes every message of a
type with one numpy structured view.  Both extract the same fields (SIDD.Gx and RATE.ROut with their time
stamps) from a simulated 400 Hz SystemID flight (two 47 s tests, 83 000 messages); the values must agree
exactly.  Run: ``python benchmarks/bench_dataflash.py``.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from pymavlink import DFReader

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from minirotor.flight.dataflash import open_dataflash  # noqa: E402
from minirotor.flight.sysid_log import write_sysid_log  # noqa: E402


def ours(path: Path) -> dict[str, np.ndarray]:
    log = open_dataflash(path)
    t_s, gx, *_ = log.field("SIDD.Gx", unit="deg/s")
    t_r, rout, *_ = log.field("RATE.ROut", unit="1")
    return {"t_s": t_s, "gx": gx, "t_r": t_r, "rout": rout}


def pymavlink_loop(path: Path) -> dict[str, np.ndarray]:
    reader = DFReader.DFReader_binary(str(path), zero_time_base=True)
    out: dict[str, list[float]] = {"t_s": [], "gx": [], "t_r": [], "rout": []}
    while (m := reader.recv_match(type=["SIDD", "RATE"])) is not None:
        if m.get_type() == "SIDD":
            out["t_s"].append(m.TimeUS * 1e-6)
            out["gx"].append(np.deg2rad(m.Gx))
        else:
            out["t_r"].append(m.TimeUS * 1e-6)
            out["rout"].append(m.ROut)
    return {k: np.asarray(v) for k, v in out.items()}


def best(fn, path: Path, repeat: int = 3) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn(path)
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "sysid.bin"
        write_sysid_log(path, np.random.default_rng(1))
        a, b = ours(path), pymavlink_loop(path)
        for key in a:
            np.testing.assert_allclose(a[key], b[key], rtol=1e-12, atol=0)
        print(f"agreement: {sum(v.size for v in a.values())} values identical (rtol 1e-12)")
        t_ours, t_ref = best(ours, path), best(pymavlink_loop, path)
        print(
            f"{path.stat().st_size / 1e6:.1f} MB log: minirotor {1e3 * t_ours:7.1f} ms   "
            f"pymavlink recv_match loop {1e3 * t_ref:7.1f} ms   ratio {t_ref / t_ours:5.1f}x"
        )


if __name__ == "__main__":
    main()
