"""Fleet runs on a 2-worker Dask LocalCluster (processes): the same campaign and events as one
process."""

from __future__ import annotations

import pandas as pd
import pytest

import aerofdi
from aerofdi import fleet

distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    )
    with distributed.Client(cluster) as c:
        yield c
    cluster.close()


COUNTS = {
    "offline": ["method", "sensor", "amplitude", "fip_percent"],
    "online": ["method", "sensor", "amplitude", "isolated_percent", "wrong_percent"],
    "endtoend": ["method", "sensor", "amplitude", "onsets", "correct_percent", "wrong_percent",
                 "missed_percent"],
    "false_alarms": ["method", "detections", "declarations"],
    "min_amplitude": ["sensor", "method", "negative", "positive"],
}


def test_fleet_evaluate_equals_one_process(data, cli_model, faulty, client):
    _, dataset = data
    path, _ = faulty
    model = aerofdi.Model.load(cli_model)
    flights = list(dataset["validate"]) + [str(path)]
    options = dict(sensors=["alpha", "beta"], amplitudes=6, onsets=2)
    serial = aerofdi.evaluate(model, flights, **options)
    spread = fleet.evaluate(model, flights, client, **options)
    for table, exact in COUNTS.items():
        a, b = getattr(serial, table), getattr(spread, table)
        assert list(a.columns) == list(b.columns)
        pd.testing.assert_frame_equal(a[exact], b[exact], check_exact=True)
        pd.testing.assert_frame_equal(a, b, check_exact=False, rtol=1e-9)
    pd.testing.assert_frame_equal(serial.traces, spread.traces, check_exact=True)
    assert list(spread.flights.path) == flights


def test_fleet_monitor_has_every_flights_events(data, cli_model, faulty, client):
    _, dataset = data
    path, _ = faulty
    model = aerofdi.Model.load(cli_model)
    frame = pd.read_csv(path, float_precision="round_trip")
    frame.attrs["name"] = "faulty-frame"
    flights = [dataset["validate"][1], str(path), frame]
    events = fleet.monitor(model, flights, client, method="maha-tr")
    assert list(events.columns) == ["flight"] + aerofdi.EVENT_COLUMNS
    for name, flight in zip([str(dataset["validate"][1]), str(path), "faulty-frame"], flights):
        expected = model.monitor("maha-tr").run(flight)
        got = events[events.flight == name].drop(columns="flight").reset_index(drop=True)
        pd.testing.assert_frame_equal(got, expected, check_exact=True)
    assert (events[events.flight == "faulty-frame"].kind == "declared").any()
