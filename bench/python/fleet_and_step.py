"""Benchmark of issue 12: 40 simulated flights evaluated serially and on a 2-worker local Dask
cluster, and the Python overhead of `Monitor.step` against the Rust core's own time per sample.

    pip install ./crates/aerofdi-py[dask]   # AEROFDI_PY_PROFILE does not apply: a release build
    python bench/python/fleet_and_step.py [OUT_DIR] [--flights 40]

Prints the seconds of each campaign (and checks that both give the same offline table) and the
nanoseconds per sample of `Monitor.step` from Python and of the core (Table 1's timing).
"""

import argparse
import time
from pathlib import Path

import pandas as pd

import aerofdi
from aerofdi import fleet

parser = argparse.ArgumentParser()
parser.add_argument("out", nargs="?", default="aerofdi-bench-python")
parser.add_argument("--flights", type=int, default=40)
args = parser.parse_args()
out = Path(args.out)

data = aerofdi.simulate(out / "data", seed=1, flights=args.flights + 5, train=5)
model = aerofdi.fit(data["config"], data["train"])
flights = data["validate"]
options = dict(sensors=["alpha", "beta", "tas"], amplitudes=20, onsets=5)

started = time.perf_counter()
serial = aerofdi.evaluate(model, flights, **options)
serial_s = time.perf_counter() - started

from dask.distributed import Client, LocalCluster  # noqa: E402

with LocalCluster(n_workers=2, threads_per_worker=1, processes=True) as cluster, Client(
    cluster
) as client:
    started = time.perf_counter()
    spread = fleet.evaluate(model, flights, client, **options)
    cluster_s = time.perf_counter() - started
pd.testing.assert_frame_equal(serial.offline, spread.offline, check_exact=False, rtol=1e-9)
print(f"{len(flights)} flights: serial {serial_s:.1f} s, 2-worker cluster {cluster_s:.1f} s")

frame = pd.read_csv(flights[0], float_precision="round_trip")
x = frame[model.sensors].to_numpy().tolist()
u = frame[model.inputs].to_numpy().tolist()
t = frame["time_s"].tolist()
monitor = model.monitor("rbe-tr")
started = time.perf_counter()
for k in range(len(t)):
    monitor.step(t[k], x[k], u[k])
step_ns = (time.perf_counter() - started) * 1e9 / len(t)
core = aerofdi.evaluate(model, flights[:1], sensors=["alpha"], amplitudes=2, online=False,
                        measure_time=True).table1
print(f"Monitor.step from Python: {step_ns:.0f} ns per sample; the core's load + isolate + "
      f"bank update (Table 1):")
print(core.to_string(index=False))
