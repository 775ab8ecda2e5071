"""aerofdi from Python: fit sensor models, isolate and estimate sensor faults, run the online
monitor and the fault-injection campaigns of Cartocci et al. (Sensors 21, 2021, 1645).

Every computation is the Rust library's (the same as the ``aerofdi`` command line: the same model
bytes, the same CSV tables, the same monitor events), run with the GIL released. Flights are
file paths (CSV, Parquet, PX4 ULog, ArduPilot DataFlash: whatever ``aerofdi`` reads) or pandas
DataFrames whose columns are named as in the configuration (the time column included).

Errors are Python exceptions carrying the library's messages: :class:`ConfigError`,
:class:`DataError`, :class:`ModelError`, :class:`IdentifyError` and :class:`EvaluateError` are
``ValueError`` subclasses, :class:`OutputError` an ``OSError``.
"""

from __future__ import annotations

import io
import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import pandas as pd

from . import _native
from ._native import (
    ConfigError,
    DataError,
    EvaluateError,
    IdentifyError,
    ModelError,
    OutputError,
)

__version__ = _native.__version__

__all__ = [
    "ConfigError",
    "DataError",
    "EvaluateError",
    "Evaluation",
    "Event",
    "IdentifyError",
    "Model",
    "ModelError",
    "Monitor",
    "OutputError",
    "evaluate",
    "fit",
    "inject",
    "simulate",
]

PathLike = Union[str, "os.PathLike[str]"]
FlightLike = Union[PathLike, pd.DataFrame]

METHODS = ("maha-pr", "maha-tr", "rbe-pr", "rbe-tr")
EVENT_COLUMNS = ["time", "kind", "sensor", "amplitude"]


def _frame_columns(
    frame: pd.DataFrame, name: str, wanted: Sequence[str]
) -> Tuple[str, List[str], List[np.ndarray]]:
    """A DataFrame as the extension takes it: its columns as float64 arrays (booleans as 0/1,
    missing values as NaN, as the file readers give them). A column the configuration reads
    (``wanted``) that is not numeric (text, dates, objects) is a :class:`DataError` naming it;
    other such columns are ignored, as a CSV file's extra columns are."""
    names: List[str] = []
    arrays: List[np.ndarray] = []
    for column in frame.columns:
        label = str(column)
        dtype = frame[column].dtype
        numeric = pd.api.types.is_bool_dtype(dtype) or (
            pd.api.types.is_numeric_dtype(dtype) and not pd.api.types.is_complex_dtype(dtype)
        )
        if not numeric:
            if label in wanted:
                raise DataError(
                    f"{name}: column `{label}` has dtype {dtype}: aerofdi reads numbers "
                    "(integers, floats, booleans)"
                )
            continue
        array = frame[column].to_numpy(dtype=np.float64, na_value=np.nan)
        names.append(label)
        # Contiguous and aligned (a frame unpickled on a Dask worker may hold unaligned
        # buffers, which the extension cannot borrow).
        arrays.append(np.require(array, dtype=np.float64, requirements=["C", "A"]))
    return (name, names, arrays)


def _flight_arg(flight: FlightLike, index: int, wanted: Sequence[str]) -> Any:
    if isinstance(flight, pd.DataFrame):
        name = str(flight.attrs.get("name", f"<DataFrame {index}>"))
        return _frame_columns(flight, name, wanted)
    if isinstance(flight, (str, os.PathLike)):
        return os.fspath(flight)
    raise TypeError(
        f"a flight is a file path or a pandas DataFrame, not {type(flight).__name__}"
    )


def _flight_args(flights: Iterable[FlightLike], wanted: Sequence[str]) -> List[Any]:
    if isinstance(flights, (str, os.PathLike, pd.DataFrame)):
        flights = [flights]
    return [_flight_arg(f, k, wanted) for k, f in enumerate(flights)]


