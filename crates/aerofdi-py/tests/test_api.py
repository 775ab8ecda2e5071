"""The package against the command line on simulated flights: the same model bytes, tables and
monitor events; DataFrames and paths alike; errors as Python exceptions with clear messages."""

from __future__ import annotations

import json
import os
import pickle
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import aerofdi

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - the pinned test requirements bring tomli there
    import tomli as tomllib


def rel(root: Path, p) -> str:
    return os.path.relpath(p, root)


def python_fit(root: Path, dataset, monkeypatch) -> aerofdi.Model:
    monkeypatch.chdir(root)
    return aerofdi.fit(
        rel(root, dataset["config"]),
        [rel(root, p) for p in dataset["train"]],
        [rel(root, p) for p in dataset["validate"]],
    )


def test_fit_gives_the_bytes_of_the_cli(data, cli_model, monkeypatch, tmp_path):
    root, dataset = data
    model = python_fit(root, dataset, monkeypatch)
    model.save(tmp_path / "m.json")
    assert (tmp_path / "m.json").read_bytes() == cli_model.read_bytes()
    assert model.sensors[:3] == ["alpha", "beta", "tas"]
    assert len(model.inputs) == 6
    assert model.to_dict() == json.loads(cli_model.read_text())
    loaded = aerofdi.Model.load(cli_model)
    assert loaded.to_dict() == model.to_dict()
    assert pickle.loads(pickle.dumps(model)).to_dict() == model.to_dict()


def test_dataframes_and_a_dict_config_give_the_same_model(data, cli_model, monkeypatch, tmp_path):
    root, dataset = data
    monkeypatch.chdir(root)
    config = tomllib.loads(Path(dataset["config"]).read_text())

    def frame(p):
        # Round-trip parsing: every value exactly as the CSV reader reads it.
        df = pd.read_csv(p, float_precision="round_trip")
        df.attrs["name"] = rel(root, p)
        return df

    model = aerofdi.fit(
        config, [frame(p) for p in dataset["train"]], [frame(p) for p in dataset["validate"]]
    )
    expected = json.loads(cli_model.read_text())
    assert model.to_dict() == expected
    # Unnamed frames: only the recorded file names differ.
    unnamed = aerofdi.fit(
        config,
        [pd.read_csv(p, float_precision="round_trip") for p in dataset["train"]],
        [pd.read_csv(p, float_precision="round_trip") for p in dataset["validate"]],
    ).to_dict()
    assert [f["path"] for f in unnamed["training_files"]] == ["<DataFrame 0>", "<DataFrame 1>"]
    assert without_paths(unnamed) == without_paths(expected)


def without_paths(value):
    """`value` without its `path` keys, at every depth."""
    if isinstance(value, dict):
        return {k: without_paths(v) for k, v in value.items() if k != "path"}
    if isinstance(value, list):
        return [without_paths(v) for v in value]
    return value


def test_evaluate_gives_the_tables_of_the_cli(data, cli_model, cli, tmp_path):
    root, dataset = data
    flights = [rel(root, p) for p in dataset["validate"]]
    cli(root, "evaluate", "--model", rel(root, cli_model), "--flights", *flights,
        "--out", "ev", "--amplitudes", "7", "--onsets", "3", "--sensors", "alpha,tas",
        "--no-timing")
    model = aerofdi.Model.load(cli_model)
    os.chdir(root)
    ev = aerofdi.evaluate(model, flights, sensors=["alpha", "tas"], amplitudes=7, onsets=3)
    for table in aerofdi.TABLES:
        text = (root / "ev" / f"{table}.csv").read_text()
        assert ev.csv(table) == text, table
        frame = getattr(ev, table)
        assert list(frame.columns) == text.splitlines()[0].split(","), table
        assert len(frame) == len(text.splitlines()) - 1, table
    assert set(ev.offline.sensor) == {"alpha", "tas"}
    assert set(ev.offline.method) == set(aerofdi.METHODS)
    assert ((ev.offline.fip_percent >= 0) & (ev.offline.fip_percent <= 100)).all()
    written = ev.write(tmp_path / "report")
    assert (tmp_path / "report" / "report.html").exists()
    names = {Path(p).name for p in written}
    assert {f"{t}.csv" for t in aerofdi.TABLES} <= names
    skipped = aerofdi.evaluate(model, flights, sensors=["alpha"], amplitudes=3, online=False)
    assert skipped.online is None and skipped.endtoend is None and skipped.traces is None


