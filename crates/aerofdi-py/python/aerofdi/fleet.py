"""Fleet-scale runs on a Dask cluster (``pip install ./crates/aerofdi-py[dask]``).

Each flight is one task: a worker reads it (a path it can see, or a DataFrame sent to it), runs
the campaign, the monitor or a step of identification on it, and sends back only the results.
:func:`evaluate` adds the per-flight counts, so its result equals :func:`aerofdi.evaluate` on
the same flights (counts exactly, sums of delays and errors up to their order of addition);
:func:`monitor` returns every flight's events with a ``flight`` column; :func:`fit` runs the six
steps of identification (z-score extent and moments, Gram matrices, residual sums, the
fault-free monitor runs, the false-alarm records), each a task per flight and a reduction in
flight order on the client, so its model equals :func:`aerofdi.fit`'s byte for byte.

The per-flight functions :func:`evaluate_flight`, :func:`monitor_flight` and :func:`fit_flight`
need no Dask: any scheduler that maps a function over flights (Spark's ``mapInPandas``, a
process pool) can call them and hand the results to :func:`merge` or :func:`fit_reduce`.

Memory of :func:`fit`'s client: the summaries of one step at a time. They are a few small
matrices per flight, except at the ``fault-free`` step: the detector's thresholds are order
statistics of the pooled fault-free series (levels up to 10 %) and their crossings are counted
along each flight, so the client receives each calibration flight's series, 8 bytes per usable
sample and series (2n series for n sensors with a slow average, n without, 1 for the norm
statistic) as JSON text of about 20 characters per value, and holds both forms at once.
"""

from __future__ import annotations

import os
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence

import pandas as pd

from . import (
    Evaluation,
    FlightLike,
    Model,
    _config_arg,
    _flight_arg,
    _frame_columns,
    _native,
    _settings,
)

__all__ = [
    "evaluate",
    "evaluate_flight",
    "fit",
    "fit_flight",
    "fit_model",
    "fit_reduce",
    "fit_start",
    "merge",
    "monitor",
    "monitor_flight",
    "settings",
]


def _flight_name(flight: FlightLike, index: int) -> str:
    if isinstance(flight, pd.DataFrame):
        return str(flight.attrs.get("name", f"<DataFrame {index}>"))
    return os.fspath(flight)


def settings(
    sensors: Optional[Sequence[str]] = None,
    amplitudes: int = 50,
    onsets: int = 10,
    window_s: float = 10.0,
    max_fault: Optional[Mapping[str, float]] = None,
    online: bool = True,
    trace_method: str = "rbe-pr",
) -> Dict[str, Any]:
    """The campaign settings :func:`evaluate_flight` takes, from the options of
    :func:`aerofdi.evaluate` (without timing: it is per process)."""
    return _settings(sensors, amplitudes, onsets, window_s, max_fault, online, trace_method,
                     False)


def evaluate_flight(model: Model, flight: FlightLike, settings: Mapping[str, Any]) -> str:
    """The campaigns on one flight, as the state :func:`merge` takes (JSON text)."""
    native = _native.evaluate(model._native, [_flight_arg(flight, 0, model._columns())], **settings)
    return str(native.state())


def merge(model: Model, states: Sequence[str]) -> Evaluation:
    """The evaluation of all the flights of ``states`` (from :func:`evaluate_flight`, in
    order)."""
    return Evaluation(_native.merge_evaluations(model._native, list(states)))


def evaluate(model: Model, flights: Iterable[FlightLike], client: Any, **options: Any) -> Evaluation:
    """:func:`aerofdi.evaluate` spread over the workers of ``client`` (a
    ``dask.distributed.Client``), one task per flight; ``options`` are those of
    :func:`aerofdi.evaluate` (:func:`settings`). Every flight needs a full observation window
    for an onset when ``online`` is set. Table 1's timing is not measured."""
    shared = client.scatter(model, broadcast=True)
    campaign = settings(**options)
    futures = [
        client.submit(evaluate_flight, shared, flight, campaign, pure=False)
        for flight in flights
    ]
    if not futures:
        raise _native.EvaluateError("evaluate: no evaluation flight given")
    return merge(model, client.gather(futures))


def monitor_flight(
    model: Model, flight: FlightLike, method: str = "rbe-tr", name: Optional[str] = None
) -> pd.DataFrame:
    """The monitor's events on one flight (``model.monitor(method).run(flight)``) with a
    ``flight`` column first."""
    events = model.monitor(method).run(flight)
    events.insert(0, "flight", name if name is not None else _flight_name(flight, 0))
    return events