@dataclass(frozen=True)
class Event:
    """A monitor event: ``kind`` is ``"detected"``, ``"declared"`` or ``"cleared"``; ``sensor``
    the declared or cleared sensor (None for a detection); ``amplitude`` the estimate of a
    declaration in the sensor's unit; ``detected_at`` the time of the detection that started the
    bank of a declaration."""

    time: float
    kind: str
    sensor: Optional[str]
    amplitude: Optional[float]
    detected_at: Optional[float] = None


def _events_frame(events: Sequence[Tuple[Any, ...]]) -> pd.DataFrame:
    frame = pd.DataFrame(
        [e[:4] for e in events], columns=EVENT_COLUMNS
    )
    frame["time"] = frame["time"].astype(np.float64)
    frame["amplitude"] = pd.to_numeric(frame["amplitude"]).astype(np.float64)
    return frame


class Monitor:
    """The online monitor of a model (``aerofdi monitor``): per sample bias tracking,
    directional detection, the Bayesian bank, reconstruction and clearing, in the ``no_std``
    core. Segments restart after gaps longer than ``[data] segment_gap_s``; times must
    increase."""

    def __init__(self, native: Any, model: "Model") -> None:
        self._native = native
        self._model = model
        self.events: List[Event] = []
        """Every event so far, in order (a sample can have several: see :meth:`step`)."""

    @property
    def method(self) -> str:
        return str(self._native.method)

    def step(self, time: float, x: Sequence[float], u: Sequence[float]) -> Optional[Event]:
        """One sample: ``x`` the sensors and ``u`` the inputs in model order
        (``model.sensors``, ``model.inputs``) and units; NaN marks a missing value (the sample
        is skipped). Returns None or the sample's event; when one sample has several (a
        detection and a declaration together), the last one, and :attr:`events` has all."""
        events = [Event(*e) for e in self._native.step(float(time), list(x), list(u))]
        self.events.extend(events)
        return events[-1] if events else None

    def run(self, flight: FlightLike) -> pd.DataFrame:
        """Every row of a flight, read with the model's configuration: the events as a
        DataFrame with columns ``time``, ``kind``, ``sensor``, ``amplitude`` (those of
        ``aerofdi monitor``'s JSON lines)."""
        events = self._native.run(_flight_arg(flight, 0, self._model._columns()))
        self.events.extend(Event(*e) for e in events)
        return _events_frame(events)


class Model:
    """A fitted model: the linear sensor models, residual covariance and transformation, the
    detector's calibration and the configuration it was fitted with (the model file of
    ``aerofdi fit``)."""

    def __init__(self, native: Any) -> None:
        self._native = native

    @staticmethod
    def load(path: PathLike) -> "Model":
        """Reads a model file (``aerofdi fit --out``)."""
        return Model(_native.Model.load(os.fspath(path)))

    def save(self, path: PathLike) -> None:
        """Writes the model file: the bytes ``aerofdi fit`` writes for the same inputs."""
        self._native.save(os.fspath(path))

    @property
    def sensors(self) -> List[str]:
        """Sensor names in model order."""
        return list(self._native.sensors)

    @property
    def inputs(self) -> List[str]:
        """Input names in model order."""
        return list(self._native.inputs)

    def to_dict(self) -> Dict[str, Any]:
        """The model file's content as a dict."""
        return json.loads(self._native.to_json())

    def _columns(self) -> List[str]:
        return list(self._native.columns)

    def residuals(self, flight: FlightLike) -> np.ndarray:
        """Primary residuals r (eq 3, normalised units) of the used samples: an array of used
        samples × sensors."""
        _, residuals = self._native.residuals(_flight_arg(flight, 0, self._columns()))
        return residuals

    def isolate(self, flight: FlightLike, method: str = "rbe-tr") -> pd.DataFrame:
        """Offline isolation of every used sample with ``method``: a DataFrame with ``time``,
        ``sensor`` (the isolated sensor i_F, None where no direction is defined) and
        ``amplitude`` (its estimate Â in the sensor's unit, eq 45)."""
        time, sensor, amplitude = self._native.isolate(
            _flight_arg(flight, 0, self._columns()), method
        )
        names = np.array(self.sensors + [None], dtype=object)
        return pd.DataFrame(
            {"time": time, "sensor": names[np.where(sensor < 0, -1, sensor)], "amplitude": amplitude}
        )

    def monitor(self, method: str = "rbe-tr", trigger_at: Optional[float] = None) -> Monitor:
        """The online monitor with ``method`` (``maha-pr``, ``maha-tr``, ``rbe-pr``,
        ``rbe-tr``); with ``trigger_at`` the bank starts at that time (ideal detection, as
        ``aerofdi monitor --trigger-at``)."""
        return Monitor(self._native.monitor(method, trigger_at), self)

    def __reduce__(self) -> Tuple[Any, Tuple[str]]:
        return (_model_from_json, (self._native.to_json(),))

    def __repr__(self) -> str:
        return f"aerofdi.Model(sensors={self.sensors}, inputs={self.inputs})"


