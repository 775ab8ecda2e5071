"""Benchmark of issue 12: simulated flights evaluated (and the training flights fitted) in one
process and on a 2-worker local Dask cluster, and the Python overhead of `Monitor.step`.

    pip install './crates/aerofdi-py[dask]'        # a release build (the default of pip install)
    python bench/python/fleet_and_step.py [OUT_DIR] [--flights 40] [--amplitudes 20] [--onsets 5]

Prints the wall-clock seconds of each run (and checks that both give the same offline table and
the same model bytes) and the wall-clock nanoseconds per sample of `Monitor.step` called from
Python, with the cost of the call itself (a no-op loop over the same lists) and the time of the
same samples through `Monitor.run` (one call, the loop in Rust). The Rust core's own time per
sample is `cargo bench -p aerofdi-core --bench step -- --quick "n14_m6/monitor-step"` (the
simulated aircraft has n = 14 sensors and m = 6 inputs). Not part of any test suite.

The one-process runs use every core (the library's rayon pool); each cluster worker is limited
to one rayon thread (`RAYON_NUM_THREADS=1`), so that both use the 2 cores of the machine once.
"""

import argparse
import os
import time
from pathlib import Path

import pandas as pd
from dask.distributed import Client, LocalCluster

import aerofdi
from aerofdi import fleet


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("out", nargs="?", default="aerofdi-bench-python")
    parser.add_argument("--flights", type=int, default=40)
    parser.add_argument("--amplitudes", type=int, default=20)
    parser.add_argument("--onsets", type=int, default=5)
    args = parser.parse_args()
    out = Path(args.out)

    def timed(run):
        started = time.perf_counter()
        result = run()
        return result, time.perf_counter() - started

    data = aerofdi.simulate(out / "data", seed=1, flights=args.flights + 5, train=5)
    config, train, flights = data["config"], data["train"], data["validate"]
    samples = int(data["files"].samples[data["files"].role == "validate"].sum())
    print(f"{len(flights)} evaluation flights, {samples} samples; {len(train)} training flights; "
          f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.1f} at the start")
    model, fit_serial_s = timed(lambda: aerofdi.fit(config, train))
    options = dict(sensors=["alpha", "beta", "tas"], amplitudes=args.amplitudes, onsets=args.onsets)
    serial, serial_s = timed(lambda: aerofdi.evaluate(model, flights, **options))

    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
        env={"RAYON_NUM_THREADS": "1"},
    ) as cluster, Client(cluster) as client:
        client.submit(len, "warm-up").result()
        spread, cluster_s = timed(lambda: fleet.evaluate(model, flights, client, **options))
        spread_model, fit_cluster_s = timed(lambda: fleet.fit(config, train, client))
    pd.testing.assert_frame_equal(serial.offline, spread.offline, check_exact=False, rtol=1e-9)
    assert spread_model._native.to_json() == model._native.to_json(), "fleet.fit: other bytes"
    print(f"evaluate ({options}): one process {serial_s:.1f} s, 2-worker cluster {cluster_s:.1f} s")
    print(f"fit ({len(train)} flights): one process {fit_serial_s:.1f} s, "
          f"2-worker cluster {fit_cluster_s:.1f} s (same bytes)")

    frame = pd.read_csv(flights[0], float_precision="round_trip")
    x = frame[model.sensors].to_numpy().tolist()
    u = frame[model.inputs].to_numpy().tolist()
    t = frame["time_s"].tolist()
    rows = len(t)

    def per_sample(step):
        started = time.perf_counter()
        for k in range(rows):
            step(t[k], x[k], u[k])
        return (time.perf_counter() - started) * 1e9 / rows

    monitor = model.monitor("rbe-tr")
    step_ns = min(per_sample(model.monitor("rbe-tr").step) for _ in range(3))
    loop_ns = min(per_sample(lambda a, b, c: None) for _ in range(3))
    _, run_s = timed(lambda: monitor.run(flights[0]))
    print(f"Monitor.step from Python: {step_ns:.0f} ns per sample ({rows} samples, best of 3); "
          f"the Python loop and call alone: {loop_ns:.0f} ns; Monitor.run of the same flight "
          f"(read from CSV, loop in Rust): {run_s * 1e9 / rows:.0f} ns per sample")
    print(f"load average at the end {os.getloadavg()[0]:.1f}")


# Dask starts its workers by spawn: each re-imports this file as `__mp_main__`, which must not
# run the benchmark again.
if __name__ == "__main__":
    main()
