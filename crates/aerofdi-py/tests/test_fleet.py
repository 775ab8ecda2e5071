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


def _bytes(model, path):
    model.save(path)
    return path.read_bytes()


def test_fleet_fit_gives_the_bytes_of_one_process(data, client, tmp_path):
    _, dataset = data
    config, train, validate = dataset["config"], dataset["train"], dataset["validate"]
    serial = _bytes(aerofdi.fit(config, train, validate), tmp_path / "serial.json")
    spread = _bytes(fleet.fit(config, train, client, validate), tmp_path / "spread.json")
    assert spread == serial
    # DataFrames (one named, one not) next to a path, and no validation flights.
    frames = [pd.read_csv(p, float_precision="round_trip") for p in train]
    frames[0].attrs["name"] = "first-frame"
    flights = frames + [validate[0]]
    serial = _bytes(aerofdi.fit(config, flights), tmp_path / "serial-df.json")
    spread = _bytes(fleet.fit(config, flights, client), tmp_path / "spread-df.json")
    assert spread == serial
    assert b"first-frame" in spread and b"<DataFrame 1>" in spread


def test_the_per_flight_function_needs_no_cluster(data, tmp_path):
    """fit_flight and fit_reduce as Spark or a process pool would call them, flights in
    reverse order, every state and summary through pickle."""
    import pickle

    _, dataset = data
    config, train, validate = dataset["config"], dataset["train"], dataset["validate"]
    state = fleet.fit_start(config)
    steps = []
    while state.step is not None:
        steps.append(state.step)
        shipped = pickle.loads(pickle.dumps(state))
        summaries = {
            role: [fleet.fit_flight(shipped, f, role) for f in reversed(flights)][::-1]
            for role, flights in (("train", train), ("validate", validate))
        }
        state = fleet.fit_reduce(
            state, summaries["train"], summaries["validate"] if state.reads_validation else []
        )
    assert steps == ["extent", "moments", "gram", "residuals", "fault-free", "false-alarms"]
    staged = _bytes(fleet.fit_model(state), tmp_path / "staged.json")
    assert staged == _bytes(aerofdi.fit(config, train, validate), tmp_path / "serial.json")


def test_fleet_fit_refuses_bad_input(data, client):
    _, dataset = data
    config, train = dataset["config"], dataset["train"]
    with pytest.raises(aerofdi.IdentifyError, match="no training flight"):
        fleet.fit(config, [], client)
    frame = pd.read_csv(train[0]).drop(columns=["beta"])
    frame.attrs["name"] = "no-beta"
    with pytest.raises(aerofdi.DataError, match=r"no-beta: column `beta` \(sensor\) not found"):
        fleet.fit(config, [frame, train[1]], client)
    # Summaries of other flights than the earlier steps saw.
    state = fleet.fit_reduce(fleet.fit_start(config), [fleet.fit_flight(
        fleet.fit_start(config), f) for f in train])
    with pytest.raises(aerofdi.IdentifyError, match="same flights in the same order"):
        fleet.fit_reduce(state, [fleet.fit_flight(state, f) for f in reversed(train)])