def _model_from_json(text: str) -> Model:
    return Model(_native.Model.from_json(text, "<pickled model>"))


def _config_arg(config: Union[PathLike, Mapping[str, Any]]) -> Tuple[str, bool]:
    """A configuration as the extension takes it: a TOML path, or a dict's JSON text."""
    if isinstance(config, Mapping):
        return json.dumps(config), True
    return os.fspath(config), False


def fit(
    config: Union[PathLike, Mapping[str, Any]],
    train: Union[FlightLike, Iterable[FlightLike]],
    validate: Union[None, FlightLike, Iterable[FlightLike]] = None,
) -> Model:
    """Identifies the sensor models (``aerofdi fit``): ``config`` a TOML file or a dict of the
    same keys; ``train`` and ``validate`` flights (paths or DataFrames). Paths give the model
    ``aerofdi fit`` gives, byte for byte; a DataFrame is named by ``df.attrs["name"]`` if set."""
    text, as_json = _config_arg(config)
    wanted = _native.config_columns(text, as_json)
    native = _native.fit(
        text,
        _flight_args(train, wanted),
        _flight_args(validate if validate is not None else [], wanted),
        as_json,
    )
    return Model(native)


TABLES = ("offline", "online", "endtoend", "false_alarms", "min_amplitude", "table1", "traces")


class Evaluation:
    """Results of the fault-injection campaigns (``aerofdi evaluate``). Each table is a
    DataFrame with the columns of the CSV file of its name (None when not run):
    :attr:`offline`, :attr:`online`, :attr:`endtoend`, :attr:`false_alarms`,
    :attr:`min_amplitude`, :attr:`table1`, :attr:`traces`."""

    offline: pd.DataFrame
    online: Optional[pd.DataFrame]
    endtoend: Optional[pd.DataFrame]
    false_alarms: Optional[pd.DataFrame]
    min_amplitude: pd.DataFrame
    table1: pd.DataFrame
    traces: Optional[pd.DataFrame]

    def __init__(self, native: Any) -> None:
        self._native = native
        for table in TABLES:
            text = native.csv(table)
            frame = None if text is None else pd.read_csv(io.StringIO(text))
            setattr(self, table, frame)

    def csv(self, table: str) -> Optional[str]:
        """The text of ``<table>.csv`` exactly as ``aerofdi evaluate`` writes it."""
        return self._native.csv(table)

    @property
    def flights(self) -> pd.DataFrame:
        """The evaluation flights: path, rows, used rows, onset times."""
        return pd.DataFrame(
            [(os.fspath(p), rows, used, onsets) for p, rows, used, onsets in self._native.flights()],
            columns=["path", "rows", "used_rows", "onset_times"],
        )

    def write(self, out_dir: PathLike) -> List[str]:
        """Writes the CSV files, figures and ``report.html`` into ``out_dir`` (replaced whole),
        as ``aerofdi evaluate --out``; returns the paths written."""
        return [os.fspath(p) for p in self._native.write(os.fspath(out_dir))]