def cli_events(stdout: str) -> pd.DataFrame:
    rows = []
    for line in stdout.splitlines():
        row = json.loads(line)
        for e in row.get("events", []):
            rows.append((row["time"], e["kind"], e.get("sensor"), e.get("amplitude")))
    return pd.DataFrame(rows, columns=aerofdi.EVENT_COLUMNS)


def test_monitor_gives_the_events_of_the_cli(data, cli_model, cli, faulty):
    root, _ = data
    path, at = faulty
    model = aerofdi.Model.load(cli_model)
    for method in ("rbe-tr", "maha-pr"):
        expected = cli_events(cli(root, "monitor", "--model", str(cli_model), "--input",
                                  str(path), "--method", method))
        got = model.monitor(method).run(path)
        assert list(got.columns) == aerofdi.EVENT_COLUMNS
        declared = got[got.kind == "declared"]
        assert len(declared) > 0, "a 2 deg step on alpha is declared"
        assert declared.iloc[0].sensor == "alpha" and declared.iloc[0].time >= at
        pd.testing.assert_frame_equal(got, expected.astype(got.dtypes.to_dict()),
                                      check_exact=True)
    # Step by step, the same events; and from a DataFrame.
    frame = pd.read_csv(path, float_precision="round_trip")
    pd.testing.assert_frame_equal(model.monitor().run(frame), model.monitor().run(path))
    monitor = model.monitor()
    used = frame[frame["tas"] > 20]  # the simulated data's sample rule
    returned = []
    for row in used.itertuples(index=False):
        r = row._asdict()
        event = monitor.step(r["time_s"], [r[s] for s in model.sensors],
                             [r[u] for u in model.inputs])
        if event is not None:
            returned.append(event)
    stepped = pd.DataFrame([(e.time, e.kind, e.sensor, e.amplitude) for e in monitor.events],
                           columns=aerofdi.EVENT_COLUMNS)
    stepped["amplitude"] = stepped["amplitude"].astype(float)
    pd.testing.assert_frame_equal(stepped, model.monitor().run(path))
    assert returned and returned[0] in monitor.events


def test_residuals_and_isolation(data, cli_model, faulty):
    root, dataset = data
    path, at = faulty
    model = aerofdi.Model.load(cli_model)
    clean = model.residuals(dataset["validate"][0])
    frame = pd.read_csv(dataset["validate"][0])
    used = frame.tas > 20  # the simulated data's sample rule
    rows = int(used.sum())
    assert 0 < rows < len(frame) + 1
    assert clean.shape == (rows, len(model.sensors)) and clean.dtype == np.float64
    faulty_r = model.residuals(path)
    # A step on alpha moves the residuals only from the onset on, along W's column of alpha.
    t = frame.time_s[used].to_numpy()
    before, after = t < at, t >= at
    np.testing.assert_array_equal(faulty_r[before], clean[before])
    delta = faulty_r[after] - clean[after]
    np.testing.assert_allclose(delta, np.broadcast_to(delta[0], delta.shape), atol=1e-9)
    assert abs(delta[0][0]) > 0
    iso = model.isolate(path, method="rbe-tr")
    assert list(iso.columns) == ["time", "sensor", "amplitude"] and len(iso) == rows
    late = iso[iso.time >= at]
    share = (late.sensor == "alpha").mean()
    assert share > 0.9, share
    assert abs(late[late.sensor == "alpha"].amplitude.median() - 2.0) < 0.3