def monitor(
    model: Model, flights: Iterable[FlightLike], client: Any, method: str = "rbe-tr"
) -> pd.DataFrame:
    """The monitor on every flight, one task per flight on the workers of ``client``: all
    events, in flight order, with a ``flight`` column (the path, or ``df.attrs["name"]``)."""
    shared = client.scatter(model, broadcast=True)
    futures = [
        client.submit(monitor_flight, shared, flight, method, _flight_name(flight, k), pure=False)
        for k, flight in enumerate(flights)
    ]
    frames: List[pd.DataFrame] = client.gather(futures)
    if not frames:
        return pd.DataFrame(columns=["flight", "time", "kind", "sensor", "amplitude"])
    return pd.concat(frames, ignore_index=True)


def fit_start(config: Any) -> "_native.Fitting":
    """The state of a fit of ``config`` (a TOML path or a dict of its keys, as for
    :func:`aerofdi.fit`) before its first step. ``state.step`` names the next step (None when
    the model is complete) and ``state.reads_validation`` whether it reads the validation
    flights. The state pickles (as JSON text), so it can be sent to any process."""
    text, as_json = _config_arg(config)
    return _native.Fitting(text, as_json)


def fit_flight(
    state: "_native.Fitting",
    flight: FlightLike,
    role: str = "train",
    name: Optional[str] = None,
) -> str:
    """The summary of one flight (a path or a DataFrame) for the next step of ``state``, as
    JSON text; ``role`` is ``"train"`` or ``"validate"``; ``name`` names a DataFrame in the
    model's file lists and messages (default ``df.attrs["name"]``, else ``<DataFrame 0>``;
    :func:`aerofdi.fit` names the k-th frame of a list ``<DataFrame k>``). Needs no Dask: map it
    over the flights with any scheduler, then give the summaries, in flight order, to
    :func:`fit_reduce`."""
    wanted = list(state.columns)
    if isinstance(flight, pd.DataFrame) and name is not None:
        arg = _frame_columns(flight, name, wanted)
    else:
        arg = _flight_arg(flight, 0, wanted)
    return str(state.map(arg, role))


def fit_reduce(
    state: "_native.Fitting", train: Sequence[str], validate: Sequence[str] = ()
) -> "_native.Fitting":
    """The state after its next step, from the :func:`fit_flight` summaries of every training
    flight and (when ``state.reads_validation``) every validation flight, each in flight
    order. Every step must be given the same flights in the same order (checked)."""
    return state.reduce(list(train), list(validate))


def fit(
    config: Any,
    train: Iterable[FlightLike],
    client: Any,
    validate: Optional[Iterable[FlightLike]] = None,
) -> Model:
    """:func:`aerofdi.fit` with the flights read and summarised on the workers of ``client``
    (a ``dask.distributed.Client``): per step one task per flight, the reduction here in
    flight order. The same model, byte for byte. Paths must be readable by the workers;
    DataFrames are scattered to the workers once. Each step reads its flights again (six
    reads of a training flight), so that no worker holds more than the flight it works on.
    See the module's notes for the client's memory."""
    train = list(train)
    validate = list(validate) if validate is not None else []
    if not train:
        raise _native.IdentifyError("identification: no training flight given")
    state = fit_start(config)
    # DataFrames travel to the workers once; paths are sent as they are.
    # Names as aerofdi.fit gives them: a frame's attrs["name"], else its place in its list.
    names = {
        "train": [_flight_name(f, k) for k, f in enumerate(train)],
        "validate": [_flight_name(f, k) for k, f in enumerate(validate)],
    }
    flights = {"train": _scatter_frames(client, train),
               "validate": _scatter_frames(client, validate)}

    def step(shared: Any, role: str) -> List[Any]:
        return [
            client.submit(fit_flight, shared, f, role, name, pure=False)
            for f, name in zip(flights[role], names[role])
        ]

    while state.step is not None:
        shared = client.scatter(state, broadcast=True)
        summaries_train = step(shared, "train")
        summaries_validate = step(shared, "validate") if state.reads_validation else []
        state = fit_reduce(
            state, client.gather(summaries_train), client.gather(summaries_validate)
        )
    return fit_model(state)


def fit_model(state: "_native.Fitting") -> Model:
    """The model of a fit whose every step is reduced (``state.step`` is None)."""
    return Model(state.model())


def _scatter_frames(client: Any, flights: List[FlightLike]) -> List[Any]:
    """The flights with every DataFrame replaced by a future of it on the workers."""
    out: List[Any] = []
    for flight in flights:
        if isinstance(flight, pd.DataFrame):
            out.append(client.scatter(flight))
        elif isinstance(flight, (str, os.PathLike)):
            out.append(os.fspath(flight))
        else:
            raise TypeError(
                f"a flight is a file path or a pandas DataFrame, not {type(flight).__name__}"
            )
    return out