def _settings(
    sensors: Optional[Sequence[str]],
    amplitudes: int,
    onsets: int,
    window_s: float,
    max_fault: Optional[Mapping[str, float]],
    online: bool,
    trace_method: str,
    measure_time: bool,
) -> Dict[str, Any]:
    return dict(
        sensors=list(sensors or []),
        max_fault=[(str(k), float(v)) for k, v in (max_fault or {}).items()],
        amplitudes=int(amplitudes),
        onsets=int(onsets),
        window_s=float(window_s),
        online=bool(online),
        trace_method=str(trace_method),
        measure_time=bool(measure_time),
    )


def evaluate(
    model: Model,
    flights: Union[FlightLike, Iterable[FlightLike]],
    sensors: Optional[Sequence[str]] = None,
    amplitudes: int = 50,
    onsets: int = 10,
    window_s: float = 10.0,
    max_fault: Optional[Mapping[str, float]] = None,
    online: bool = True,
    trace_method: str = "rbe-pr",
    measure_time: bool = False,
) -> Evaluation:
    """The campaigns of ``aerofdi evaluate`` on ``flights``: offline FIP/RFRE, online delays
    (ideal detection), the end-to-end monitor and its false alarms (``online=False`` skips the
    last three). ``sensors`` defaults to every sensor with a ``max_fault``; ``max_fault`` maps
    sensor names to A_M. ``measure_time`` fills Table 1's timing (then not reproducible)."""
    native = _native.evaluate(
        model._native,
        _flight_args(flights, model._columns()),
        **_settings(sensors, amplitudes, onsets, window_s, max_fault, online, trace_method,
                    measure_time),
    )
    return Evaluation(native)


def inject(
    flight: FlightLike,
    sensor: str,
    amplitude: Optional[float],
    at: float,
    shape: str = "step",
    until: Optional[float] = None,
    ramp_s: float = 10.0,
    period_s: float = 10.0,
    duty: float = 0.5,
    seed: int = 1,
    time_column: str = "time_s",
) -> pd.DataFrame:
    """A copy of a CSV flight (a path or a DataFrame) with a fault on ``sensor`` from ``at`` on
    (to ``until``), as ``aerofdi inject``: ``step`` adds ``amplitude``, ``ramp`` ramps to it
    over ``ramp_s``, ``stuck`` holds the last value (``amplitude=None``), ``noise`` adds seeded
    Gaussian noise of that standard deviation, ``intermittent`` adds it during the first
    ``duty`` of every ``period_s``. Only the faulty cells change."""
    if isinstance(flight, pd.DataFrame):
        name = str(flight.attrs.get("name", "<DataFrame>"))
        data = flight.to_csv(index=False).encode()
    elif isinstance(flight, (str, os.PathLike)):
        name = os.fspath(flight)
        try:
            data = Path(name).read_bytes()
        except OSError as e:
            raise OutputError(f"{name}: {e.strerror}") from e
    else:
        raise TypeError(f"a flight is a file path or a pandas DataFrame, not {type(flight).__name__}")
    text, _, _ = _native.inject_csv(
        data, name, time_column, sensor, float(at), until, shape,
        None if amplitude is None else float(amplitude), float(ramp_s), float(period_s),
        float(duty), int(seed),
    )
    return pd.read_csv(io.StringIO(text))


def simulate(
    out_dir: PathLike,
    seed: int = 1,
    flights: int = 9,
    train: int = 5,
    duration_scale: float = 1.0,
) -> Dict[str, Any]:
    """The built-in data set (``aerofdi simulate``) into ``out_dir``, replaced whole: ``flights``
    simulated flights of a light aircraft, the first ``train`` for training, and ``p92.toml``.
    ``duration_scale`` scales every flight's length. Returns ``{"config": path, "train": [paths],
    "validate": [paths], "files": DataFrame}``."""
    files, config = _native.simulate(
        os.fspath(out_dir), int(seed), int(flights), int(train), float(duration_scale)
    )
    table = pd.DataFrame(
        [(os.fspath(p), role, n, d) for p, role, n, d in files],
        columns=["path", "role", "samples", "duration_s"],
    )
    return {
        "config": os.fspath(config),
        "train": list(table.path[table.role == "train"]),
        "validate": list(table.path[table.role == "validate"]),
        "files": table,
    }