def test_inject_gives_the_file_of_the_cli(data, faulty):
    root, dataset = data
    path, at = faulty
    got = aerofdi.inject(dataset["validate"][0], "alpha", 2.0, at)
    expected = pd.read_csv(path)
    pd.testing.assert_frame_equal(got, expected)
    frame = pd.read_csv(dataset["validate"][0], float_precision="round_trip")
    stuck = aerofdi.inject(frame, "alpha", None, at, shape="stuck")
    late = stuck[stuck.time_s >= at].alpha
    assert (late == late.iloc[0]).all()
    assert (stuck.drop(columns="alpha") == frame.drop(columns="alpha")).all().all()


def test_simulate_is_deterministic(tmp_path, data):
    _, dataset = data
    again = aerofdi.simulate(tmp_path / "d", seed=3, flights=4, train=2, duration_scale=0.12)
    assert list(again["files"].role) == ["train", "train", "validate", "validate"]
    for a, b in zip(again["train"] + again["validate"], dataset["train"] + dataset["validate"]):
        assert Path(a).read_bytes() == Path(b).read_bytes()
    with pytest.raises(ValueError, match="train ≤ flights"):
        aerofdi.simulate(tmp_path / "e", flights=2, train=3)


def test_bad_input_raises_clear_exceptions(data, cli_model, tmp_path):
    _, dataset = data
    model = aerofdi.Model.load(cli_model)
    frame = pd.read_csv(dataset["validate"][0])
    with pytest.raises(aerofdi.DataError, match=r"column `beta` \(sensor\) not found") as e:
        model.residuals(frame.drop(columns="beta"))
    assert isinstance(e.value, ValueError)
    text = frame.assign(beta=frame.beta.astype(str))
    with pytest.raises(aerofdi.DataError, match="column `beta` has dtype object"):
        model.residuals(text)
    nan_time = frame.copy()
    nan_time.loc[5, "time_s"] = np.nan
    with pytest.raises(aerofdi.DataError, match=r"row 6, column `time_s`: time is missing"):
        model.monitor().run(nan_time)
    with pytest.raises(ValueError, match="`fast` is not a method: use maha-pr"):
        model.monitor("fast")
    with pytest.raises(ValueError, match="is not a method"):
        model.isolate(frame, method="svm")
    with pytest.raises(aerofdi.OutputError) as e:
        aerofdi.Model.load(tmp_path / "none.json")
    assert isinstance(e.value, OSError) and "none.json" in str(e.value)
    (tmp_path / "bad.json").write_text('{"format": "other"}')
    with pytest.raises(aerofdi.ModelError, match="bad.json"):
        aerofdi.Model.load(tmp_path / "bad.json")
    config = tomllib.loads(Path(dataset["config"]).read_text())
    config["data"]["colour"] = "red"
    with pytest.raises(aerofdi.ConfigError, match="unknown field `colour`"):
        aerofdi.fit(config, dataset["train"])
    with pytest.raises(aerofdi.EvaluateError, match="`nope` is not a sensor of the model"):
        aerofdi.evaluate(model, dataset["validate"], sensors=["nope"])
    with pytest.raises(aerofdi.DataError, match="given twice"):
        aerofdi.evaluate(model, [dataset["validate"][0]] * 2, sensors=["alpha"])
    monitor = model.monitor()
    x, u = [0.0] * len(model.sensors), [0.0] * len(model.inputs)
    monitor.step(1.0, x, u)
    with pytest.raises(aerofdi.DataError, match="not after the previous row"):
        monitor.step(1.0, x, u)
    with pytest.raises(aerofdi.DataError, match="the model has 14 and 6"):
        monitor.step(2.0, x[:3], u)
    with pytest.raises(TypeError, match="file path or a pandas DataFrame"):
        model.residuals(42)
